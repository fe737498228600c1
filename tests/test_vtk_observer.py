"""VtkObserver and the output fields of a solved increment.

Requirements checked: the frames an observer writes during a run read back with meshio as the
solver state (nodes, cells, displacement and every field recomputed from the Increment, to
1e-12); the .pvd lists every frame with its time -Ez; the Cauchy stress of a homogeneous
elastic state is the analytic one (small and finite strain); the contact pressure integrated
over the tributary areas is the wall load Lz; the revolved solid has the volume of Pappus times
the faceting factor; triggers (every, Ez, density) fire once each and an observer asked for
nothing writes nothing; a headless render of a frame is a non-blank PNG of the requested size.
"""

import copy
import subprocess
import sys

import matplotlib.image
import meshio
import numpy as np
import pytest

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import CellState, Driver, Increment
from powdercompact.io.pvd import read_pvd
from powdercompact.io.vtk_frames import read_frame
from powdercompact.loadpaths import Uniaxial, stop_rule
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh.quarter_disk import QuarterDisk
from powdercompact.observers import fields as F
from powdercompact.observers.vtk import VtkObserver
from powdercompact.solver.stepping import StepOptions

N_THETA = 48


def snapshot(inc) -> Increment:
    """A copy of an increment that later increments cannot change (the driver reuses its cell)."""
    return Increment(
        inc.model,
        inc.cell.copy(),
        dict(inc.measures),
        copy.deepcopy(inc.response),
        inc.f_int.copy(),
        inc.iterations,
    )


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A uniaxial run of the level-1 quarter disk to Ez = -0.01 with a frame at every step."""
    out = tmp_path_factory.mktemp("run")
    model = UnitCellModel(QuarterDisk(level=1), J2(E=1000, nu=0.3, sigma_y=1), walls=("top",))
    observer = VtkObserver(out, every=1, revolve=N_THETA)
    incs = []
    driver = Driver(
        model,
        observers=[observer, lambda inc: incs.append(snapshot(inc))],
        stepping=StepOptions(initial=2.5e-3, max=2.5e-3),
    )
    driver.run(Uniaxial(), stop_rule(to_Ez=-0.01))
    observer.close()
    return out, observer, incs


def test_run_is_small_and_plastic(run):
    _, observer, incs = run
    assert 3 <= len(incs) <= 20 and len(observer.frames) == len(incs)
    assert incs[-1].measures["Ez"] == pytest.approx(-0.01, abs=1e-12)
    assert F.eff_plastic_strain(incs[-1]).max() > 0  # the fields below are not trivial


def test_frames_read_back_as_the_solver_state(run):
    out, _, incs = run
    entries = read_pvd(out / "section.pvd")
    assert len(entries) == len(incs)
    for inc, (_, path) in zip(incs, entries, strict=True):
        mesh = meshio.read(path)
        model = inc.model
        assert len(mesh.points) == len(model.mesh.nodes)
        assert [c.type for c in mesh.cells] == ["quad"]
        np.testing.assert_array_equal(mesh.cells[0].data, model.mesh.cells)
        x = F.current_positions(inc)
        np.testing.assert_allclose(mesh.points[:, :2], x, atol=1e-12, rtol=0)
        u = inc.cell.u.reshape(-1, 2)
        np.testing.assert_allclose(mesh.point_data["displacement"][:, :2], u, atol=1e-12, rtol=0)
        point, cell = F.frame_fields(inc)
        assert set(point) == {"contact_status", "contact_pressure"}
        assert set(cell) == {"stress", "von_mises", "pressure", "eff_plastic_strain"}
        # a frictionless run's frames hold these and no more (no slip, no tangential traction)
        assert set(mesh.point_data) == {"displacement", *point}
        for name, value in point.items():
            np.testing.assert_allclose(mesh.point_data[name], value, atol=1e-12, rtol=0)
        for name, value in cell.items():
            np.testing.assert_allclose(mesh.cell_data[name][0], value, atol=1e-12, rtol=0)
        frame = read_frame(path)
        assert frame.walls == [("z", pytest.approx(inc.cell.positions["top"], abs=1e-15))]
        assert frame.time == -inc.measures["Ez"]
        # Where the frame lies on the path, bit for bit as the increment's measures.
        assert frame.measures == {k: inc.measures[k] for k in ("Ez", "Er", "density")}


def test_pvd_lists_every_frame_with_its_time(run):
    out, observer, incs = run
    times = [-inc.measures["Ez"] for inc in incs]
    for name in ("section", "solid"):
        entries = read_pvd(out / f"{name}.pvd")
        assert [t for t, _ in entries] == times
        assert [p.name for _, p in entries] == [f"{name}_{i:06d}.vtu" for i in range(len(incs))]
        assert all(p.exists() for _, p in entries)
    assert observer.frames == read_pvd(out / "section.pvd")


def test_contact_status_marks_the_top_wall_nodes(run):
    _, _, incs = run
    for inc in incs:
        status = F.contact_status(inc)
        np.testing.assert_array_equal(np.nonzero(status)[0], np.sort(inc.cell.active["top"]))
        assert set(np.unique(status)) <= {0, 1}


def test_contact_pressure_integrates_to_the_wall_load(run):
    _, _, incs = run
    for inc in incs:
        x = F.current_positions(inc)
        wall = inc.model.walls["top"]
        areas = F.tributary_areas(inc.model, x, wall)
        p = F.contact_pressure(inc)
        on = inc.cell.active["top"]
        assert len(on) and np.all(p[on] > 0)
        assert np.all(p[np.setdiff1d(np.arange(len(x)), on)] == 0)
        assert np.sum(p[on] * areas[on]) == pytest.approx(inc.measures["Lz"], abs=1e-10)
        # the surface nodes' areas tile the wall's projection of the particle exactly
        r_max = x[inc.model.surface, 0].max()
        assert areas.sum() == pytest.approx(np.pi * r_max**2, rel=1e-12)


def tet_volume(points, cells) -> float:
    """Volume of linear solids (meshio/VTK node orders, planar faces) by tetrahedra from each
    cell's centroid (the revolved cells are convex)."""
    faces = {
        "tetra": [[0, 1, 2], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        "pyramid": [[0, 1, 2, 3], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
        "wedge": [[0, 1, 2], [3, 4, 5], [0, 1, 4, 3], [1, 2, 5, 4], [2, 0, 3, 5]],
        "hexahedron": [
            [0, 1, 2, 3],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [1, 2, 6, 5],
            [2, 3, 7, 6],
            [3, 0, 4, 7],
        ],
    }
    total = 0.0
    for block in cells:
        x = points[block.data]  # (m, k, 3)
        c = x.mean(axis=1)  # (m, 3)
        for face in faces[block.type]:
            for j in range(1, len(face) - 1):
                a, b, d = (x[:, face[i]] - c for i in (0, j, j + 1))
                total += np.abs(np.einsum("mi,mi->m", a, np.cross(b, d))).sum() / 6.0
    return total


def test_revolved_solid_volume_is_pappus_times_faceting(run):
    out, _, incs = run
    (_, section_path), (_, solid_path) = (
        read_pvd(out / f"{n}.pvd")[-1] for n in ("section", "solid")
    )
    frame = read_frame(section_path)
    x = frame.coordinates()[frame.cells]  # (e, 4, 2) deformed corners
    r_dA = 0.0
    for tri in (x[:, [0, 1, 2]], x[:, [0, 2, 3]]):
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        r_dA += np.sum(0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]) * tri[:, :, 0].mean(1))
    exact = 2 * 2 * np.pi * r_dA  # mirrored about z = 0
    dt = 2 * np.pi / N_THETA
    solid = meshio.read(solid_path)
    volume = tet_volume(solid.points, solid.cells)
    assert volume == pytest.approx(exact * np.sin(dt) / dt, rel=1e-10)
    assert abs(volume / exact - 1) < 0.005
    assert solid.point_data["displacement"].shape == (len(solid.points), 3)
    assert solid.cell_data["stress"][0].shape[1] == 6  # Cartesian symmetric tensor


def homogeneous(model, a, b):
    """The increment of the homogeneous field u_r = a r, u_z = b z (H = diag(a, b, a))."""
    X = model.mesh.nodes
    u = np.column_stack([a * X[:, 0], b * X[:, 1]]).ravel()
    f_int, _, resp = model.system.evaluate(u, model.system.initial_state(), tangent=False)
    cell = CellState(u, resp.state, {}, {}, step=1)
    return Increment(model, cell, {"Ez": np.log1p(b), "density": 0.0}, resp, f_int, 1)


@pytest.mark.parametrize("strain", ["small", "finite"])
def test_homogeneous_elastic_stress_is_analytic(strain):
    E, nu, a, b = 1000.0, 0.3, 2e-4, -5e-4
    material = LinearElastic(E, nu) if strain == "small" else J2(E=E, nu=nu, sigma_y=1e6)
    model = UnitCellModel(QuarterDisk(level=1), material, strain=strain, walls=())
    inc = homogeneous(model, a, b)
    G, K = material.G, material.K
    if strain == "small":
        eps = np.diag([a, b, a])
        sigma = K * np.trace(eps) * np.eye(3) + 2 * G * (eps - np.trace(eps) / 3 * np.eye(3))
    else:  # Hencky: tau = K ln J I + 2 G dev ln V, sigma = tau / J
        lnV = np.diag(np.log1p([a, b, a]))
        J = (1 + a) ** 2 * (1 + b)
        sigma = (K * np.log(J) * np.eye(3) + 2 * G * (lnV - np.trace(lnV) / 3 * np.eye(3))) / J
    np.testing.assert_allclose(
        F.cauchy_stress(inc), np.broadcast_to(sigma, inc.response.P.shape), atol=1e-12 * E, rtol=0
    )
    _, cell = F.frame_fields(inc)
    np.testing.assert_allclose(
        cell["stress"],
        [[sigma[0, 0], sigma[1, 1], sigma[2, 2], 0.0]] * np.ones((len(model.mesh.cells), 1)),
        atol=1e-12 * E,
        rtol=0,
    )
    np.testing.assert_allclose(cell["pressure"], -np.trace(sigma) / 3, atol=1e-12 * E, rtol=0)
    np.testing.assert_allclose(cell["von_mises"], abs(sigma[0, 0] - sigma[1, 1]), rtol=1e-9)
    np.testing.assert_array_equal(cell["eff_plastic_strain"], 0.0)


def test_triggers_fire_once_at_the_first_increment_past_each_target(run, tmp_path):
    _, _, incs = run
    ez = [inc.measures["Ez"] for inc in incs]
    observer = VtkObserver(tmp_path, at_Ez=(-0.004, -0.0041, -0.01), fields=("stress",))
    written = [observer(inc) for inc in incs]
    expect = [i for i in range(len(incs)) if ez[i] <= -0.004 and (i == 0 or ez[i - 1] > -0.004)]
    expect.append(len(incs) - 1)  # -0.01 is the last increment exactly
    assert [i for i, w in enumerate(written) if w is not None] == sorted(set(expect))
    mesh = meshio.read(written[-1])
    assert set(mesh.cell_data) == {"stress"} and set(mesh.point_data) == {"displacement"}
    rho = [inc.measures["density"] for inc in incs]
    by_density = VtkObserver(tmp_path / "d", at_density=(rho[1],), every=100)
    assert [by_density(inc) is not None for inc in incs][:3] == [False, True, False]


def test_nothing_asked_writes_nothing(run, tmp_path):
    _, _, incs = run
    target = tmp_path / "none"
    observer = VtkObserver(target)
    assert not observer.asked
    assert all(observer(inc) is None for inc in incs)
    observer.close()
    assert not target.exists()
    with pytest.raises(RuntimeError):
        observer(incs[0])


@pytest.fixture(scope="module")
def offscreen():
    """Probe VTK's off-screen rendering once, in a subprocess (a broken EGL can crash the
    process), when a rendering test first asks for it: never at import or collection."""
    probe = (
        "from powdercompact.render import _pyvista\n"
        "pv = _pyvista()\n"
        "p = pv.Plotter(off_screen=True, window_size=[64, 48])\n"
        "p.add_mesh(pv.Sphere())\n"
        "assert p.screenshot(None, return_img=True).shape[:2] == (48, 64)\n"
    )
    try:
        done = subprocess.run([sys.executable, "-c", probe], capture_output=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.skip("VTK off-screen rendering hangs here")
    if done.returncode != 0:
        pytest.skip(f"VTK cannot render off-screen here: {done.stderr.decode()[-300:]}")


def test_render_of_a_frame_is_a_nonblank_png(offscreen, run, tmp_path):
    from powdercompact.render import render_frame

    out, _, _ = run
    _, path = read_pvd(out / "section.pvd")[-1]
    png = render_frame(path, tmp_path / "frame.png", window_size=(400, 300))
    image = matplotlib.image.imread(png)
    assert image.shape[:2] == (300, 400)
    assert np.unique(image.reshape(-1, image.shape[-1]), axis=0).shape[0] > 10


def test_fig5_quick_writes_three_pictures_and_the_frames(offscreen, tmp_path):
    from powdercompact.paper.fig5 import QUICK_EZ, fig5

    pngs = fig5(tmp_path, quick=True)
    assert [p.name for p in pngs] == ["fig5a.png", "fig5b.png", "fig5c.png"]
    for p in pngs:
        assert matplotlib.image.imread(p).std() > 0
    times = [t for t, _ in read_pvd(tmp_path / "uniaxial" / "section.pvd")]
    np.testing.assert_allclose(times, [-e for e in QUICK_EZ], atol=1e-12)
    iso = read_frame(read_pvd(tmp_path / "isostatic" / "section.pvd")[0][1])
    assert sorted(n for n, _ in iso.walls) == ["r", "z"]
