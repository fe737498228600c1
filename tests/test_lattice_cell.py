"""Body- and face-centred cubic cells (model_3d.LatticeCellModel, contact.LatticePlaneWall,
measures_3d.lattice_measures); numbers in docs/theory.md section 11 ("BCC and FCC").

1. The geometry: the initial densities pi sqrt(3) / 8 and pi / (3 sqrt 2), each contact plane
   touching the sphere at its contact point at the start, the second neighbours' planes beyond
   it, the plane's trace in a mirror plane, dg/dL against differences.
2. The mechanism with the three cube-axis planes alone is the simple cubic cell: the same
   displacements, stresses and solver counts as model_3d.CubicCellModel's plane walls.
3. Sigma_ii = (8 / V_cell) sum R_i x_i from the contact forces equals the cell average of the
   particle's Cauchy stress, (1 / V_cell) int sigma_ii dv, at every increment (equilibrium).
4. Runs: isostatic loads the axes alike; closed die holds Ex = Ey = 0; the scene refuses a
   free-strain path for BCC/FCC by name; (slow) level-1 isostatic BCC and FCC runs, the BCC
   closed die meeting its second neighbours, and a small elastic compression along <111>
   against the same compression along a cube axis (Hertz's a(F)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.cells.measures_3d import LATTICES, initial_density
from powdercompact.cells.model_3d import CubicCellModel, LatticeCellModel
from powdercompact.contact import LatticePlaneWall
from powdercompact.loadpaths.paths import ClosedDie, Isostatic, Proportional
from powdercompact.loadpaths.stops import stop_rule
from powdercompact.materials import J2
from powdercompact.mesh import SphereOctant
from powdercompact.scene import Scene, SceneError

MATERIAL = {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0}


def j2():
    return J2(E=1000.0, nu=0.3, sigma_y=1.0)


def run(model, path, stop, every=None):
    """Rows of measures of ``model`` along ``path`` until ``stop`` (``every(inc)`` per
    increment too); returns (driver, rows)."""
    from powdercompact.driver import Driver  # lazy: keeps the geometry tests light

    rows = []

    def obs(inc):
        rows.append(inc.measures)
        if every is not None:
            every(inc)

    driver = Driver(model, observers=[obs])
    driver.run(path, stop)
    return driver, rows


# --------------------------------------------------------------------------- 1. geometry

def test_initial_densities_of_the_arrays():
    """One cube a0^3 holds 1, 2, 4 spheres: pi/6, pi sqrt(3)/8 = 0.6802, pi/(3 sqrt 2) =
    0.7405 (a0 = 2 R, 4 R / sqrt 3, 2 sqrt 2 R); the meshed octant gives fill x that."""
    assert initial_density("simple_cubic") == pytest.approx(math.pi / 6.0, rel=1e-15)
    assert initial_density("bcc") == pytest.approx(math.pi * math.sqrt(3.0) / 8.0, rel=1e-15)
    assert initial_density("fcc") == pytest.approx(math.pi / (3.0 * math.sqrt(2.0)), rel=1e-15)
    assert round(initial_density("bcc"), 4) == 0.6802
    assert round(initial_density("fcc"), 4) == 0.7405
    mesh = SphereOctant(1.0, 0, "H8")
    for array in ("bcc", "fcc"):
        model = LatticeCellModel(mesh, j2(), array=array)
        n = model.system.n_dofs
        m0 = model.measure(np.zeros(n), np.zeros(n),
                           {k: np.zeros(0, dtype=np.int64) for k in model.walls},
                           tuple(model.walls))
        assert model.initial_density == pytest.approx(model.fill * initial_density(array),
                                                      rel=1e-14)
        assert m0["density"] == pytest.approx(model.initial_density, rel=1e-14)
        assert (m0["Ex"], m0["Ez"], m0["Sz"], m0["n1"]) == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("array", ["bcc", "fcc"])
def test_contact_planes_start_at_the_contact_points(array):
    """At L = L0 each nearest plane passes through R0 m / |m| (the contact point) with the
    normal -m / |m| into the particle; the second neighbours' planes lie at L0 > R0."""
    lat = LATTICES[array]
    L = np.full(3, lat.half_side)
    for label, m in lat.families["nearest"]:
        w = LatticePlaneWall(label, np.arange(1), L, m, mirrors=False)
        p = np.array(m) / np.linalg.norm(m)
        assert w.gap(p[None])[0] == pytest.approx(0.0, abs=1e-15)
        assert w.gap(0.9 * p[None])[0] == pytest.approx(0.1, rel=1e-14)
        assert np.allclose(w.normal(p[None])[0], -p, rtol=0, atol=1e-15)
    for label, m in lat.families["second"]:
        w = LatticePlaneWall(label, np.arange(1), L, m)
        k = "xyz".index(label)
        pole = np.eye(3)[k]
        assert w.gap(pole[None])[0] == pytest.approx(lat.half_side - 1.0, rel=1e-14)
        assert w.normal(pole[None])[0].tolist() == (-pole).tolist()  # exactly an axis
        assert lat.half_side > 1.0  # beyond 2 R0 at the start


def test_lattice_plane_moves_with_the_stretch_and_acts_in_the_mirror_planes():
    """c = m * L: the plane c . x = |c|^2 / 2; on the mirror plane z = 0 the (1, 1, 1) plane
    acts through its trace (normal (1, 1, 0) / sqrt 2, gap within the plane); dg/dL against
    central differences."""
    L = np.array([1.1, 1.0, 0.9])
    w = LatticePlaneWall("n111", np.arange(1), L, (1.0, 1.0, 1.0))
    c = L
    x = np.array([[0.3, 0.4, 0.5], [0.6, 0.2, 0.0]])
    g = w.gap(x)
    assert g[0] == pytest.approx((c @ c / 2 - c @ x[0]) / np.linalg.norm(c), rel=1e-14)
    trace = np.array([c[0], c[1], 0.0])  # the line c . x = |c|^2 / 2 in z = 0
    assert g[1] == pytest.approx((c @ c / 2 - trace @ x[1]) / np.linalg.norm(trace), rel=1e-14)
    assert np.allclose(w.normal(x)[1], -trace / np.linalg.norm(trace), rtol=0, atol=1e-15)
    h = 1e-6
    fd = np.stack([(w.gap(x[:1], L + h * e) - w.gap(x[:1], L - h * e))[0] / (2 * h)
                   for e in np.eye(3)])
    assert np.allclose(w.dgap_dposition(x[:1])[0], fd, rtol=0, atol=1e-9)
    # the wall's force on a node of the mirror plane: f = lambda n + a roller reaction along z
    n = c / np.linalg.norm(c)
    f = np.zeros(6)
    f[3:] = -0.7 * n + np.array([0.0, 0.0, -0.3])  # internal force = the push into the body
    assert w.normal_forces(f, np.array([1]), x)[0] == pytest.approx(0.7, rel=1e-14)
    par = LatticePlaneWall("x", np.arange(1), L, (2.0, 0.0, 0.0))
    assert par.gap(np.array([[0.0, 0.5, 0.5]]))[0] == np.inf  # x = 0 never meets x = Lx
    with pytest.raises(ValueError, match="half-sides"):
        w.position = (1.0, 1.0)


def test_a_roller_keeps_its_axis_in_a_wall_frame():
    """A node on the mirror plane z = 0 held by the FCC plane (1, 1, 0) gets the frame (n, e_z,
    n x e_z): its roller u_z = 0 becomes the frame's component 1, not the global dof 2 read
    as local (which would hold a tangential component and free u_z)."""
    from powdercompact.solver.active_set import _base_in_frames
    from powdercompact.solver.constraints import Constraints, normal_frame

    base = Constraints(np.array([3 * 4 + 2, 3 * 5 + 0]), np.zeros(2))
    frames = {4: normal_frame(-np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0))}
    dofs, values = _base_in_frames(base, frames, 3)
    assert dofs.tolist() == [3 * 4 + 1, 3 * 5 + 0] and values.tolist() == [0.0, 0.0]
    assert np.abs(frames[4][1]).tolist() == [0.0, 0.0, 1.0]
    frames = {4: normal_frame(np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0))}  # no axis e_z
    with pytest.raises(ValueError, match="not along an axis"):
        _base_in_frames(base, frames, 3)


# ----------------------------------------------------- 2. the simple cubic cell reproduced

@pytest.mark.parametrize(("path", "stop"), [
    (Isostatic(), {"to_density": 0.535}),
    pytest.param(ClosedDie(), {"to_Ez": -0.03}, marks=pytest.mark.slow),
    pytest.param(Proportional(1.4 * math.pi), {"to_Ez": -0.03}, marks=pytest.mark.slow)])
def test_cube_axis_lattice_planes_are_the_simple_cubic_cell(path, stop):
    """The simple cubic lattice (three planes, c = 2 L e_k) against CubicCellModel's plane
    walls on the level-0 octant: the same increments and factorisations, displacements equal
    to 1e-12 R0 and Sigma to 1e-9 (the two compute the same numbers by different formulas);
    isostatic, where the six patches are alike, the contact radius, pressure and area too."""
    mesh = SphereOctant(1.0, 0, "H8")
    out = []
    for cls, kw in ((CubicCellModel, {}), (LatticeCellModel, {"array": "simple_cubic"})):
        us = []
        driver, rows = run(cls(mesh, j2(), **kw), path, stop_rule(**stop),
                           every=lambda inc, us=us: us.append(inc.cell.u))
        out.append((driver, rows, us))
    (d0, r0, u0), (d1, r1, u1) = out
    assert len(r1) == len(r0) > 3
    assert d1.counts.factorisations == d0.counts.factorisations
    for a, b, ua, ub in zip(r0, r1, u0, u1, strict=True):
        assert np.abs(ua - ub).max() <= 1e-12
        for k in ("Ex", "Ey", "Ez", "density"):
            assert b[k] == pytest.approx(a[k], rel=1e-12, abs=1e-15)
        for k in ("Sx", "Sy", "Sz"):
            assert b[k] == pytest.approx(a[k], rel=1e-9, abs=1e-12)
    assert r1[-1]["n1"] == 6.0
    if isinstance(path, Isostatic):  # all six patches alike: the contact measures agree too
        a, b = r0[-1], r1[-1]
        assert b["a1_R0"] == pytest.approx(a["a_R0"], rel=1e-12)
        assert b["p1"] == pytest.approx(a["pz"], rel=1e-9)
        assert b["As"] == pytest.approx(a["As"], rel=1e-12)


# --------------------------------------------------------- 3. Sigma against the stress

@pytest.mark.parametrize("array", ["bcc", "fcc"])
def test_sigma_from_contact_forces_is_the_volume_average_of_cauchy_stress(array):
    """Closed die to Ez = -0.04 on the level-0 octant: at every increment Sigma_ii from the
    contact forces equals (per_cell / (Lx Ly Lz)) int sigma_ii dv (-, compressive) to 1e-8 of
    max |Sigma|: sum_a f_int,a x_a = int sigma dv holds exactly for the discrete forces, so
    they differ by the equilibrium residual (Newton's tolerance 1e-8; measured <= 1.3e-10)."""
    from powdercompact.observers.fields import cauchy_stress, current_weights

    model = LatticeCellModel(SphereOctant(1.0, 0, "H8", focus="contacts"), j2(), array=array)
    errors = []

    def check(inc):
        integral = np.einsum("eqii,eq->i", cauchy_stress(inc), current_weights(inc))
        L = next(iter(model.walls.values())).position
        average = -model.lattice.per_cell / np.prod(L) * integral
        S = np.array([inc.measures[f"S{k}"] for k in "xyz"])
        errors.append(np.abs(S - average).max() / np.abs(S).max())

    _, rows = run(model, ClosedDie(), stop_rule(to_Ez=-0.04), every=check)
    assert len(rows) > 3 and rows[-1]["Sz"] > 0
    assert max(errors) <= 1e-8


# ------------------------------------------------------------------------------ 4. runs

@pytest.mark.parametrize(("array", "density", "n1"), [("bcc", 0.66, 8.0), ("fcc", 0.74, 12.0)])
def test_isostatic_lattice_loads_the_axes_alike(array, density, n1):
    """Isostatic on the level-0 octant (symmetric under permutations of the axes): Sx = Sy =
    Sz to 1e-6, every nearest contact touching, none of the second, and the pressure
    symmetric about each line of centres (m1 below 1e-6)."""
    model = LatticeCellModel(SphereOctant(1.0, 0, "H8", focus="contacts"), j2(), array=array)
    _, rows = run(model, Isostatic(), stop_rule(to_density=density))
    m = rows[-1]
    assert m["density"] == pytest.approx(density, abs=1e-9)
    for k in ("Sx", "Sy"):
        assert m[k] == pytest.approx(m["Sz"], rel=1e-6)
    assert m["Sz"] > 0 and m["p1"] > m["Sz"]
    assert (m["n1"], m["n2"]) == (n1, 0.0)
    assert m["m1"] < 1e-6
    for k in "xyz":  # a symmetric pressure: the stress is the work conjugate of the strain
        assert m[f"S{k}_work"] == pytest.approx(m[f"S{k}"], rel=1e-6)


def test_closed_die_bcc_holds_the_lateral_strains():
    """Closed die on the level-0 BCC octant: Ex = Ey = 0 exactly, Sx = Sy; the (1, 1, 1)
    line of centres turns away from z as Ez falls, so the contact pressure is no longer
    symmetric about it (m1 > 0) and Sz < Sx (the normal's z share shrinks)."""
    model = LatticeCellModel(SphereOctant(1.0, 0, "H8", focus="contacts"), j2(), array="bcc")
    _, rows = run(model, ClosedDie(), stop_rule(to_Ez=-0.04))
    m = rows[-1]
    assert m["Ez"] == pytest.approx(-0.04, abs=1e-12)
    assert m["Ex"] == 0.0 and m["Ey"] == 0.0
    assert m["Sx"] == pytest.approx(m["Sy"], rel=1e-9)
    assert 0 < m["Sz"] < m["Sx"]
    assert m["m1"] > 0.01
    # the asymmetric pressure parts the average stress from the strain's conjugate (measured
    # Sz_work / Sz - 1 = -5.5 %, Sx_work / Sx - 1 = +2.6 % here; docs/theory.md section 11)
    assert m["Sz_work"] < 0.99 * m["Sz"]


def test_proportional_straining_of_the_fcc_cell():
    """psi = 1.4 pi on the level-0 FCC octant: Ex = Ey = Ez / tan(psi), Sx = Sy; every
    nearest contact touching, the (1, 0, 1) and (0, 1, 1) ones alike."""
    model = LatticeCellModel(SphereOctant(1.0, 0, "H8", focus="contacts"), j2(), array="fcc")
    _, rows = run(model, Proportional(1.4 * math.pi), stop_rule(to_Ez=-0.01))
    m = rows[-1]
    assert m["Ez"] == pytest.approx(-0.01, abs=1e-12)
    assert m["Ex"] == pytest.approx(-0.01 / math.tan(1.4 * math.pi), rel=1e-9)
    assert m["Ey"] == m["Ex"]
    assert m["Sx"] == pytest.approx(m["Sy"], rel=1e-9)
    assert m["n1"] == 12.0 and 0 < m["Sx"] < m["Sz"]


def test_a_lattice_checkpoint_restores_the_stretch(tmp_path):
    """Every lattice wall's position is the vector L: a checkpoint stores it, a restore puts
    it back, and the next increment from the restored driver repeats the original's."""
    from powdercompact.driver import Driver
    from powdercompact.observers.checkpoint import load_checkpoint, restore, save_checkpoint

    def model():
        return LatticeCellModel(SphereOctant(1.0, 0, "H8", focus="contacts"), j2(),
                                array="bcc")

    a, _ = run(model(), ClosedDie(), stop_rule(to_Ez=-0.01))
    path = save_checkpoint(tmp_path / "ck.npz", a, {"geometry": {"array": "bcc"}})
    b = Driver(model())
    restore(b, load_checkpoint(path))
    for label, L in a.cell.positions.items():
        assert b.cell.positions[label].tolist() == L.tolist()
        assert b.model.walls[label].position.tolist() == L.tolist()
    for d in (a, b):
        d.run(ClosedDie(), stop_rule(to_Ez=-0.015))
    assert np.array_equal(a.cell.u, b.cell.u)


def scene(array, stage, mesh=None):
    return Scene.model_validate({
        "geometry": {"kind": "sphere3d", "array": array}, "mesh": {"level": 0, **(mesh or {})},
        "material": MATERIAL, "load": {"stage": [stage]}})


def test_lattice_scene_builds_the_lattice_model():
    from powdercompact.runner.build import build_model

    s = scene("fcc", {"kind": "isostatic", "to_density": 0.8}, {"focus": "contacts"})
    model = build_model(s)
    assert isinstance(model, LatticeCellModel) and model.mesh.focus == "contacts"
    assert sorted(model.walls) == ["n011", "n101", "n110", "x", "y", "z"]


@pytest.mark.parametrize(("array", "stage", "words"), [
    ("bcc", {"kind": "uniaxial", "to_Ez": -0.1}, ["[load.stage 1] kind", "uniaxial", "bcc"]),
    ("fcc", {"kind": "radial", "to_Er": -0.1}, ["[load.stage 1] kind", "radial", "fcc"]),
    ("bcc", {"kind": "isostatic", "to_density": 0.65}, ["density", "0.6802"]),
])
def test_lattice_scene_refuses_what_it_cannot_run(array, stage, words):
    with pytest.raises(SceneError) as err:
        scene(array, stage)
    for w in words:
        assert w in str(err.value)


def test_focus_is_a_key_of_the_octant_only():
    with pytest.raises(SceneError, match=r"\[mesh\] focus"):
        Scene.model_validate({"mesh": {"focus": "contacts"},
                              "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]}})


# ------------------------------------------------------------------------- slow runs

@pytest.mark.slow
@pytest.mark.parametrize(("array", "density", "n1"), [("bcc", 0.75, 8.0), ("fcc", 0.80, 12.0)])
def test_isostatic_lattice_run_at_level_1(array, density, n1):
    """Level-1 H8/P0 octant graded towards the contacts, isostatic to density 0.75 (BCC) and
    0.80 (FCC): reached without a cut-back, Sx = Sy = Sz to 1e-6 at every increment, the
    mean stress rising overall. Measured: BCC 13 increments, Sm 0.169 sigma_y at 0.75; FCC 14,
    Sm 0.376 at 0.80 (docs/theory.md section 11)."""
    model = LatticeCellModel(SphereOctant(1.0, 1, "H8", focus="contacts"), j2(), array=array)
    driver, rows = run(model, Isostatic(), stop_rule(to_density=density))
    assert rows[-1]["density"] == pytest.approx(density, abs=1e-9)
    assert driver.cutbacks == 0
    for m in rows:
        assert m["Sx"] == pytest.approx(m["Sz"], rel=1e-6)
        assert m["Sy"] == pytest.approx(m["Sz"], rel=1e-6)
        assert m["n1"] == n1
    assert rows[-1]["Sm"] > 5 * rows[1]["Sm"] > 0


@pytest.mark.slow
def test_closed_die_bcc_meets_its_second_neighbours():
    """Level-1 BCC closed die to Ez = -0.15: the pole reaches the plane of the neighbour at
    a along z once Lz = L0 e^Ez falls to about R0, i.e. near Ez = ln(sqrt(3) / 2) = -0.1438
    (the rigid estimate; the pole itself moves): the two z neighbours touch (n2 = 2) first
    between -Ez = 0.13 and 0.15 (measured at 0.1435), and not before."""
    model = LatticeCellModel(SphereOctant(1.0, 1, "H8", focus="contacts"), j2(), array="bcc")
    _, rows = run(model, ClosedDie(), stop_rule(to_Ez=-0.15))
    first = next(m for m in rows if m["n2"] > 0)
    assert -0.15 <= first["Ez"] <= -0.13
    assert first["n2"] == 2.0
    assert rows[-1]["Sz"] > 0 and rows[-1]["p2"] > 0


def pressed(array, mesh, delta, E=1.0, nu=0.3):
    """(F, a) of one nearest contact of the linear elastic (small strain) octant whose
    nearest planes stand at R0 - delta from the centre: F the whole contact's force, a the
    geometric mean of the contact edge found between nodes (g^(2/3), measures_2d.contact_extent)
    on the surface lines through the contact point (the mirror-plane meridians of a pole;
    the three patch edges x = y, y = z, x = z either side of the body diagonal)."""
    from powdercompact.cells.measures_3d import contact_radius
    from powdercompact.materials import LinearElastic
    from powdercompact.solver.active_set import solve_with_contact
    from powdercompact.solver.newton import NewtonOptions

    model = LatticeCellModel(mesh, LinearElastic(E=E, nu=nu), array=array, strain="small",
                             families=("nearest",))
    label, m = model.lattice.families["nearest"][-1]  # z for the cube cell
    m = np.array(m)
    for w in model.walls.values():
        w.position = np.full(3, 2.0 * (1.0 - delta) / np.linalg.norm(m))
    res = solve_with_contact(model.system, np.zeros(model.system.n_dofs),
                             model.system.initial_state(), model.base, list(model.walls.values()),
                             {k: np.zeros(0, dtype=np.int64) for k in model.walls},
                             newton_options=NewtonOptions(tol=1e-10, force_floor=1e-10))
    assert res.converged, res.message
    x = mesh.nodes + res.u.reshape(-1, 3)
    wall, held = model.walls[label], res.active[label]
    a = contact_radius(wall, x, model.contact_lines[label], held)
    F = float(wall.normal_forces(res.f_int, held, x).sum()) / model.lattice.share("nearest")
    return F, a


@pytest.mark.slow
def test_elastic_compression_along_111_matches_the_cube_axis_contact():
    """A small elastic compression (E = 1, nu = 0.3, delta = 0.01 R0) of the BCC octant along
    <111> against the same compression of the simple cubic octant along its axes, on one
    mesh (H8/P0 level 2, focus "contacts", grading 20, radial grading 3; 7395 dofs): the
    contact radius against Hertz's a(F) = (3 F R / (4 E*))^(1/3) (Johnson 1985, eq. 4.22).
    Measured: <111> +13.7 %, cube axis +10.7 % (the mesh's edge estimate: 19 and 9 held
    nodes; the pole-graded level-1 H27 mesh of tests/test_contact_3d.py is at +2.3 %): the
    tilted plane and its rotated frames add at most the mesh's own difference between the two
    contact points, asserted 5 % apart and each within 20 % of Hertz. The forces at equal
    delta differ by the sphere's own compliance (8 contacts against 6): 0.894 measured."""
    mesh = SphereOctant(1.0, 2, "H8", grading=20.0, radial_grading=3.0, focus="contacts")
    E_star = 1.0 / (1.0 - 0.3**2)
    error = {}
    for array in ("bcc", "simple_cubic"):
        F, a = pressed(array, mesh, 0.01)
        error[array] = a / (3.0 * F / (4.0 * E_star)) ** (1.0 / 3.0) - 1.0
    assert abs(error["bcc"] - error["simple_cubic"]) <= 0.05
    assert max(abs(e) for e in error.values()) <= 0.20
