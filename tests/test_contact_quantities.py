"""Overlap, force and free surface per contact: the history columns of DEM contact laws.

Each test states where its number comes from: exact areas of revolution of straight pieces
(frustums: pi (r1 + r2) x length), the inscribed polyline's second-order area deficit, the
definitions of docs/scene.md ("history.csv"), the stop key's Ez = ln(1 - delta/R0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.cells.measures_2d import edge_position, free_surface, revolved_area
from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import Driver
from powdercompact.io.history import read_history
from powdercompact.loadpaths import ClosedDie, Uniaxial, stop_rule
from powdercompact.loadpaths.stops import delta_of_ez, ez_of_delta
from powdercompact.materials import J2
from powdercompact.mesh import QuarterDisk
from powdercompact.observers.history import history_columns
from powdercompact.runner import run_scene
from powdercompact.scene import Scene, SceneError

E, NU, SY = 1000.0, 0.3, 1.0
A0 = 4.0 * math.pi


# -- the areas of revolution -----------------------------------------------------------------

# a cylinder of radius 1 and height 1 capped by the disk z = 1: side 2 pi, cap pi
CAN = np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_revolved_area_is_exact_on_straight_pieces():
    """Side 2 pi r h, disk pi r^2, and pieces cut at fractional node indices: from s = 0.5
    (z = 0.5 on the side) to 1.5 (r = 0.5 on the cap), pi (1 x 0.5 x 2) + pi (1 - 0.25)."""
    assert revolved_area(CAN, 0.0, 2.0) == pytest.approx(3.0 * math.pi, rel=1e-15)
    assert revolved_area(CAN, 0.0, 1.0) == pytest.approx(2.0 * math.pi, rel=1e-15)
    assert revolved_area(CAN, 1.0, 2.0) == pytest.approx(math.pi, rel=1e-15)
    assert revolved_area(CAN, 0.5, 1.5) == pytest.approx(1.75 * math.pi, rel=1e-15)
    assert revolved_area(CAN, 0.25, 0.75) == pytest.approx(math.pi, rel=1e-15)
    assert revolved_area(CAN, 1.5, 1.5) == 0.0 and revolved_area(CAN, 1.6, 1.4) == 0.0


def test_a_cone_is_pi_r_times_its_slant():
    """The cone r = 1 - z, 0 <= z <= 1, in three unequal pieces: pi r s = pi sqrt 2."""
    cone = np.array([[1.0, 0.0], [0.7, 0.3], [0.2, 0.8], [0.0, 1.0]])
    assert revolved_area(cone, 0.0, 3.0) == pytest.approx(math.pi * math.sqrt(2.0), rel=1e-14)


def test_edge_position_is_the_fraction_of_the_open_segment():
    """j + (edge - c_j) / (c_j+1 - c_j) from the last held node j; 0 without contact, the last
    index when every node is held."""
    coord = np.array([0.0, 1.0, 3.0, 4.0])
    held = np.array([True, True, False, False])
    assert edge_position(coord, held, 1.5) == pytest.approx(1.25, rel=1e-15)
    assert edge_position(coord, held, 1.0) == 1.0
    assert edge_position(coord, np.zeros(4, bool), 0.0) == 0.0
    assert edge_position(coord, np.ones(4, bool), 4.0) == 3.0


def test_free_surface_is_the_line_between_the_edges_on_both_halves():
    """The can's whole surface twice (both halves): 6 pi; free between the lateral edge at
    z = 0.5 (s = 0.5) and the top edge at r = 0.5 (s = 1.5): 2 x 1.75 pi; contacts that
    overlap leave no free surface."""
    whole, free = free_surface(CAN, 0.5, 1.5)
    assert whole == pytest.approx(6.0 * math.pi, rel=1e-15)
    assert free == pytest.approx(3.5 * math.pi, rel=1e-15)
    assert free_surface(CAN, 0.0, 2.0)[1] == pytest.approx(whole, rel=1e-15)
    assert free_surface(CAN, 1.5, 0.5)[1] == 0.0


def _undeformed(level):
    model = UnitCellModel(QuarterDisk(level=level), J2(E, NU, SY))
    n = model.mesh.nodes.size
    none = np.array([], dtype=np.int64)
    return model.measure(np.zeros(n), np.zeros(n), {"top": none, "lateral": none},
                         ("top", "lateral"))


def test_before_contact_the_whole_surface_is_free_and_converges_to_the_sphere():
    """No held node: psi_free = 1 exactly. The inscribed surface line's area falls short of
    4 pi R0^2 by O(h^2): a quarter of it per level (measured 1.6e-3 at level 2, 4.1e-4 at 3,
    1.0e-4 at 4), and below 1e-3 at level 3."""
    deficit = []
    for level in (2, 3, 4):
        m = _undeformed(level)
        assert m["psi_free"] == 1.0 and m["Afree_A0"] == m["Asurf_A0"]
        deficit.append(1.0 - m["Asurf_A0"])
    assert 0 < deficit[1] < 1e-3
    assert deficit[0] / deficit[1] == pytest.approx(4.0, rel=0.03)
    assert deficit[1] / deficit[2] == pytest.approx(4.0, rel=0.03)


# -- a closed-die run: the contact and free areas add up to the deformed surface ----------------

def _line_area(x):
    """Both halves' area of revolution of the surface line x (equator to pole), written out."""
    r, z = x[:, 0], x[:, 1]
    return 2.0 * math.pi * float(np.sum((r[1:] + r[:-1]) * np.hypot(np.diff(r), np.diff(z))))


def _contact_area(x, held, edge, axis):
    """Both halves' area of the deformed surface in one contact: from its centre (x[0]) along
    the held nodes to the point of the first open segment where coordinate ``axis`` (0: r, 1: z)
    is ``edge`` (docs/scene.md, "history.csv": the contact from the edge placed between nodes);
    and that open segment's excess area over its projection on the wall (both halves)."""
    j = int(np.nonzero(held)[0].max())
    w = (edge - x[j, axis]) / (x[j + 1, axis] - x[j, axis])
    line = np.vstack([x[:j + 1], x[j] + w * (x[j + 1] - x[j])])
    (r0, z0), (r1, z1) = x[j], x[j + 1]
    length = math.hypot(r1 - r0, z1 - z0)
    if axis == 0:  # the piece's frustum is no smaller than its projection on the plane
        slope = _line_area(x[[j, j + 1]]) - 2.0 * math.pi * (r1**2 - r0**2)
    else:  # on the cylinder r = r0: 2 pi (2 r0 + w (r1 - r0)) w L against 4 pi r0 w dz
        slope = 4.0 * math.pi * r0 * (length - abs(z1 - z0)) + 2.0 * math.pi * (r0 - r1) * length
    return _line_area(line), slope


@pytest.fixture(scope="module")
def closed_die():
    model = UnitCellModel(QuarterDisk(level=1), J2(E, NU, SY))
    rows = []

    def record(inc):
        x = (model.mesh.nodes + inc.cell.u.reshape(-1, 2))[model.surface]
        held = {k: np.isin(model.surface, inc.cell.active[k]) for k in ("top", "lateral")}
        rows.append((inc.measures, x, held))

    Driver(model, observers=[record]).run(ClosedDie(), stop_rule(to_Ez=-0.2))
    return rows


def test_contact_and_free_areas_add_up_to_the_deformed_surface(closed_die):
    """At every increment of closed die to Ez = -0.2 (level 1): Asurf_A0 is the deformed
    surface line's area (written out here) to 1e-12; the two polar contacts and the lateral
    band measured on that line up to the edges a and b, plus Afree_A0, give it to 1e-9. Each
    contact's area on the line differs from its flat 2 pi a^2 (both poles) or 4 pi R b only on
    the cut open segment (the held nodes lie on the wall): the polar one is no smaller (a
    frustum is no smaller than its projection) and larger by less than the whole segment's
    excess; the band's within the whole segment's 4 pi R (L - dz) + 2 pi (R - r) L."""
    for m, x, held in closed_die:
        whole = _line_area(x)
        assert m["Asurf_A0"] * A0 == pytest.approx(whole, rel=1e-12)
        top, top_slope = _contact_area(x[::-1], held["top"][::-1], m["a_R0"], 0)
        band, band_slope = _contact_area(x, held["lateral"], m["b_R0"], 1)
        assert (top + band + m["Afree_A0"] * A0) == pytest.approx(whole, rel=1e-9)
        flat_top, flat_band = 2.0 * math.pi * m["a_R0"] ** 2, m["Ar_A0"] * A0  # both poles
        assert flat_top * (1 - 1e-6) <= top <= flat_top + top_slope + 1e-12
        assert abs(band - flat_band) <= band_slope + 1e-6 * flat_band
        assert m["psi_free"] == pytest.approx(m["Afree_A0"] / m["Asurf_A0"], rel=1e-15)


def test_the_free_surface_fraction_falls_with_density(closed_die):
    """psi_free below 1 once in contact, falling as the density rises: over every 0.01 of
    density it falls (the node-by-node growth of the contacts makes single steps jump)."""
    density = np.array([m["density"] for m, _, _ in closed_die])
    psi = np.array([m["psi_free"] for m, _, _ in closed_die])
    assert np.all(psi < 1.0) and np.all(np.diff(density) > 0)
    grid = np.arange(density[0], density[-1], 0.01)
    coarse = np.interp(grid, density, psi)
    assert len(grid) >= 5 and np.all(np.diff(coarse) < 0)
    assert psi[-1] < 0.8 * psi[0]


# -- the columns -------------------------------------------------------------------------------

def test_force_and_free_surface_columns_follow_the_walls():
    """Fz with the top wall, Fr with the lateral one; the free surface in axisymmetry and the
    simple cubic cell (not the BCC and FCC ones, which write each family's overlap and force);
    the cubic cell's x and y walls with their approaches; plane strain has no F / (sigma_y
    R0^2) (its forces are per unit thickness)."""
    top = history_columns(("top",), "axisymmetric")
    assert {"Fz_syR02", "Asurf_A0", "Afree_A0", "psi_free"} <= set(top)
    assert "Fr_syR02" not in top
    lateral = history_columns(("lateral",), "axisymmetric")
    assert "Fr_syR02" in lateral and "Fz_syR02" not in lateral
    plane = history_columns(("top", "lateral"), "plane_strain")
    assert not {"Fz_syR02", "Fr_syR02", "psi_free", "Asurf_A0"} & set(plane)
    cube = history_columns(("top", "lateral"), "3d")
    assert {"Fx_syR02", "Fy_syR02", "Fz_syR02", "delta_x_R0", "delta_y_R0"} <= set(cube)
    assert {"psi_free", "Asurf_A0", "Afree_A0"} <= set(cube) and "Fr_syR02" not in cube
    lattice = history_columns(("top", "lateral"), "3d", "bcc")
    assert "psi_free" not in lattice and {"delta1_R0", "F1_syR02"} <= set(lattice)
    cube_top = history_columns(("top",), "3d")
    assert "Fz_syR02" in cube_top and not {"Fx_syR02", "delta_x_R0"} & set(cube_top)


def test_forces_are_the_wall_loads_over_sigma_y_R0_squared(tmp_path):
    """Fz = Lz / (sigma_y R0^2) = pi (R/R0)^2 Sz (eq. 7) and Fr = Lr / (sigma_y R0^2) = 4 pi
    (R/R0)(H/R0) Sr (eq. 6), with R0 = 2 and sigma_y = 2 so that a missing division shows."""
    scene = Scene.model_validate({
        "geometry": {"radius": 2.0}, "mesh": {"level": 0},
        "material": {"E": 2000.0, "sigma_y": 2.0},
        "load": {"stage": [{"kind": "closed_die", "to_Ez": -0.03}]}})
    h = read_history(run_scene(scene, tmp_path).out_dir / "history.csv")
    np.testing.assert_allclose(h["Fz_syR02"], math.pi * h["R_R0"] ** 2 * h["Sz_sy"], rtol=1e-12)
    np.testing.assert_allclose(h["Fr_syR02"], 4 * math.pi * h["R_R0"] * h["H_R0"] * h["Sr_sy"],
                               rtol=1e-12)
    assert np.all(h["Fz_syR02"] > 0)


# -- the stop key on the overlap -----------------------------------------------------------------

def test_delta_and_ez_are_one_map():
    """Ez = ln(1 - delta/R0) and back (H = R0 - delta): ln(0.9) at 0.1."""
    assert ez_of_delta(0.1) == pytest.approx(math.log(0.9), rel=1e-15)
    assert delta_of_ez(math.log(0.9)) == pytest.approx(0.1, rel=1e-14)
    assert delta_of_ez(ez_of_delta(1e-6)) == pytest.approx(1e-6, rel=1e-9)


def test_a_stage_lands_on_its_overlap(tmp_path):
    """Uniaxial to_delta_R0 = 0.03: the last row's delta_z_R0 = 1 - H/R0 is 0.03 to the 1e-9
    landing of Ez (delta = 1 - e^Ez: the same to 1e-9 x e^Ez)."""
    scene = Scene.model_validate({"mesh": {"level": 0},
                                  "load": {"stage": [{"kind": "uniaxial", "to_delta_R0": 0.03}]}})
    h = read_history(run_scene(scene, tmp_path).out_dir / "history.csv")
    assert h["delta_z_R0"][-1] == pytest.approx(0.03, abs=1e-9)
    assert np.all(h["delta_z_R0"][:-1] < 0.03)


@pytest.mark.parametrize(("stages", "needle"), [
    ([{"kind": "closed_die", "to_delta_R0": 0.5}],
     "[load.stage 1] to_delta_R0: impossible target 0.5: this closed_die stage closes the pores "
     "(density 0.999) at delta_R0 = 0.3327"),  # 1 - (2/3) / 0.999
    ([{"kind": "closed_die", "to_delta_R0": 0.1}, {"kind": "unload"},
      {"kind": "closed_die", "to_delta_R0": 0.05}],
     "[load.stage 3] to_delta_R0: must exceed the delta_R0 where the stage starts (0.1)"),
    ([{"kind": "proportional", "psi_pi": 1.0, "to_delta_R0": 0.1}],
     "[load.stage 1] to_delta_R0: H is held fixed on a proportional stage with psi_pi = 1"),
    ([{"kind": "radial", "to_delta_R0": 0.1}],
     '[load.stage 1] to_delta_R0: not a stop key for kind = "radial" (H is free'),
    ([{"kind": "uniaxial", "to_delta_R0": 0.95}],
     "[load.stage 1] to_delta_R0: must be < 0.95 (got 0.95)"),
    ([{"kind": "uniaxial", "to_delta_R0": 0.0}],
     "[load.stage 1] to_delta_R0: must be > 0 (got 0.0)"),
    ([{"kind": "uniaxial", "to_delta_R0": 0.1, "to_Ez": -0.1}],
     "[load.stage 1] stop key: give exactly one of"),
])
def test_unreachable_overlaps_are_refused_naming_the_key(stages, needle):
    with pytest.raises(SceneError) as err:
        Scene.model_validate({"load": {"stage": stages}})
    assert needle in str(err.value)


def test_isostatic_closes_the_pores_at_a_third_of_the_closed_die_strain():
    """Isostatic: Ez = ln((2/3) / 0.999) / 3 = -0.1348 when the pores close, delta = 0.1261;
    just below passes, just above is refused."""
    full = -math.expm1(math.log((2.0 / 3.0) / 0.999) / 3.0)
    Scene.model_validate({"load": {"stage": [{"kind": "isostatic", "to_delta_R0": full - 1e-6}]}})
    with pytest.raises(SceneError, match="closes the pores"):
        Scene.model_validate({"load": {"stage": [{"kind": "isostatic",
                                                  "to_delta_R0": full + 1e-6}]}})


def test_the_lattice_cells_refuse_the_overlap_key():
    with pytest.raises(SceneError, match=r'to_delta_R0: array = "fcc" has no top wall'):
        Scene.model_validate({"geometry": {"kind": "sphere3d", "array": "fcc"},
                              "load": {"stage": [{"kind": "closed_die", "to_delta_R0": 0.05}]}})


def test_a_stage_short_of_its_overlap_says_so_in_delta():
    """The failure names to_delta_R0 and the delta reached (1 - e^Ez)."""
    rule = stop_rule(to_delta_R0=0.2)
    assert rule.quantity == "Ez" and rule.target == pytest.approx(math.log(0.8), rel=1e-15)
    err = rule.failure({"Ez": math.log(0.9), "density": 0.9}, "the pores closed")
    assert str(err).startswith("target to_delta_R0 = 0.2 not reached: the pores closed; "
                               "the stage reached delta_R0 = 0.1 ")


def test_uniaxial_delta_rule_reaches_the_same_state_as_to_ez():
    """to_delta_R0 = 0.02 and to_Ez = ln(0.98) end on the same wall position (to 1e-12)."""
    ends = []
    for rule in (stop_rule(to_delta_R0=0.02), stop_rule(to_Ez=math.log(0.98))):
        model = UnitCellModel(QuarterDisk(level=0), J2(E, NU, SY), walls=("top",))
        last = []
        Driver(model, observers=[lambda inc, last=last: last.append(inc.measures)]).run(
            Uniaxial(), rule)
        ends.append(last[-1]["H_R0"])
    assert ends[0] == pytest.approx(ends[1], abs=1e-12)
    assert ends[0] == pytest.approx(0.98, abs=1e-9)


# -- the cubic cell: every face wall's force and approach --------------------------------------

def test_the_cubic_cell_writes_each_walls_force_and_approach(tmp_path):
    """Proportional straining of the level-0 octant (psi_pi = 1.35: Ex = Ey != Ez): delta_k =
    1 - e^(E_k), and F_k = 4 Sigma_k L_m L_n / (sigma_y R0^2) (measures_3d: Sigma_k = F_k octant /
    (L_m L_n), four octants per wall), with R0 = 2 and sigma_y = 2 so a missing division shows."""
    scene = Scene.model_validate({
        "geometry": {"kind": "sphere3d", "radius": 2.0}, "mesh": {"level": 0},
        "material": {"E": 2000.0, "sigma_y": 2.0},
        "load": {"stage": [{"kind": "proportional", "psi_pi": 1.35, "to_Ez": -0.01}]}})
    h = read_history(run_scene(scene, tmp_path).out_dir / "history.csv")
    for k, (m, n) in {"x": "yz", "y": "xz", "z": "xy"}.items():
        E = {"x": h["Ex"], "y": h["Ey"], "z": h["Ez"]}
        np.testing.assert_allclose(h[f"delta_{k}_R0"], -np.expm1(E[k]), rtol=0, atol=1e-15)
        np.testing.assert_allclose(h[f"F{k}_syR02"], 4 * h[f"S{k}_sy"] * np.exp(E[m] + E[n]),
                                   rtol=1e-12)
        assert np.all(h[f"F{k}_syR02"] > 0)
    assert np.all(h["delta_x_R0"] < h["delta_z_R0"])  # psi = 1.35 pi: |dEr| < |dEz|


# -- convergence read at the overlap -----------------------------------------------------------

def test_convergence_reads_the_contact_law_at_an_overlap():
    """``--at delta_z_R0=V`` reads pz, F and a where the approach reaches V (linear between
    rows: the mid-point of two rows here); a to_delta_R0 stage's default points are a quarter,
    half, three quarters and all of its overlap."""
    from powdercompact.studies.convergence import default_points, quantities

    columns = {"delta_z_R0": np.array([0.0, 0.02, 0.04]), "pz_sy": np.array([0.0, 2.0, 3.0]),
               "Fz_syR02": np.array([0.0, 0.2, 0.6]), "a_R0": np.array([0.0, 0.1, 0.3]),
               "Ez": np.log1p(-np.array([0.0, 0.02, 0.04]))}
    q = quantities(columns, {"delta_z_R0": [0.03]})
    read = {k: v for k, v in q.items() if "@" in k}
    assert read == pytest.approx({"pz_sy@delta_z_R0=0.03": 2.5, "Fz_syR02@delta_z_R0=0.03": 0.4,
                                  "a_R0@delta_z_R0=0.03": 0.2}, rel=1e-14)
    scene = Scene.model_validate({"load": {"stage": [{"kind": "uniaxial", "to_delta_R0": 0.1}]}})
    assert default_points(scene) == {"delta_z_R0": [0.025, 0.05, 0.075, 0.1]}


def test_convergence_refuses_another_read_point(tmp_path, capsys):
    """Exit 2 naming the --at quantity, before the scene is read (the scene here is bad too,
    so that nothing could run if the --at check let it through)."""
    from powdercompact.cli import main

    scene = tmp_path / "s.toml"
    scene.write_text('[[load.stage]]\nkind = "uniaxial"\nto_delta_R0 = 0.97\n')
    assert main(["convergence", str(scene), "--out", str(tmp_path / "c"), "--at",
                 "delta_r_R0=0.01"]) == 2
    assert "--at delta_r_R0: the quantities are read at Ez, density or delta_z_R0" in (
        capsys.readouterr().err)
    assert not (tmp_path / "c").exists()


def test_small_strain_to_an_overlap_warns_as_to_ez():
    """to_delta_R0 = 0.06 is Ez = ln(0.94) = -0.0619: beyond the 5 % of small strain."""
    from powdercompact.runner.build import build_model
    from powdercompact.runner.setup_warnings import scene_warnings

    for delta, warned in ((0.06, True), (0.045, False)):
        scene = Scene.model_validate({"mesh": {"level": 0}, "kinematics": {"strain": "small"},
                                      "load": {"stage": [{"kind": "uniaxial",
                                                          "to_delta_R0": delta}]}})
        lines = [w for w in scene_warnings(scene, build_model(scene)) if "small" in w]
        assert bool(lines) == warned
        if warned:
            assert "to 6.19 % compression" in lines[0]


# -- impingement: a 3D patch that has reached its cell face's edge --------------------------------

def test_patch_area_is_the_held_nodes_share_of_the_projected_faces():
    """A unit square face at z = 1: one held corner carries a quarter of it (the bilinear N_a
    integrates to A/4 on a parallelogram), all four the whole; with every surface node held,
    the level-0 octant's faces projected on z = 0 cover the polygon of its equator nodes (the
    shoelace area, written out here) to 1e-12."""
    from powdercompact.cells.measures_3d import patch_area
    from powdercompact.mesh.octant import SphereOctant

    x = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]])
    face = np.array([[0, 1, 2, 3]])
    assert patch_area(x, face, np.array([2]), 2) == pytest.approx(0.25, rel=1e-14)
    assert patch_area(x, face, np.arange(4), 2) == pytest.approx(1.0, rel=1e-14)
    assert patch_area(x, face, np.array([], dtype=np.int64), 2) == 0.0
    mesh = SphereOctant(level=0)
    X, surface = mesh.nodes, mesh.node_sets["surface"]
    rim = surface[np.abs(X[surface, 2]) < 1e-12]
    rim = rim[np.argsort(np.arctan2(X[rim, 1], X[rim, 0]))]
    poly = np.vstack([[0.0, 0.0], X[rim, :2]])
    shoelace = 0.5 * abs(np.sum(poly[:, 0] * np.roll(poly[:, 1], -1)
                                - np.roll(poly[:, 0], -1) * poly[:, 1]))
    assert patch_area(X, mesh.face_sets["surface"], surface, 2) == pytest.approx(shoelace,
                                                                                 rel=1e-12)


@pytest.fixture(scope="module")
def impinged_cube():
    """Isostatic straining of the level-0 octant to density 0.95: the patches reach their face
    edges at density 0.86 (a = L = 0.823 R0), from where the ellipse pi a_x a_y / 4 would read
    a = L exactly and pz = F / (pi L^2 / 4)."""
    from powdercompact.loadpaths import Isostatic
    from powdercompact.runner.build import build_model

    scene = Scene.model_validate({"geometry": {"kind": "sphere3d"}, "mesh": {"level": 0},
                                  "load": {"stage": [{"kind": "isostatic",
                                                      "to_density": 0.95}]}})
    model = build_model(scene)
    rows = []

    def record(inc):
        x = model.mesh.nodes + inc.cell.u.reshape(-1, 3)
        every_wall = np.unique(np.concatenate([np.asarray(inc.cell.active[k], dtype=np.int64)
                                               for k in "xyz"]))
        rows.append((inc.measures, x, np.asarray(inc.cell.active["z"]), every_wall))

    Driver(model, observers=[record]).run(Isostatic(), stop_rule(to_density=0.95))
    return model, rows


def test_before_impingement_the_patch_is_the_quarter_ellipse_of_its_semi_axes(impinged_cube):
    """While the z patch lies inside its face (density below 0.85), its area is the octant's
    quarter ellipse pi a_x a_y / 4 = pi a^2 / 4 (a = sqrt(a_x a_y)): pz = (Lz / 4) / (pi a^2 /
    4) and Az_A0 = 4 (pi a^2 / 4) / (4 pi R0^2) = a^2 / (4 R0^2) (R0 = 1), to 1e-12."""
    model, rows = impinged_cube
    inside = [m for m, _, held, _ in rows if m["density"] < 0.85 and len(held)]
    assert len(inside) >= 5
    for m in inside:
        quarter = math.pi * m["a"] ** 2 / 4.0
        assert m["pz"] == pytest.approx(m["Lz"] / 4.0 / quarter, rel=1e-12)
        assert m["Az_A0"] == pytest.approx(m["a"] ** 2 / 4.0, rel=1e-12)


def test_past_impingement_the_patch_area_is_measured(impinged_cube):
    """Past the edge the z patch's area lies between the faces it holds wholly and those it
    touches (projected shoelace areas, written out here), a = sqrt(4 area / pi) no longer
    reads L_x, and pz is Fz over that area: the mean of the nodal pressures on their shares."""
    model, rows = impinged_cube
    faces = model.mesh.face_sets["surface"][:, :4]
    past = [(m, x, held) for m, x, held, _ in rows if m["density"] > 0.87]
    assert len(past) >= 2
    for m, x, held in past:
        on = np.isin(faces, held)
        xy = x[faces][:, :, :2]
        shoelace = 0.5 * np.abs(np.sum(xy[:, :, 0] * np.roll(xy[:, :, 1], -1, axis=1)
                                       - np.roll(xy[:, :, 0], -1, axis=1) * xy[:, :, 1],
                                       axis=1))
        whole, touched = shoelace[on.all(axis=1)].sum(), shoelace[on.any(axis=1)].sum()
        area = math.pi * m["a_R0"] ** 2 / 4.0  # the octant's share of the patch, R0 = 1
        assert whole <= area <= touched
        Lx = math.exp(m["Ex"])
        assert abs(m["a_R0"] - Lx) > 1e-3
        assert m["pz_sy"] * area == pytest.approx(m["Fz_syR02"] / 4.0, rel=1e-12)
        assert m["Az_A0"] == pytest.approx(area / math.pi, rel=1e-12)
    before = [m for m, _, _, _ in rows if m["density"] < 0.85]
    assert all(m["a_R0"] < math.exp(m["Ex"]) for m in before)


def test_each_lateral_wall_has_its_own_approach():
    """delta_x = 1 - e^Ex and delta_y = 1 - e^Ey, each from its own strain (the load paths
    move x and y together, so a run alone would not tell them apart): 0.1 and 0.2."""
    from types import SimpleNamespace

    from powdercompact.observers.history import history_row

    inc = SimpleNamespace(measures={"Ex": math.log(0.9), "Ey": math.log(0.8), "H_R0": 0.7,
                                    "R_R0": 0.85})
    row = history_row(inc, ("delta_x_R0", "delta_y_R0", "delta_z_R0", "delta_r_R0"))
    assert row == pytest.approx({"delta_x_R0": 0.1, "delta_y_R0": 0.2, "delta_z_R0": 0.3,
                                 "delta_r_R0": 0.15}, rel=1e-14)


def test_the_lattice_cells_write_each_familys_overlap_and_force(tmp_path):
    """BCC, isostatic (Ex = Ey = Ez = E) on the level-0 octant, R0 = 2, sigma_y = 2: the
    nearest plane bisects c = L (1, 1, 1), L = (2 R0 / sqrt 3) e^E, so delta1 = 1 - e^E; the
    second (c = 2 L e_k) is at L: delta2 = 1 - (2 / sqrt 3) e^E < 0, a gap; one nearest
    contact's force is its mean pressure times its area, p1 pi a1^2 (over sigma_y R0^2)."""
    scene = Scene.model_validate({
        "geometry": {"kind": "sphere3d", "array": "bcc", "radius": 2.0}, "mesh": {"level": 0},
        "material": {"E": 2000.0, "sigma_y": 2.0},
        "load": {"stage": [{"kind": "isostatic", "to_density": 0.70}]}})
    h = read_history(run_scene(scene, tmp_path).out_dir / "history.csv")
    np.testing.assert_allclose(h["delta1_R0"], -np.expm1(h["Ez"]), rtol=0, atol=1e-14)
    np.testing.assert_allclose(h["delta2_R0"], 1.0 - 2.0 / math.sqrt(3.0) * np.exp(h["Ez"]),
                               rtol=0, atol=1e-14)
    assert np.all(h["delta2_R0"] < 0)
    np.testing.assert_allclose(h["F1_syR02"], h["p1_sy"] * math.pi * h["a1_R0"] ** 2,
                               rtol=1e-12)
    assert np.all(h["F1_syR02"] > 0) and np.all(h["F2_syR02"] == 0.0)


def test_the_octants_free_surface_before_contact_converges_to_the_sphere():
    """No held node: psi_free = 1 exactly; the octant's faces (corner quadrilaterals) fall
    short of the sphere's 4 pi R0^2 by O(h^2), a quarter per level once asymptotic (measured
    1.06e-2, 2.69e-3, 6.74e-4 at levels 1, 2, 3: ratios 3.93, 3.98), to 3 %."""
    from powdercompact.cells.measures_3d import free_surface_3d
    from powdercompact.mesh.octant import SphereOctant

    deficit = []
    for level in (1, 2, 3):
        mesh = SphereOctant(level=level)
        m = free_surface_3d(mesh.nodes, mesh.face_sets["surface"], [], 1.0)
        assert m["psi_free"] == 1.0 and m["Afree_A0"] == m["Asurf_A0"]
        deficit.append(1.0 - m["Asurf_A0"])
    assert deficit[0] / deficit[1] == pytest.approx(4.0, rel=0.03)
    assert deficit[1] / deficit[2] == pytest.approx(4.0, rel=0.03)


def test_the_octants_free_surface_lies_between_its_untouched_and_partly_held_faces(
        impinged_cube):
    """At every increment of the isostatic run: the free area is at least that of the faces
    with no held corner and at most that of the faces not wholly held (each face's free part
    is the integral of 1 - sum of its held nodes' N_a), areas over A0 of the eight octants;
    psi_free falls over every 0.05 of density, and below 0.5 at density 0.95."""
    from powdercompact.cells.measures_3d import patch_area

    model, rows = impinged_cube
    faces = model.mesh.face_sets["surface"]
    every = np.arange(len(model.mesh.nodes))
    psi, density = [], []
    for m, x, _, inc_held in rows:
        on = np.isin(faces[:, :4], inc_held)
        untouched = patch_area(x, faces[~on.any(axis=1)], every, None)
        partial = patch_area(x, faces[~on.all(axis=1)], every, None)
        free = m["Afree_A0"] * 4.0 * math.pi / 8.0
        assert untouched * (1 - 1e-12) <= free <= partial * (1 + 1e-12)
        psi.append(m["psi_free"])
        density.append(m["density"])
    grid = np.arange(density[0], density[-1], 0.05)
    assert len(grid) >= 5 and np.all(np.diff(np.interp(grid, density, psi)) < 0)
    assert psi[-1] < 0.5


# -- the particle's volume change ---------------------------------------------------------------

def _revolved_volume(x):
    """Both halves' volume of the quadrant bounded by the axis, the plane z = 0 and the surface
    line x (equator to pole), by Pappus: 2 pi int r dA over the polygon (origin, surface), int r
    dA = (1/6) sum (r_i + r_i+1)(r_i z_i+1 - r_i+1 z_i); written out here."""
    p = np.vstack([[0.0, 0.0], x])
    r, z = p[:, 0], p[:, 1]
    r1, z1 = np.roll(r, -1), np.roll(z, -1)
    return 2.0 * 2.0 * math.pi * float(np.sum((r + r1) * (r * z1 - r1 * z)) / 6.0)


def test_the_volume_change_is_the_deformed_mesh_s_volume():
    """Uniaxial, J2, finite strain, Q4/P0 level 1 to Ez = -0.1: dV_V0 = sum (J - 1) dV / sum dV
    is the volume of revolution of the deformed boundary (straight-sided cells: exact, the
    axis and the plane z = 0 being straight) over the undeformed one, minus 1, to 1e-12; and
    it is small and negative (the elastic compression of a plastically incompressible body,
    of order Sm / K)."""
    from powdercompact.observers.history import volume_change

    model = UnitCellModel(QuarterDisk(level=1), J2(E, NU, SY), walls=("top",))
    ref = _revolved_volume(model.mesh.nodes[model.surface])
    got = []

    def record(inc):
        x = (model.mesh.nodes + inc.cell.u.reshape(-1, 2))[model.surface]
        got.append((volume_change(inc), _revolved_volume(x) / ref - 1.0))

    Driver(model, observers=[record]).run(Uniaxial(), stop_rule(to_Ez=-0.1))
    change = np.array(got)
    np.testing.assert_allclose(change[:, 0], change[:, 1], rtol=0, atol=1e-12)
    assert np.all(change[:, 0] < 0) and np.all(change[:, 0] > -3e-3)
    assert ref == pytest.approx(2.0 * model.volume, rel=1e-12)  # both halves of sum dV
