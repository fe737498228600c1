"""The 3D cell's measures (measures_3d.measures through CubicCellModel) on a homogeneous box.

As tests/test_unitcell_closed_form.py does for the 2D cell: the box [0, R0]^3 (2 x 2 x 2 H8/P0,
its faces x = R0, y = R0, z = R0 the "surface" under the three walls, its corners (R0, 0, 0),
(0, R0, 0), (0, 0, R0) the "poles") deforms homogeneously, so its state follows from the
strains alone (Hencky elasticity with the exponential-map J2 return, exact for a fixed
principal frame; de Souza Neto, Peric & Owen 2008, Box 14.3):

    tau_m = K (Ex + Ey + Ez), q = tau_zz - tau_xx = clip(2 G (Ez - Ex), -sigma_y, sigma_y),
    sigma = tau / J, J = exp(Ex + Ey + Ez).

Every face node is held, so each wall's octant force is F_k = -sigma_kk L_m L_n, and
(measures_3d's module docstring): S_k = F_k / (L_m L_n) = -sigma_kk, L_k (the whole wall) = 4 F_k,
density = R0^3 / (Lx Ly Lz), E_k = ln(L_k / R0). The patch's semi-axes are measured on the
meridians: on a flat face the last held node is the face's edge and the next open node lies at
the same coordinate, so a_m = L_m: the patch has reached its face's edge and is measured
(measures_3d.patch_area: the held face, L_m L_n), so A_k / (pi R0^2) = L_m L_n / pi,
p_k = F_k / (L_m L_n) = S_k, a = sqrt(4 Lx Ly / pi),
b = (sqrt(4 Ly Lz / pi) + sqrt(4 Lx Lz / pi)) / 2,
Sr = (Sx + Sy) / 2, Sm = (Sx + Sy + Sz) / 3, S = Sz - Sr, As = 2 (Ax + Ay + Az) / (pi R0^2).
Uniaxially (no x, y walls) the free faces' sigma_xx = 0 fixes Ex = Ey, read at the poles:
elastic, Ex = Ez (2G/3 - K) / (2K + 2G/3).

The finite-element solution of a homogeneous state is exact (patch test): round-off, bound
1e-10 relative (2D: 2e-13 measured).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.cells.model_3d import CubicCellModel
from powdercompact.driver import Driver
from powdercompact.loadpaths import ClosedDie, Uniaxial, stop_rule
from powdercompact.materials import J2
from powdercompact.mesh.box import Box

E, NU, SY = 1000.0, 0.3, 1.5
K, G = E / (3 * (1 - 2 * NU)), E / (2 * (1 + NU))
R0 = 1.0
TOL = 1e-10


def _box():
    mesh = Box((R0, R0, R0), (2, 2, 2), "H8")
    X = mesh.nodes
    mesh.node_sets["surface"] = np.unique(np.concatenate([mesh.node_sets[f"{a}1"]
                                                          for a in "xyz"]))
    mesh.face_sets["surface"] = np.concatenate([mesh.face_sets[f"{a}1"] for a in "xyz"])
    for i, a in enumerate("xyz"):
        pole = np.zeros(3)
        pole[i] = R0
        mesh.node_sets[f"pole_{a}"] = np.nonzero(np.all(np.abs(X - pole) < 1e-12, axis=1))[0]
    return mesh


def _run(path, walls, stop):
    model = CubicCellModel(_box(), J2(E, NU, SY), R0=R0, walls=walls)
    rows = []
    Driver(model, observers=[lambda inc: rows.append(inc.measures)]).run(path, stop)
    return model, rows


def _expected(Ex, Ey, Ez, walls):
    tau_m = K * (Ex + Ey + Ez)
    q = float(np.clip(2 * G * (Ez - Ex), -SY, SY))
    J = math.exp(Ex + Ey + Ez)
    sigma = {"x": (tau_m - q / 3) / J, "y": (tau_m - q / 3) / J, "z": (tau_m + 2 * q / 3) / J}
    L = {"x": R0 * math.exp(Ex), "y": R0 * math.exp(Ey), "z": R0 * math.exp(Ez)}
    out = {"Ex": Ex, "Ey": Ey, "Ez": Ez, "Er": 0.5 * (Ex + Ey), "H_R0": L["z"] / R0,
           "density": R0**3 / (L["x"] * L["y"] * L["z"])}
    radius = {}
    for k in "xyz":
        m, n = (c for c in "xyz" if c != k)
        held = k in walls
        S = -sigma[k] if held else 0.0
        out[f"S{k}"] = S
        out[f"L{k}"] = 4.0 * S * L[m] * L[n]
        # a held face is wholly in contact: the patch has reached its edges, and is measured
        # (measures_3d.patch_area: the face itself), p = F / area = S, a = sqrt(4 area / pi)
        out[f"p{k}"] = S if held else 0.0
        out[f"A{k}_A0"] = L[m] * L[n] / math.pi if held else 0.0  # 4 octants over 4 pi R0^2
        if held:
            radius[k] = math.sqrt(4.0 * L[m] * L[n] / math.pi)
    out["a"] = radius.get("z", 0.0)
    out["b"] = 0.5 * (radius.get("x", 0.0) + radius.get("y", 0.0))
    out["Sr"] = 0.5 * (out["Sx"] + out["Sy"])
    out["Sm"] = (out["Sx"] + out["Sy"] + out["Sz"]) / 3.0
    out["S"] = out["Sz"] - out["Sr"]
    out["pr"] = 0.5 * (out["px"] + out["py"])
    out["As"] = 2.0 * (out["Ax_A0"] + out["Ay_A0"] + out["Az_A0"])
    out["Lr"] = out["Lx"] + out["Ly"]
    return out


def _check(m, want):
    scale = max(abs(v) for v in want.values())
    for key, v in want.items():
        assert m[key] == pytest.approx(v, rel=TOL, abs=TOL * scale), key


def test_a_box_in_closed_die_gives_every_cubic_measure_in_closed_form():
    """Ez to -0.02 with x, y held at R0: plastic from |2 G Ez| = sigma_y (Ez = -0.0020)."""
    model, rows = _run(ClosedDie(), ("top", "lateral"), stop_rule(to_Ez=-0.02))
    assert model.volume == pytest.approx(R0**3, rel=1e-14)
    assert len(rows) >= 3
    for m in rows:
        _check(m, _expected(m["Ex"], m["Ey"], m["Ez"], "xyz"))
        assert m["Ex"] == 0.0 and m["Ey"] == 0.0
    last = rows[-1]
    assert last["Ez"] == pytest.approx(-0.02, abs=1e-12)
    # past yield q = -sigma_y: Sz - Sx = sigma_y / J = 1.5 e^0.02
    assert last["S"] == pytest.approx(SY * math.exp(0.02), rel=TOL)
    assert last["Sz_sy"] == pytest.approx(last["Sz"] / SY, rel=1e-15)


def test_a_box_pressed_uniaxially_bulges_at_its_poles_by_the_elastic_ratio():
    """Ez to -1e-3 (elastic: Sz about 1.0 < 1.5), x and y free: Ex = Ey read at the poles
    = Ez (2G/3 - K) / (2K + 2G/3) = -nu Ez (sigma_xx = 0; exact in log strains)."""
    model, rows = _run(Uniaxial(), ("top",), stop_rule(to_Ez=-1e-3))
    last = rows[-1]
    ratio = (2 * G / 3 - K) / (2 * K + 2 * G / 3)
    assert ratio == pytest.approx(-NU, rel=1e-14)  # (2G - 3K) / (6K + 2G) = -nu
    Ez = last["Ez"]
    assert last["Ex"] == pytest.approx(ratio * Ez, rel=1e-9)
    assert last["Ey"] == pytest.approx(last["Ex"], rel=1e-12)
    _check(last, _expected(last["Ex"], last["Ey"], Ez, "z"))
    assert last["Sx"] == 0.0 and last["px"] == 0.0 and last["Ax_A0"] == 0.0


def test_the_contact_tolerance_is_five_percent_of_the_yield_displacement_of_a_face_edge():
    """penetration_tol = 0.05 sigma_y / E x the shortest edge of the surface faces: the box's
    faces are squares of side R0 / 2 (their diagonals R0 / sqrt 2 are no edges), so
    0.05 x 1.5 / 1000 x 0.5 = 3.75e-5; the floors 1e-6 R0 and 1e-5 E R0^2 = 0.01."""
    model = CubicCellModel(_box(), J2(E, NU, SY), R0=R0)
    assert model.penetration_tol == pytest.approx(3.75e-5, rel=1e-14)
    assert model.length_floor == pytest.approx(1e-6, rel=1e-15)
    assert model.force_floor == pytest.approx(0.01, rel=1e-15)


def test_a_lattice_cell_with_no_contact_has_strains_and_density_and_nothing_else():
    """BCC (L0 = 2 / sqrt 3, two particles per cube) at half-sides L = (1.2, 1.1, 1.0) with no
    held node: E_k = ln(L_k / L0), density = 2 x 0.5 / (1.2 x 1.1 x 1.0) for a meshed octant of
    volume 0.5; every stress, contact count, area, radius and pressure 0 (no contact is no
    pressure, not an undefined one)."""
    from powdercompact.cells.measures_3d import LATTICES, lattice_measures

    lat = LATTICES["bcc"]
    L = np.array([1.2, 1.1, 1.0])
    m = lattice_measures(R0, lat, L, np.zeros((1, 3)), {}, 0.5)
    L0 = 2.0 / math.sqrt(3.0)
    for i, k in enumerate("xyz"):
        assert m[f"E{k}"] == pytest.approx(math.log(L[i] / L0), rel=1e-14)
        assert m[f"S{k}"] == 0.0 and m[f"S{k}_work"] == 0.0
    assert m["Er"] == pytest.approx(0.5 * math.log(1.2 * 1.1 / L0**2), rel=1e-14)
    assert m["H_R0"] == pytest.approx(1.0 / L0 * R0, rel=1e-14)
    assert m["density"] == pytest.approx(1.0 / 1.32, rel=1e-14)
    for i in "12":
        assert (m[f"n{i}"], m[f"A{i}_A0"], m[f"a{i}_R0"], m[f"p{i}"], m[f"m{i}"]) == (0, 0, 0, 0,
                                                                                      0)
    assert m["As"] == 0.0 and m["pz"] == 0.0 and m["a_R0"] == 0.0


def test_the_initial_density_of_each_array_is_its_closed_form():
    """Touching spheres in a cube of side 2 L0: pi / 6 (simple cubic, L0 = 1), pi sqrt(3) / 8
    (BCC, L0 = 2 / sqrt 3, 2 per cube), pi / (3 sqrt 2) (FCC, L0 = sqrt 2, 4 per cube)."""
    from powdercompact.cells.measures_3d import initial_density

    assert initial_density("simple_cubic") == pytest.approx(math.pi / 6.0, rel=1e-15)
    assert initial_density("bcc") == pytest.approx(math.pi * math.sqrt(3.0) / 8.0, rel=1e-15)
    assert initial_density("fcc") == pytest.approx(math.pi / (3.0 * math.sqrt(2.0)), rel=1e-15)
    with pytest.raises(ValueError, match="array 'hcp': built are simple_cubic, bcc, fcc"):
        initial_density("hcp")


def test_the_pressure_asymmetry_is_the_first_moment_in_the_contact_plane():
    """The n111 contact at L = (1, 1, 1): c = (1, 1, 1), the contact point c / 2. Two nodes
    of force 1, one at c / 2 and one at c / 2 + 0.2 e_x; the latter's offset within the plane
    is 0.2 (e_x - n (n . e_x)) = 0.2 (2, -1, -1) / 3, of length 0.2 sqrt(6) / 3; over the force
    2 and the radius sqrt(area / pi) = 0.5: m = 0.2 sqrt(6) / 3 = 0.1633."""
    from powdercompact.cells.measures_3d import pressure_asymmetry
    from powdercompact.contact.wall import LatticePlaneWall

    wall = LatticePlaneWall("n111", np.arange(2), (1.0, 1.0, 1.0), (1.0, 1.0, 1.0))
    xs = np.array([[0.5, 0.5, 0.5], [0.7, 0.5, 0.5]])
    m = pressure_asymmetry(wall, xs, np.array([1.0, 1.0]), math.pi * 0.25)
    assert m == pytest.approx(0.2 * math.sqrt(6.0) / 3.0, rel=1e-14)
    # symmetric about the line of centres: none
    sym = np.array([[0.6, 0.5, 0.5], [0.4, 0.5, 0.5]])
    assert pressure_asymmetry(wall, sym, np.array([1.0, 1.0]), math.pi * 0.25) == pytest.approx(
        0.0, abs=1e-15)


def test_a_contact_line_is_ordered_by_the_angle_from_the_contact_point_at_any_radius():
    """measures_3d.contact_lines on a sphere of radius 2 (not 1: the angle is taken from the
    unit vectors): five surface nodes on the meridian z = 0 from (2, 0, 0) to (0, 2, 0), numbered
    out of order; the contact point along x is held by the planes y = 0 and z = 0, and only
    z = 0 holds three or more of them: one half-line, ordered 0, 22.5, 45, 67.5, 90 degrees."""
    from powdercompact.cells.measures_3d import contact_lines

    deg = np.radians([45.0, 90.0, 0.0, 67.5, 22.5])
    X = 2.0 * np.stack([np.cos(deg), np.sin(deg), np.zeros(5)], axis=1)
    lines = contact_lines(X, np.arange(5), (1.0, 0.0, 0.0))
    assert len(lines) == 1 and len(lines[0]) == 1
    np.testing.assert_array_equal(lines[0][0], [2, 4, 0, 3, 1])


def test_the_arrays_have_their_coordination_numbers_and_the_octant_its_share():
    """Nearest neighbours 6 (simple cubic), 8 (BCC), 12 (FCC), second neighbours 6 along the
    cube axes (Kittel, Introduction to Solid State Physics, ch. 1, table 2); the octant holds
    count / 8 contacts of a family over its planes there: 6 / (8 x 3), 8 / 8, 12 / (8 x 3)."""
    from powdercompact.cells.measures_3d import LATTICES

    assert {k: v.count for k, v in LATTICES.items()} == {
        "simple_cubic": {"nearest": 6}, "bcc": {"nearest": 8, "second": 6},
        "fcc": {"nearest": 12, "second": 6}}
    assert LATTICES["simple_cubic"].share("nearest") == 0.25
    assert LATTICES["bcc"].share("nearest") == 1.0 and LATTICES["bcc"].share("second") == 0.25
    assert LATTICES["fcc"].share("nearest") == 0.5
    # the neighbours' centres c = m L: FCC's nearest at (1, 1, 0) L0 and its permutations, the
    # second neighbours of every array at 2 L0 along each cube axis
    fams = {k: {f: {m for _, m in v} for f, v in lat.families.items()}
            for k, lat in LATTICES.items()}
    axes = {(2.0, 0.0, 0.0), (0.0, 2.0, 0.0), (0.0, 0.0, 2.0)}
    assert fams["fcc"] == {"nearest": {(1.0, 1.0, 0.0), (1.0, 0.0, 1.0), (0.0, 1.0, 1.0)},
                           "second": axes}
    assert fams["bcc"] == {"nearest": {(1.0, 1.0, 1.0)}, "second": axes}
    assert fams["simple_cubic"] == {"nearest": axes}


def test_one_held_bcc_contact_gives_its_count_area_radius_and_pressure():
    """BCC, the n111 wall holding one node with lambda = 1 and a contact radius 0.2: the octant
    holds the whole of that contact's share (8 / 8), so n1 = 8 contacts per particle, a1 = 0.2,
    A1 / (4 pi) = 8 pi 0.04 / (4 pi) = 0.08, p1 = 1 / (pi 0.04) = 7.958."""
    from powdercompact.cells.measures_3d import LATTICES, lattice_measures
    from powdercompact.contact.wall import LatticePlaneWall

    lat = LATTICES["bcc"]
    L = np.full(3, lat.half_side)
    wall = LatticePlaneWall("n111", np.arange(1), L, (1.0, 1.0, 1.0))
    x = np.array([[0.5, 0.5, 0.5]]) * lat.half_side
    m = lattice_measures(R0, lat, L, x, {"n111": (wall, np.array([0]), np.array([1.0]),
                                                  "nearest", 0.2)}, 0.5)
    assert m["n1"] == 8.0 and m["n2"] == 0.0
    assert m["a1_R0"] == pytest.approx(0.2, rel=1e-14)
    assert m["A1_A0"] == pytest.approx(0.08, rel=1e-14)
    assert m["p1"] == pytest.approx(1.0 / (math.pi * 0.04), rel=1e-14)
    assert m["As"] == pytest.approx(0.08, rel=1e-14) and m["pz"] == m["p1"]


def test_a_contact_with_no_surface_line_through_it_has_radius_zero():
    """measures_3d.contact_radius over the lines through the contact point: with none (a mesh
    with no surface nodes on the planes through the line of centres) there is no edge to
    measure and the radius is 0, not an arbitrary length."""
    from powdercompact.cells.measures_3d import LATTICES, contact_radius
    from powdercompact.contact.wall import LatticePlaneWall

    lat = LATTICES["bcc"]
    wall = LatticePlaneWall("n111", np.arange(3), np.full(3, lat.half_side), (1.0, 1.0, 1.0))
    x = np.array([[0.5, 0.5, 0.5]]) * lat.half_side
    assert contact_radius(wall, x, [], np.array([0])) == 0.0
