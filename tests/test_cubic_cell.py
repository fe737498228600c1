"""The simple cubic cell in 3D (model_3d.CubicCellModel, measures_3d.measures, scenes with
``[geometry] kind = "sphere3d"``); numbers in docs/theory.md section 11 ("The simple cubic cell").

1. The scene: defaults (array simple_cubic, section 3d, H8/P0) and field-named errors.
2. Density pi/6 of the exact octant in its cube; the meshed one is fill x pi/6.
3. The load paths drive the three walls (lateral = x and y) and the measures follow the cell's
   symmetry: isostatic Sx = Sy = Sz, closed die Ex = Ey = 0 with Sx = Sy, uniaxial Sx = Sy = 0,
   on the level-0 octant (H8/P0, a few increments, about 1 s each path).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.cells.measures_2d import density_at
from powdercompact.cells.measures_3d import FROM_PATH
from powdercompact.loadpaths.paths import ClosedDie, Isostatic, Proportional, Uniaxial
from powdercompact.loadpaths.stops import stop_rule
from powdercompact.runner.build import build_model
from powdercompact.scene import Scene, SceneError

MATERIAL = {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0}


def scene(geometry=None, mesh=None, stage=None):
    return Scene.model_validate({
        "geometry": {"kind": "sphere3d", **(geometry or {})}, "mesh": {"level": 0, **(mesh or {})},
        "material": MATERIAL, "load": {"stage": [stage or {"kind": "uniaxial", "to_Ez": -0.01}]}})


# --------------------------------------------------------------------------- 1. the scene

def test_sphere3d_scene_defaults():
    s = scene()
    assert (s.geometry.array, s.geometry.section) == ("simple_cubic", "3d")
    assert (s.mesh.element, s.mesh.pressure) == ("H8", "P0")
    s = scene(mesh={"element": "H27"})
    assert s.mesh.pressure == "P1"
    two_d = Scene.model_validate({"load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]}})
    assert "array" not in two_d.to_dict()["geometry"]


@pytest.mark.parametrize(("geometry", "mesh", "words"), [
    ({"array": "hcp"}, {}, ["[geometry] array", "simple_cubic"]),
    ({"section": "axisymmetric"}, {}, ["section", '"3d"']),
    ({}, {"element": "Q4"}, ["[mesh] element", "H8, H27"]),
    ({}, {"element": "H8", "pressure": "P1"}, ["pressure", "H8/P0"]),
    ({}, {"nx": 4}, ["[mesh] nx", "no effect"]),
])
def test_sphere3d_scene_errors_name_the_field(geometry, mesh, words):
    with pytest.raises(SceneError) as err:
        scene(geometry, mesh)
    for w in words:
        assert w in str(err.value)


@pytest.mark.parametrize(("geometry", "mesh", "words"), [
    ({"kind": "sphere", "array": "simple_cubic"}, {}, ["array", 'only for kind = "sphere3d"']),
    ({"kind": "sphere"}, {"element": "H8"}, ["[mesh] element", "hexahedron"]),
    ({"kind": "sphere", "section": "3d"}, {}, ["section", "sphere3d"]),
])
def test_2d_scenes_refuse_3d_keys(geometry, mesh, words):
    with pytest.raises(SceneError) as err:
        Scene.model_validate({"geometry": geometry, "mesh": mesh,
                              "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]}})
    for w in words:
        assert w in str(err.value)


def test_sphere3d_scene_refuses_a_curved_top_wall():
    with pytest.raises(SceneError, match=r"\[walls.top\] shape"):
        Scene.model_validate({"geometry": {"kind": "sphere3d"},
                              "walls": {"top": {"shape": "sphere", "radius": 2.0}},
                              "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]}})


# ------------------------------------------------------------------------ 2. the density

def test_density_of_the_octant_in_its_cube():
    """pi / 6 for the exact sphere (eq. 1 of the cubic cell), and fill x pi / 6 meshed."""
    assert density_at(0.0, 0.0, "3d") == pytest.approx(math.pi / 6.0, rel=1e-15)
    assert density_at(-0.1, -0.2, "3d") == pytest.approx(math.pi / 6.0 * math.exp(0.4),
                                                         rel=1e-15)
    model = build_model(scene())
    assert model.initial_density == pytest.approx(model.fill * math.pi / 6.0, rel=1e-14)
    assert 0.9 < model.fill < 1.0
    m0 = model.measure(np.zeros(model.system.n_dofs), np.zeros(model.system.n_dofs),
                       {k: np.zeros(0, dtype=np.int64) for k in model.walls}, tuple(model.walls))
    assert m0["density"] == pytest.approx(model.initial_density, rel=1e-14)


# --------------------------------------------------------------------- 3. the load paths

def run(path, stop, level=0):
    """The level-0 octant (H8/P0, J2 E/sigma_y = 1000) along ``path`` until ``stop``."""
    from powdercompact.driver import Driver  # lazy: keeps the scene tests light

    kind = "uniaxial" if isinstance(path, Uniaxial) else "closed_die"  # its walls only
    model = build_model(scene(mesh={"level": level}, stage={"kind": kind, "to_Ez": -0.01}))
    rows = []
    driver = Driver(model, observers=[lambda inc: rows.append(inc.measures)])
    driver.run(path, stop)
    return model, rows


def test_lateral_is_the_x_and_y_walls():
    model = build_model(scene(stage={"kind": "closed_die", "to_Ez": -0.1}))
    assert set(model.walls) == {"x", "y", "z"}
    assert model.wall_labels(("top",)) == FROM_PATH["top"]
    assert model.wall_labels(("lateral",)) == ("x", "y")
    assert model.positions(Isostatic(), (0.0, 0.0), 0.1) == pytest.approx(
        dict.fromkeys("xyz", math.exp(-0.1 / math.sqrt(2.0))))


def test_isostatic_cube_loads_all_walls_alike():
    """Isostatic straining Ex = Ey = Ez: the octant mesh is symmetric under permutations of
    the axes, so Sx = Sy = Sz and px = py = pz (to 1e-6 of Sz: Newton tolerance 1e-8 and the
    contact-edge estimate on mirrored meridians)."""
    _, rows = run(Isostatic(), stop_rule(to_density=0.55))
    m = rows[-1]
    assert m["density"] == pytest.approx(0.55, abs=1e-9)
    assert m["Ex"] == pytest.approx(m["Ez"], abs=1e-12) and m["Ey"] == pytest.approx(m["Ez"])
    for k in ("Sx", "Sy"):
        assert m[k] == pytest.approx(m["Sz"], rel=1e-6)
    assert m["Sm"] == pytest.approx(m["Sz"], rel=1e-6) and m["Sz"] > 0


def test_closed_die_holds_the_lateral_walls():
    _, rows = run(ClosedDie(), stop_rule(to_Ez=-0.03))
    m = rows[-1]
    assert m["Ez"] == pytest.approx(-0.03, abs=1e-12)
    assert m["Ex"] == 0.0 and m["Ey"] == 0.0
    assert m["Sx"] == pytest.approx(m["Sy"], rel=1e-6)
    assert 0 < m["Sx"] < m["Sz"]
    assert m["density"] == pytest.approx(rows[0]["density"] * math.exp(0.03), rel=1e-3)


def test_uniaxial_leaves_the_lateral_walls_free():
    model, rows = run(Uniaxial(), stop_rule(to_Ez=-0.02))
    m = rows[-1]
    assert set(model.walls) == {"z"}
    assert m["Sx"] == 0.0 and m["Sy"] == 0.0 and m["Sz"] > 0
    assert m["Ex"] == pytest.approx(m["Ey"], rel=1e-6) and m["Ex"] > 0  # the equator bulges
    assert m["pz"] > m["Sz"] and m["Az_A0"] > 0


def test_proportional_triaxial_straining():
    """psi = 1.4 pi: dEz = dEr tan psi with Ex = Ey = Er; the stresses ordered as the strains."""
    path = Proportional(1.4 * math.pi)
    _, rows = run(path, stop_rule(to_Ez=-0.03))
    m = rows[-1]
    assert m["Ex"] == pytest.approx(-0.03 / math.tan(1.4 * math.pi), rel=1e-9)
    assert m["Sx"] == pytest.approx(m["Sy"], rel=1e-6)
    assert 0 < m["Sx"] < m["Sz"]


# --------------------------------------------------------------------------- 4. VTK frames

def vtk_run(tmp_path):
    """The level-0 cell, uniaxial to Ez = -0.01 with a frame there, run into tmp_path."""
    from powdercompact.runner import run_scene  # lazy: the scene tests need no runner

    s = Scene.model_validate({
        "geometry": {"kind": "sphere3d"}, "mesh": {"level": 0}, "material": MATERIAL,
        "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.01}]},
        "output": {"vtk_at_Ez": [-0.01]}})
    run_scene(s, tmp_path)
    return s


@pytest.mark.slow
def test_render_of_a_3d_run(tmp_path):
    """`powdercompact render` of a 3D run: the octant drawn whole, the sphere cut open."""
    from powdercompact.render import render_run  # lazy: pyvista

    vtk_run(tmp_path)
    pngs = render_run(tmp_path)
    assert sorted(p.name for p in pngs) == ["octant.png", "sphere.png"]
    assert all(p.stat().st_size > 1000 for p in pngs)


def test_vtk_frames_of_the_octant_and_the_mirrored_sphere(tmp_path):
    """A uniaxial run to Ez = -0.01 with frames: the octant series holds the deformed octant
    (points X + u, six stress components), the sphere series its 8 reflections, every cell of
    them right-handed (det J > 0 at every Gauss point), symmetric about the three planes."""
    import meshio  # lazy: only this test reads files back

    from powdercompact.mesh.solid import jacobian_determinants

    s = vtk_run(tmp_path)
    octant = meshio.read(tmp_path / "vtk" / "octant_000000.vtu")
    sphere = meshio.read(tmp_path / "vtk" / "sphere_000000.vtu")
    assert (tmp_path / "vtk" / "octant.pvd").exists() and (tmp_path / "vtk" / "sphere.pvd").exists()
    model = build_model(s)
    u = octant.point_data["displacement"]
    assert np.allclose(octant.points, model.mesh.nodes + u, rtol=0, atol=1e-14)
    assert octant.cell_data["stress"][0].shape == (len(model.mesh.cells), 6)
    assert len(sphere.cells[0].data) == 8 * len(model.mesh.cells)
    assert jacobian_determinants(sphere.points, sphere.cells[0].data, "H8").min() > 0
    assert np.allclose(sphere.points.min(axis=0), -sphere.points.max(axis=0), atol=1e-14)
    assert octant.field_data["Ez"][0] == pytest.approx(-0.01, abs=1e-9)
    status = octant.point_data["contact_status"]
    assert set(np.unique(status)) == {0, 4}  # only the wall normal to z (bit 2)


@pytest.mark.slow
def test_unload_and_reload_the_cubic_cell():
    """Closed die to Ez = -0.03, unload (force control of the three walls to zero,
    solver.wall_control in 3D), reload to -0.035 (level 0, about 10 s): every wall load falls
    below 1e-6 of its peak and the reload starts from the unloaded state."""
    from powdercompact.runner import run_scene

    s = Scene.model_validate({
        "geometry": {"kind": "sphere3d"}, "mesh": {"level": 0}, "material": MATERIAL,
        "load": {"stage": [{"kind": "closed_die", "to_Ez": -0.03}, {"kind": "unload"},
                           {"kind": "closed_die", "to_Ez": -0.035}]}})
    h = run_scene(s)
    assert h.status == "completed"
    unloaded = np.flatnonzero(h.stages == 2)[-1]
    for k in ("Sz_sy", "Sx_sy", "Sy_sy"):
        peak = h[k][h.stages == 1].max()
        assert peak > 0 and abs(h[k][unloaded]) <= 1e-6 * h["Sz_sy"][h.stages == 1].max()
    assert h["Ez"][unloaded] > -0.03  # elastic spring-back
    assert h["Ez"][-1] == pytest.approx(-0.035, abs=1e-12)


@pytest.mark.slow
def test_resume_of_a_killed_3d_run_repeats_its_history(tmp_path):
    """A 3D run (closed die, level 0, restart checkpoint every 3 increments) killed after 7
    increments and continued by ``run --resume`` ends with the straight run's history.csv,
    byte for byte (about 20 s)."""
    import json

    from powdercompact.cli import main
    from powdercompact.io.runinfo import read_run_json
    from powdercompact.runner import execute

    text = ('[geometry]\nkind = "sphere3d"\n[mesh]\nlevel = 0\n[material]\nmodel = "j2"\n'
            'E = 1000.0\nnu = 0.3\nsigma_y = 1.0\n[[load.stage]]\nkind = "closed_die"\n'
            'to_Ez = -0.03\n[output]\ncheckpoint_every = 3\n')
    scene_file = tmp_path / "cell.toml"
    scene_file.write_text(text)
    assert main(["run", str(scene_file), "--out", str(tmp_path / "straight"), "--quiet"]) == 0
    history = (tmp_path / "straight" / "history.csv").read_bytes()

    class Kill(BaseException):
        pass

    real = execute.Progress

    class Killing(real):
        def __call__(self, inc):
            super().__call__(inc)
            if inc.cell.step >= 7:
                raise Kill

    out = tmp_path / "killed"
    execute.Progress = Killing
    try:
        with pytest.raises(Kill):
            main(["run", str(scene_file), "--out", str(out), "--quiet"])
    finally:
        execute.Progress = real
    info = read_run_json(out / "run.json")
    info["status"] = "running"  # as SIGKILL leaves it
    (out / "run.json").write_text(json.dumps(info))
    assert main(["run", str(scene_file), "--out", str(out), "--quiet", "--resume"]) == 0
    assert (out / "history.csv").read_bytes() == history
