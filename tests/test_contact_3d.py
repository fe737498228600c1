"""Rigid frictionless walls in 3D (section "3d"): the ContactWall protocol on (n, 3) points,
held dofs 3 n + k, 3 x 3 rotated nodal frames; numbers in docs/theory.md section 8 ("In 3D").

1. A plane of three components: gap, normal, touching position, the section check; the 3D
   normal frame is orthonormal and right-handed with n as its first axis.
2. Upsetting a perfectly plastic cube between frictionless plane walls, driven by the wall
   (the active set finds the contact): wall force sigma_y A / J_e at every increment, the
   closed form of the homogeneous solution (docs/theory.md section 11), to 1e-8.
3. The same cube turned by a general rotation, with the symmetry planes and the wall turned
   with it (every boundary node in a 3 x 3 frame, the wall's own nodes in normal frames): the
   axis-aligned displacements rotated, the same wall force.
4. (slow) 3D Hertz: the sphere octant pressed against one plane wall normal to z; the contact
   radius and the centre pressure against Hertz's a(F) and p0(F) within 3 %.
"""

from __future__ import annotations

import numpy as np
import pytest

from powdercompact.assembly.loads import face_load, normal_pressure
from powdercompact.assembly.system import MechanicalSystem
from powdercompact.cells.measures_2d import contact_extent
from powdercompact.contact import PlaneWall
from powdercompact.elements import get_family
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh import Box, SphereOctant
from powdercompact.solver.active_set import solve_with_contact
from powdercompact.solver.constraints import Constraints, normal_frame
from powdercompact.solver.newton import NewtonOptions

SY, E_CUBE = 1.0, 1000.0


def rollers(mesh, frame=None):
    """u . e_k = 0 on the symmetry planes x, y, z = 0 (in ``frame`` rows when given)."""
    ns = mesh.node_sets
    dofs = np.unique(np.concatenate([3 * ns[f"{a}0"] + k for k, a in enumerate("xyz")]))
    frames = {}
    if frame is not None:
        nodes = np.unique(np.concatenate([ns[f"{a}0"] for a in "xyz"]))
        frames = {int(i): frame for i in nodes}
    return Constraints(dofs, np.zeros(len(dofs)), frames)


def rotation() -> np.ndarray:
    """A general proper rotation: 40 degrees about (1, 2, 2) / 3."""
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    th = np.radians(40.0)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


# ------------------------------------------------------------------- 1. the protocol in 3D

def test_plane_wall_in_3d_gap_normal_and_section():
    n = np.array([1.0, -2.0, 2.0]) / 3.0
    w = PlaneWall("w", np.arange(3), 0.5, normal=n, origin=(0.1, 0.2, 0.3))
    x = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.3, -0.4, 0.9]])
    ref = (x - (np.array([0.1, 0.2, 0.3]) - 0.5 * n)) @ n
    assert np.allclose(w.gap(x), ref, atol=1e-15)
    assert np.allclose(w.normal(x), np.tile(n, (3, 1)), rtol=0, atol=1e-15)
    assert np.allclose(w.dgap_dposition(x), 1.0)
    s = w.touching_position(x)
    assert w.gap(x, s).min() == pytest.approx(0.0, abs=1e-15)
    f = np.arange(9.0)
    assert np.allclose(w.normal_forces(f, np.array([0, 2]), x), f.reshape(3, 3)[[0, 2]] @ n)
    w.check_section("3d")
    with pytest.raises(ValueError, match="3 components"):
        w.check_section("axisymmetric")
    with pytest.raises(ValueError, match="3 components"):
        PlaneWall("t", [], 1.0).check_section("3d")
    with pytest.raises(ValueError, match="same number of components"):
        PlaneWall("t", [], 1.0, normal=(0, 0, -1), direction=(0, 1))
    with pytest.raises(ValueError, match="tangent plane"):
        w.tangent(x)


@pytest.mark.parametrize("n", [(0.0, 0.0, -1.0), (1.0, 2.0, 2.0), (0.3, -0.1, 1e-3),
                               (-1.0, 1e-17, 0.0)])
def test_normal_frame_3d_is_orthonormal_right_handed(n):
    n = np.asarray(n) / np.linalg.norm(n)
    R = normal_frame(n)
    assert np.array_equal(R[0], n)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-15)


def test_rotation_of_3d_frames_is_block_diagonal():
    R = normal_frame(np.array([1.0, 2.0, 2.0]) / 3.0)
    rot = Constraints.rotation_of(9, {1: R}).toarray()
    assert np.array_equal(rot[3:6, 3:6], R)
    assert np.array_equal(rot[:3, :3], np.eye(3)) and np.array_equal(rot[6:, 6:], np.eye(3))
    assert not rot[:3, 3:].any() and not rot[6:, :6].any()


# ------------------------------------------------ 2. and 3. upsetting a plastic cube by a wall

def upset_by_wall(element, pressure, Q=None):
    """The cube octant [0, 1]^3 (distorted 2^3 Box on rollers) compressed by a rigid plane wall
    at z = H, H = 0.97 ... 0.7 in 10 increments; yields (H, u, wall force, mesh) per increment.
    Q: the whole problem turned by Q (mesh, symmetry planes and wall)."""
    material = J2(E_CUBE, 0.3, SY)
    mesh = Box((1.0, 1.0, 1.0), (2, 2, 2), element, distortion=0.3, seed=8)
    if Q is not None:
        mesh.nodes = mesh.nodes @ Q.T
    system = MechanicalSystem(mesh, material, section="3d", strain="finite", pressure=pressure)
    base = rollers(mesh, None if Q is None else Q.T)
    normal = np.array([0.0, 0.0, -1.0]) if Q is None else Q @ np.array([0.0, 0.0, -1.0])
    wall = PlaneWall("top", mesh.node_sets["z1"], 1.0, normal=normal)
    wall.check_section("3d")
    u, state = np.zeros(system.n_dofs), system.initial_state()
    active = {"top": np.zeros(0, dtype=np.int64)}
    # the floors of docs/theory.md section 7 (the unit cell's): 1e-5 E L^2 and 1e-6 L
    options = NewtonOptions(tol=1e-10, force_floor=1e-5 * E_CUBE, length_floor=1e-6)
    for H in np.linspace(0.97, 0.7, 10):
        wall.position = H
        res = solve_with_contact(system, u, state, base, [wall], active, newton_options=options)
        assert res.converged, res.message
        u, state, active = res.u, res.state, res.active
        x = mesh.nodes + u.reshape(-1, 3)
        force = float(wall.normal_forces(res.f_int, active["top"], x).sum())
        yield H, u, force, mesh, active, state, material


@pytest.mark.parametrize(("element", "pressure"), [("H8", "P0"), ("H27", "P1")],
                         ids=["H8-P0", "H27-P1"])
def test_plastic_cube_upset_by_wall_force_is_sigma_y_area(element, pressure):
    """Every top node held (the whole face in contact), the wall force sigma_y A / J_e to 1e-8
    with A the current top area (1 + u_x)(1 + u_y) and J_e = exp(-sigma_y / (3 K)) (Kirchhoff
    yield), at every increment; every point plastic at the end."""
    state = None
    for _H, u, force, mesh, active, state, material in upset_by_wall(element, pressure):  # noqa: B007
        ns = mesh.node_sets
        assert np.array_equal(active["top"], ns["z1"])
        ux, uy = u[3 * ns["x1"]], u[3 * ns["y1"] + 1]
        assert np.ptp(ux) <= 1e-10 and np.ptp(uy) <= 1e-10
        area = (1.0 + ux.mean()) * (1.0 + uy.mean())
        J_e = np.exp(-SY / (3.0 * material.K))
        assert force == pytest.approx(SY * area / J_e, rel=1e-8)
    assert np.all(state["alpha"] > 0.0)


def test_turned_cube_upset_by_turned_wall_matches_the_aligned_one():
    """The rotated problem (3 x 3 frames on every symmetry node, normal frames at the wall's
    own nodes) gives Q u of the aligned one to 1e-9 of max |u| and the same force to 1e-9."""
    Q = rotation()
    aligned = list(upset_by_wall("H8", "P0"))
    turned = list(upset_by_wall("H8", "P0", Q))
    for (_, u0, f0, *_), (_, u1, f1, *_) in zip(aligned, turned, strict=True):
        scale = np.abs(u0).max()
        assert np.abs(u0.reshape(-1, 3) @ Q.T - u1.reshape(-1, 3)).max() <= 1e-9 * scale
        assert f1 == pytest.approx(f0, rel=1e-9)


# ------------------------------------------------------------------------- 4. 3D Hertz

def meridian_extent(mesh, x, wall, held, plane, along):
    """Contact half-width along the surface meridian in the plane x_plane = 0, the coordinate
    ``along`` measured from the pole (measures_2d.contact_extent: g^(2/3) to zero)."""
    ns = mesh.node_sets
    nodes = np.intersect1d(ns["surface"], ns[f"{'xyz'[plane]}0"])
    nodes = nodes[np.argsort(x[nodes, along])]
    return contact_extent(x[nodes, along], wall.gap(x[nodes]), np.isin(nodes, held))


@pytest.mark.slow
@pytest.mark.parametrize("delta", [0.01, 0.02])
def test_sphere_octant_hertz_contact_radius_and_pressure(delta):
    """Linear elastic sphere (E = 1, nu = 0.3, R = 1, small strain) on rollers, the plane wall
    z = 1 - delta: the octant is a quarter of one contact of a sphere pressed between two rigid
    plates. H27/P1 octant at level 1, grading 20 towards the poles, radial grading 3 (7395
    dofs; 50-70 s each on the loaded machine). Hertz (Johnson 1985, eqs. 4.22-4.23), F the
    whole contact's force (4 times the octant's), E* = E / (1 - nu^2): a = (3 F R / (4 E*))^(1/3),
    p0 = 3 F / (2 pi a^2). The contact radius (the geometric mean of the half-widths on the two
    meridians x = 0, y = 0, found between nodes) and the pole's pressure (its contact force over
    its consistent tributary area, int N_pole dA) within 3 % of them. Measured: a +2.3 % and
    +2.6 %, p0 -0.2 % and -0.6 % at delta = 0.01 and 0.02 (a = 0.105, 0.149)."""
    E, nu = 1.0, 0.3
    mesh = SphereOctant(1.0, level=1, element="H27", grading=20.0, radial_grading=3.0)
    system = MechanicalSystem(mesh, LinearElastic(E, nu), section="3d", strain="small",
                              pressure="P1")
    wall = PlaneWall("top", mesh.node_sets["surface"], 1.0 - delta, normal=(0.0, 0.0, -1.0))
    res = solve_with_contact(system, np.zeros(system.n_dofs), system.initial_state(),
                             rollers(mesh), [wall], {"top": np.zeros(0, dtype=np.int64)},
                             newton_options=NewtonOptions(tol=1e-10, force_floor=1e-10))
    assert res.converged, res.message
    x = mesh.nodes + res.u.reshape(-1, 3)
    held = res.active["top"]
    lam = wall.normal_forces(res.f_int, held, x)
    F = 4.0 * float(lam.sum())
    a = np.sqrt(meridian_extent(mesh, x, wall, held, 0, 1)
                * meridian_extent(mesh, x, wall, held, 1, 0))
    pole = int(mesh.node_sets["pole_z"][0])
    tributary = face_load(mesh.nodes, mesh.face_sets["surface"], get_family("H27").face,
                          normal_pressure(1.0))
    p0 = float(lam[held == pole][0]) / abs(tributary[3 * pole + 2])
    E_star = E / (1.0 - nu**2)
    a_hertz = (3.0 * F / (4.0 * E_star)) ** (1.0 / 3.0)
    p0_hertz = 3.0 * F / (2.0 * np.pi * a_hertz**2)
    print(f"delta {delta}: held {len(held)}, a {a:.5f} ({a / a_hertz - 1:+.4f}), "
          f"p0 {p0:.5f} ({p0 / p0_hertz - 1:+.4f}), F {F:.4e}")
    assert a == pytest.approx(a_hertz, rel=0.03)
    assert p0 == pytest.approx(p0_hertz, rel=0.03)
