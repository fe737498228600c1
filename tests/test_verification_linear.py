"""Verification of the assembled element formulations against exact linear-elastic mathematics.

Requirements checked (numbers in docs/theory.md, "Verification"):

1. Patch test: every family, displacement-only and each mixed pair of MIXED_PAIRS, on a
   distorted Rectangle, reproduces a linear displacement field and its constant stress exactly.
2. Convergence: the L2 displacement error against Lame's thick cylinder (plane strain) and the
   thick hollow sphere (axisymmetric) falls as h^(p+1) (least-squares slope of log e vs log h).
3. Locking: at nu = 0.4999 the mixed elements keep their accuracy and order; the
   displacement-only linear elements (Q4, T3) lock.
4. The small-strain stiffness is symmetric, positive semi-definite with exactly the rigid-body
   null space of the section, positive definite once constrained; rigid motions give no force.
5. The finite-strain tangent equals a central finite difference of the assembled internal force.

Material: LinearElastic(E = 1, nu); lengths of order 1, so forces scale with E L^2 = 1.
"""

from __future__ import annotations

import numpy as np
import pytest
from fd_tangent import central_difference_tangent

from powdercompact.assembly.geometry import quadrature_geometry
from powdercompact.assembly.loads import edge_load, radial_pressure
from powdercompact.assembly.system import MechanicalSystem
from powdercompact.elements import FAMILIES, MIXED_PAIRS
from powdercompact.materials import LinearElastic
from powdercompact.mesh import QuarterAnnulus, Rectangle
from powdercompact.solver.newton import Constraints, NewtonOptions, newton

E, NU = 1.0, 0.3
SECTIONS = ("plane_strain", "axisymmetric")
# (family, pressure space): every family displacement-only, then every offered mixed pair
FORMULATIONS = [(name, "none") for name in FAMILIES] + list(MIXED_PAIRS.items())
FORM_IDS = [f"{el}-{pr}" if pr != "none" else el for el, pr in FORMULATIONS]
OPTIONS = NewtonOptions(tol=1e-10, force_floor=1e-12 * E)  # force scale E L^2, L = 1


def solve_linear(system, dofs, values, f_ext=None):
    """Elastic small-strain solve by the Newton driver (one correction for a linear problem)."""
    dofs = np.asarray(dofs)
    res = newton(system, np.zeros(system.n_dofs), system.initial_state(),
                 Constraints(dofs, np.asarray(values, dtype=float)), f_ext, OPTIONS)
    assert res.converged, res.message
    return res


def point_coordinates(system):
    """Physical coordinates (e, q, 2) of the system's quadrature points."""
    return np.einsum("qa,eai->eqi", system.geom.N, system.mesh.nodes[system.mesh.cells])


# ------------------------------------------------------------------------ 1. patch tests

PATCH_A = np.array([[2.0e-3, -1.5e-3], [0.7e-3, -1.1e-3]])  # general grad u (plane strain)
PATCH_C = np.array([3.0e-4, -2.0e-4])
ALPHA, BETA, GAMMA = 1.3e-3, -0.8e-3, 5.0e-4  # axisymmetric u_r = alpha r, u_z = beta z + gamma


def patch_field(section, X):
    """Exact linear field u (..., 2) and its constant 3x3 displacement gradient H.

    Plane strain admits every linear field u = A x + c: its stress is constant, so div sigma = 0.
    In axisymmetry the hoop strain u_r / r enters. u_r = alpha r gives eps_rr = eps_tt = alpha,
    constant, and u_z = beta z + gamma gives eps_zz = beta: the stress is constant with
    sigma_rr = sigma_tt, so the radial equilibrium d sigma_rr/dr + (sigma_rr - sigma_tt)/r = 0
    holds. A constant u_r = c (or a term u_r = k z) gives eps_tt = c/r (k z / r), not constant,
    and sigma_rr - sigma_tt != 0 leaves the radial equation unbalanced: such fields are not
    equilibrium solutions and need not be reproduced, so the axisymmetric patch uses only
    alpha, beta, gamma (radial stretch, axial stretch, axial translation).
    """
    if section == "plane_strain":
        H = np.zeros((3, 3))
        H[:2, :2] = PATCH_A
        return X @ PATCH_A.T + PATCH_C, H
    u = np.stack([ALPHA * X[..., 0], BETA * X[..., 1] + GAMMA], axis=-1)
    return u, np.diag([ALPHA, BETA, ALPHA])


def hooke(H, material):
    """sigma = lambda tr(eps) I + 2 G eps for the constant gradient H (3, 3)."""
    eps = 0.5 * (H + H.T)
    return material.lam * np.trace(eps) * np.eye(3) + 2.0 * material.G * eps


@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_patch_linear_field_and_constant_stress(element, pressure, section):
    """Req. 1: boundary values of an exact linear field give that field inside (1e-10 relative)
    and the constant Hooke stress at every quadrature point, on cells distorted by 0.3."""
    origin = (0.0, 0.0) if section == "axisymmetric" else (0.3, -0.2)  # the axis is included
    mesh = Rectangle(1.0, 1.0, 4, 4, element=element, origin=origin, distortion=0.3, seed=7)
    material = LinearElastic(E, NU)
    system = MechanicalSystem(mesh, material, section=section, strain="small", pressure=pressure)
    u_exact, H = patch_field(section, mesh.nodes)
    boundary = np.unique(np.concatenate(list(mesh.node_sets.values())))
    dofs = (2 * boundary[:, None] + np.arange(2)).ravel()
    res = solve_linear(system, dofs, u_exact[boundary].ravel())
    u = res.u.reshape(-1, 2)
    assert np.max(np.abs(u - u_exact)) <= 1e-10 * np.max(np.abs(u_exact))
    sigma = hooke(H, material)
    assert np.max(np.abs(res.response.P - sigma)) <= 1e-10 * np.max(np.abs(sigma))


# ------------------------------------------------------------ 2. convergence (Lame problems)

A_IN, B_OUT, P_IN = 1.0, 2.0, 0.01  # inner radius, outer radius, internal pressure (E = 1)
LINEAR_LEVELS = [(4, 8), (8, 16), (16, 32), (32, 64)]  # (n_radial, n_theta), h ~ 1 / n_radial
QUADRATIC_LEVELS = [(2, 4), (4, 8), (8, 16), (16, 32)]
ORDER_TOL = 0.3


def lame_exact(X, section, nu, E=E):
    """Exact displacement (..., 2) of the pressurised thick cylinder or sphere, a <= r <= b.

    Plane strain (cylinder): u_r = p a^2 (1+nu) [(1-2nu) r + b^2 / r] / (E (b^2 - a^2)).
    Axisymmetric (sphere, the (r, z) section; rho the distance from the centre):
    u_rho = p a^3 [(1-2nu) rho + (1+nu) b^3 / (2 rho^2)] / (E (b^3 - a^3)).
    Both have a constant dilatation div u, so the exact pressure is constant.
    """
    a, b, p = A_IN, B_OUT, P_IN
    rho = np.linalg.norm(X, axis=-1)
    if section == "plane_strain":
        u_rho = p * a**2 * (1 + nu) * ((1 - 2 * nu) * rho + b**2 / rho) / (E * (b**2 - a**2))
    else:
        u_rho = p * a**3 * ((1 - 2 * nu) * rho + (1 + nu) * b**3 / (2 * rho**2)) / (
            E * (b**3 - a**3))
    return u_rho[..., None] * X / rho[..., None]


def solve_lame(element, pressure, section, n_radial, n_theta, nu):
    """Quarter annulus, u_x = 0 on the axis edge (x = 0), u_y = 0 on the symmetry edge (y = 0),
    radial pressure P_IN on the inner edge; returns (system, nodal displacement (n, 2))."""
    mesh = QuarterAnnulus(A_IN, B_OUT, n_radial, n_theta, element=element)
    system = MechanicalSystem(mesh, LinearElastic(E, nu), section=section, strain="small",
                              pressure=pressure)
    f_ext = edge_load(mesh.nodes, mesh.edge_sets["inner"], system.family.edge,
                      radial_pressure(P_IN), section)
    dofs = np.concatenate([2 * mesh.node_sets["axis"], 2 * mesh.node_sets["symmetry"] + 1])
    res = solve_linear(system, dofs, np.zeros(len(dofs)), f_ext)
    return system, res.u.reshape(-1, 2)


def l2_error(system, u, nu):
    """Relative L2 error ||u_h - u|| / ||u|| with a higher-order rule on every cell.

    5 x 5 Gauss points (quadrilaterals) or the degree-5 rule (triangles); the exact field is
    evaluated at the isoparametrically mapped points; the measure is the section's dV
    (2 pi r dA in axisymmetry, dA in plane strain).
    """
    mesh, family = system.mesh, system.family
    points, weights = family.quadrature(5)
    geom = quadrature_geometry(mesh.nodes, mesh.cells, family, system.geom.section, points,
                               weights)
    X = np.einsum("qa,eai->eqi", geom.N, mesh.nodes[mesh.cells])
    u_h = np.einsum("qa,eai->eqi", geom.N, u[mesh.cells])
    u_ex = lame_exact(X, system.geom.section, nu)
    err2 = np.sum(geom.dV * np.sum((u_h - u_ex) ** 2, axis=-1))
    return float(np.sqrt(err2 / np.sum(geom.dV * np.sum(u_ex**2, axis=-1))))


def convergence(element, pressure, section, nu):
    """(h, relative L2 errors, least-squares slope of log e against log h) over the levels."""
    levels = QUADRATIC_LEVELS if FAMILIES[element].degree == 2 else LINEAR_LEVELS
    h = np.array([(B_OUT - A_IN) / nr for nr, _ in levels])
    errors = np.array([l2_error(*solve_lame(element, pressure, section, nr, nt, nu), nu)
                       for nr, nt in levels])
    return h, errors, np.polyfit(np.log(h), np.log(errors), 1)[0]


@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_lame_l2_convergence_order(element, pressure, section):
    """Req. 2: observed L2 order = p + 1 (2 for Q4/T3, 3 for Q8/Q9/T6) within 0.3, nu = 0.3."""
    _, errors, order = convergence(element, pressure, section, NU)
    expected = FAMILIES[element].degree + 1
    assert abs(order - expected) <= ORDER_TOL, (order, errors)
    assert np.all(np.diff(errors) < 0.0)


# ---------------------------------------------------------------------------- 3. locking

NU_LOCK = 0.4999
LOCK_MESH = (8, 16)


def inner_radial_displacement(element, pressure, nu):
    """Mean radial displacement of the inner-surface nodes of the hollow sphere over its exact
    value, minus 1 (nodes of every family lie on the exact circle)."""
    system, u = solve_lame(element, pressure, "axisymmetric", *LOCK_MESH, nu)
    inner = system.mesh.node_sets["inner"]
    X = system.mesh.nodes[inner]
    u_r = np.sum(u[inner] * X, axis=1) / np.linalg.norm(X, axis=1)
    exact = np.linalg.norm(lame_exact(X[:1], "axisymmetric", nu))
    return float(np.mean(u_r) / exact - 1.0)


@pytest.mark.parametrize(("element", "pressure"), [("Q4", "P0"), ("Q9", "P1")])
def test_mixed_sphere_does_not_lock(element, pressure):
    """Req. 3: nu = 0.4999, 8 x 16 cells: inner u_rho within 1 % (measured -0.28 %, -0.002 %)."""
    assert abs(inner_radial_displacement(element, pressure, NU_LOCK)) <= 0.01


@pytest.mark.parametrize(("element", "bound"), [("Q4", 0.8), ("T3", 0.3)])
def test_displacement_elements_lock(element, bound):
    """Req. 3: same mesh, displacement-only: measured inner u_rho -92.8 % (Q4), -42.7 % (T3)
    below the exact value; asserted at least 80 % (Q4) and 30 % (T3) too small."""
    assert inner_radial_displacement(element, "none", NU_LOCK) <= -bound


@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize("element", list(MIXED_PAIRS))
def test_mixed_order_survives_incompressibility(element, section):
    """Req. 3: at nu = 0.4999 each mixed pair keeps its order p + 1 (within 0.3), while the
    displacement-only Q4 on the same meshes has a measured order below 1 (asserted < 1.2)."""
    _, errors, order = convergence(element, MIXED_PAIRS[element], section, NU_LOCK)
    assert abs(order - (FAMILIES[element].degree + 1)) <= ORDER_TOL, (order, errors)
    if element == "Q4":
        _, locked, order_q4 = convergence("Q4", "none", section, NU_LOCK)
        assert order_q4 < 1.2 and np.all(locked > 10.0 * errors), (order_q4, locked)


# ---------------------------------------------------------- 4. stiffness and rigid motions


def small_system(element, pressure, section, strain="small"):
    """A distorted 3 x 3 (linear) or 2 x 2 (quadratic) Rectangle, the axis at r = 0 included."""
    n = 2 if FAMILIES[element].degree == 2 else 3
    mesh = Rectangle(1.0, 1.0, n, n, element=element, distortion=0.3, seed=3)
    return MechanicalSystem(mesh, LinearElastic(E, NU), section=section, strain=strain,
                            pressure=pressure)


def rigid_modes(nodes, section):
    """Columns: the rigid motions of the section (plane strain: x, y, rotation; axisym.: z)."""
    tz = np.zeros_like(nodes)
    tz[:, 1] = 1.0
    if section == "axisymmetric":
        return tz.reshape(-1, 1)
    tx = np.zeros_like(nodes)
    tx[:, 0] = 1.0
    rot = np.stack([-nodes[:, 1], nodes[:, 0]], axis=1)
    return np.stack([tx.ravel(), tz.ravel(), rot.ravel()], axis=1)


@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_stiffness_symmetric_with_rigid_null_space(element, pressure, section):
    """Req. 4: K symmetric (1e-12), eigenvalues >= 0 with exactly 3 (plane strain) or 1
    (axisymmetric) zero ones (|lambda| <= 1e-10 lambda_max), spanned by the rigid motions;
    positive definite once "bottom" u_z (and, in plane strain, "left" u_x) are fixed.
    The finite-strain tangent at u = 0 is the same matrix (Hencky linearises to Hooke)."""
    system = small_system(element, pressure, section)
    u0 = np.zeros(system.n_dofs)
    K = system.evaluate(u0, system.initial_state())[1].toarray()
    scale = np.linalg.norm(K)
    assert np.linalg.norm(K - K.T) <= 1e-12 * scale
    lam = np.linalg.eigvalsh(0.5 * (K + K.T))
    zero = np.abs(lam) <= 1e-10 * lam[-1]
    modes = rigid_modes(system.mesh.nodes, section)
    assert lam[0] >= -1e-10 * lam[-1]
    assert zero.sum() == modes.shape[1]
    assert np.linalg.norm(K @ modes) <= 1e-12 * scale * np.linalg.norm(modes)
    sets = system.mesh.node_sets
    fixed = 2 * sets["bottom"] + 1
    if section == "plane_strain":
        fixed = np.concatenate([fixed, 2 * sets["left"]])
    free = np.setdiff1d(np.arange(system.n_dofs), fixed)
    assert np.linalg.eigvalsh(K[np.ix_(free, free)])[0] > 1e-8 * lam[-1]
    finite = small_system(element, pressure, section, strain="finite")
    K_f = finite.evaluate(u0, finite.initial_state())[1].toarray()
    assert np.linalg.norm(K_f - K) <= 1e-10 * scale


def stretch_force_scale(system, magnitude):
    """|f_int| of the homogeneous stretch u = magnitude * X: the force scale of a deformation
    of the same size as the rigid motion being tested."""
    u = magnitude * system.mesh.nodes.ravel()
    return np.linalg.norm(system.evaluate(u, system.initial_state(), tangent=False)[0])


@pytest.mark.parametrize("strain", ["small", "finite"])
@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_rigid_motions_give_no_internal_force(element, pressure, section, strain):
    """Req. 4: a rigid translation along z (0.3 L) gives |f_int| <= 1e-12 of the stretch force
    scale; at finite strain a rigid rotation by 40 degrees in plane strain does too
    (structural objectivity: F = Q, J = 1, Hencky strain 0)."""
    system = small_system(element, pressure, section, strain)
    state = system.initial_state()
    ref = stretch_force_scale(system, 0.3)
    u = np.zeros_like(system.mesh.nodes)
    u[:, 1] = 0.3
    assert np.linalg.norm(system.evaluate(u.ravel(), state, tangent=False)[0]) <= 1e-12 * ref
    if strain == "finite" and section == "plane_strain":
        c, s = np.cos(np.radians(40.0)), np.sin(np.radians(40.0))
        Q = np.array([[c, -s], [s, c]])
        u = system.mesh.nodes @ (Q - np.eye(2)).T
        assert np.linalg.norm(system.evaluate(u.ravel(), state, tangent=False)[0]) <= 1e-12 * ref


# ------------------------------------------------------- 5. finite-strain tangent vs FD


@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize(("element", "pressure"), [("Q4", "P0"), ("Q9", "P1"), ("Q4", "none")])
def test_finite_strain_tangent_matches_central_difference(element, pressure, section):
    """Req. 5: K from evaluate equals the central difference of f_int, column by column,
    step 1e-6 (relative to |u|_max ~ 0.2), to 1e-6 relative in the Frobenius norm, at a state
    u = (F0 - I) X + noise with F0 = [[0.85, 0.1], [0.05, 1.15]] (a finite, sheared state)."""
    system = small_system(element, pressure, section, strain="finite")
    X = system.mesh.nodes
    rng = np.random.default_rng(11)
    F0 = np.array([[0.85, 0.1], [0.05, 1.15]])
    u = (X @ (F0 - np.eye(2)).T + 0.02 * rng.uniform(-1.0, 1.0, X.shape)).ravel()
    state = system.initial_state()
    K = system.evaluate(u, state)[1].toarray()
    K_fd = central_difference_tangent(system, u, state)
    assert np.linalg.norm(K - K_fd) <= 1e-6 * np.linalg.norm(K)
