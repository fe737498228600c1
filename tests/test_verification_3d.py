"""Verification of the hexahedral elements H8, H8/P0, H27, H27/P1 (section "3d") against exact
mathematics; numbers in docs/theory.md, "3D elements".

1. Patch test: on a distorted Box every formulation reproduces a general linear displacement
   field and its constant Hooke stress exactly (to round-off).
2. Convergence: the L2 displacement error against Lame's thick hollow sphere (a = 1, b = 2, in
   3D coordinates on the shell octant) falls as h^(p+1): 2 for H8, 3 for H27.
3. Locking: at nu = 0.4999 the mixed H8/P0 and H27/P1 keep the inner radial displacement within
   1 %, the displacement-only H8 locks.
4. The small-strain stiffness is symmetric, positive semi-definite with exactly the six rigid
   motions as its null space; rigid motions (also a finite rotation) give no internal force.
5. The finite-strain tangent (J2, plastic points) equals central differences of f_int.
6. Upsetting a perfectly plastic cube between frictionless walls to -ln(H/H0) = 0.36: the wall
   force is sigma_y A / J_e at every increment (Kirchhoff yield tau_zz = -sigma_y, Cauchy
   stress -sigma_y / J_e with J_e = exp(-sigma_y / (3 K)), A the current face area).
"""

from __future__ import annotations

import numpy as np
import pytest
from fd_tangent import central_difference_tangent

from powdercompact.assembly.geometry import quadrature_geometry
from powdercompact.assembly.loads import face_load, normal_pressure
from powdercompact.assembly.system import MechanicalSystem
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh import Box, ShellOctant
from powdercompact.solver.newton import Constraints, NewtonOptions, newton

E, NU = 1.0, 0.3
FORMULATIONS = [("H8", "none"), ("H8", "P0"), ("H27", "none"), ("H27", "P1")]
FORM_IDS = [f"{el}-{pr}" if pr != "none" else el for el, pr in FORMULATIONS]
MIXED = [pytest.param("H8", "P0", id="H8-P0"), pytest.param("H27", "P1", id="H27-P1")]
OPTIONS = NewtonOptions(tol=1e-10, force_floor=1e-12 * E)


def dofs_of(nodes, components):
    """Global dofs 3 n + d of the given nodes and components."""
    return (3 * np.asarray(nodes)[:, None] + np.asarray(components)[None, :]).ravel()


def solve_linear(system, dofs, values, f_ext=None):
    """Small-strain elastic solve by the Newton driver (one correction for a linear problem)."""
    res = newton(system, np.zeros(system.n_dofs), system.initial_state(),
                 Constraints(np.asarray(dofs), np.asarray(values, dtype=float)), f_ext, OPTIONS)
    assert res.converged, res.message
    return res


def hooke(H, material):
    eps = 0.5 * (H + H.T)
    return material.lam * np.trace(eps) * np.eye(3) + 2.0 * material.G * eps


def distorted_box(element, n, strain="small", material=None, pressure="none"):
    """A Box of n^3 cells, interior nodes moved by 0.3 of the spacing, then sheared by a general
    affine map (so no face is axis-aligned)."""
    mesh = Box((1.0, 1.0, 1.0), (n, n, n), element, distortion=0.3, seed=4)
    A = np.array([[1.0, 0.2, -0.1], [0.1, 0.9, 0.15], [-0.05, 0.1, 1.1]])
    mesh.nodes = mesh.nodes @ A.T + np.array([0.3, -0.2, 0.5])
    return MechanicalSystem(mesh, material or LinearElastic(E, NU), section="3d", strain=strain,
                            pressure=pressure)


# ------------------------------------------------------------------------ 1. patch test

PATCH_A = np.array([[2.0e-3, -1.5e-3, 0.4e-3], [0.7e-3, -1.1e-3, 0.9e-3],
                    [-0.3e-3, 1.2e-3, 0.5e-3]])
PATCH_C = np.array([3.0e-4, -2.0e-4, 1.0e-4])


@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_patch_linear_field_and_constant_stress(element, pressure):
    """Req. 1: u = A X + c on the boundary of a distorted, sheared 2^3 (H27) or 3^3 (H8) Box
    gives that field at the interior nodes (1e-10 relative) and the constant Hooke stress at
    every quadrature point (1e-10 relative)."""
    system = distorted_box(element, 2 if element == "H27" else 3, pressure=pressure)
    mesh = system.mesh
    u_exact = mesh.nodes @ PATCH_A.T + PATCH_C
    boundary = np.unique(np.concatenate(list(mesh.node_sets.values())))
    assert len(boundary) < mesh.n_nodes  # there are interior nodes to get right
    res = solve_linear(system, dofs_of(boundary, range(3)), u_exact[boundary].ravel())
    u = res.u.reshape(-1, 3)
    assert np.max(np.abs(u - u_exact)) <= 1e-10 * np.max(np.abs(u_exact))
    sigma = hooke(PATCH_A, system.material)
    assert np.max(np.abs(res.response.P - sigma)) <= 1e-10 * np.max(np.abs(sigma))


# ------------------------------------------------------- 2. convergence (Lame thick sphere)

A_IN, B_OUT, P_IN = 1.0, 2.0, 0.01
# cells along each patch side and through the wall: two levels in the default run, the full
# sequence (slow); at n = 1 the H27 shell has one cell through the wall, pre-asymptotic
QUICK_LEVELS = {"H8": (2, 4), "H27": (2, 3)}
LEVELS = {"H8": (2, 4, 6, 8), "H27": (2, 3, 4)}
ORDER_TOL = 0.3
EXPECTED_ORDER = {"H8": 2, "H27": 3}


def lame_exact(X, nu):
    """u = u_rho X / rho, u_rho = p a^3 [(1-2nu) rho + (1+nu) b^3 / (2 rho^2)] / (E (b^3 - a^3))
    (Timoshenko & Goodier, Theory of Elasticity, 1970, sec. 137): the hollow sphere under
    internal pressure p."""
    a, b, p = A_IN, B_OUT, P_IN
    rho = np.linalg.norm(X, axis=-1)
    u_rho = p * a**3 * ((1 - 2 * nu) * rho + (1 + nu) * b**3 / (2 * rho**2)) / (
        E * (b**3 - a**3))
    return u_rho[..., None] * X / rho[..., None]


def solve_lame(element, pressure, n, nu):
    """Shell octant, u_x = 0 on x = 0 (likewise y, z), pressure P_IN on the inner face set."""
    mesh = ShellOctant(A_IN, B_OUT, n, n, element)
    system = MechanicalSystem(mesh, LinearElastic(E, nu), section="3d", strain="small",
                              pressure=pressure)
    f_ext = face_load(mesh.nodes, mesh.face_sets["inner"], system.family.face,
                      normal_pressure(P_IN))
    dofs = np.concatenate([dofs_of(mesh.node_sets[f"{a}0"], [k]) for k, a in enumerate("xyz")])
    res = solve_linear(system, dofs, np.zeros(len(dofs)), f_ext)
    return system, res.u.reshape(-1, 3)


def l2_error(system, u, nu):
    """||u_h - u|| / ||u|| on the meshed shell with a rule two points finer than full."""
    mesh, family = system.mesh, system.family
    points, weights = family.quadrature(family.default_quadrature + 2)
    geom = quadrature_geometry(mesh.nodes, mesh.cells, family, "3d", points, weights)
    X = np.einsum("qa,eai->eqi", geom.N, mesh.nodes[mesh.cells])
    u_h = np.einsum("qa,eai->eqi", geom.N, u[mesh.cells])
    u_ex = lame_exact(X, nu)
    err2 = np.sum(geom.dV * np.sum((u_h - u_ex) ** 2, axis=-1))
    return float(np.sqrt(err2 / np.sum(geom.dV * np.sum(u_ex**2, axis=-1))))


def convergence(element, pressure, nu, levels):
    """(errors, least-squares slope of -log e against log n) over the levels (h ~ 1/n)."""
    ns = np.array(levels)
    errors = np.array([l2_error(*solve_lame(element, pressure, n, nu), nu) for n in ns])
    order = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    print(f"\n{element}/{pressure} nu={nu}: n {levels}, errors {errors}, order {order:.2f}")
    return errors, order


@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_lame_sphere_l2_convergence_order(element, pressure):
    """Req. 2: observed L2 order between n = 2 and 4 (H8) or 2 and 3 (H27) is p + 1 (2, 3)
    within 0.3, nu = 0.3; measured H8 1.84, H8/P0 1.93, H27 2.78, H27/P1 2.76."""
    _, order = convergence(element, pressure, NU, QUICK_LEVELS[element])
    assert abs(order - EXPECTED_ORDER[element]) <= ORDER_TOL


@pytest.mark.slow
@pytest.mark.parametrize("nu", [NU, 0.4999])
@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_lame_sphere_l2_convergence_order_full(element, pressure, nu):
    """Req. 2 and 3 on the full sequences n = 2, 4, 6, 8 (H8) and 2, 3, 4 (H27): least-squares
    order p + 1 within 0.3 and errors decreasing, at nu = 0.3 for every formulation and at
    nu = 0.4999 for the mixed ones (measured orders in docs/theory.md); the displacement-only
    elements at nu = 0.4999 have an L2 error above 30 % on every mesh (locked)."""
    errors, order = convergence(element, pressure, nu, LEVELS[element])
    if nu > 0.49 and pressure == "none":
        assert np.all(errors > 0.3)
        return
    assert abs(order - EXPECTED_ORDER[element]) <= ORDER_TOL
    assert np.all(np.diff(errors) < 0.0)


# ---------------------------------------------------------------------------- 3. locking

NU_LOCK = 0.4999


def inner_radial_error(element, pressure, n, nu):
    """Mean radial displacement of the inner-surface nodes over the exact value, minus 1."""
    system, u = solve_lame(element, pressure, n, nu)
    inner = system.mesh.node_sets["inner"]
    X = system.mesh.nodes[inner]
    u_r = np.sum(u[inner] * X, axis=1) / np.linalg.norm(X, axis=1)
    return float(np.mean(u_r) / np.linalg.norm(lame_exact(X[:1], nu)) - 1.0)


@pytest.mark.parametrize(("element", "pressure", "n"), [("H8", "P0", 4), ("H27", "P1", 2)])
def test_mixed_hexahedra_do_not_lock(element, pressure, n):
    """Req. 3: 3 n^3 cells; the inner u_rho error at nu = 0.4999 is at most 1.2 times that at
    nu = 0.3 (measured H8/P0 n = 4: -1.74 % against -1.61 %; H27/P1 n = 2: -0.199 % against
    -0.184 %), while the displacement-only element on the same mesh is at least 50 % too stiff
    (measured H8 -98.1 %, H27 -87.8 %)."""
    err = inner_radial_error(element, pressure, n, NU_LOCK)
    ref = inner_radial_error(element, pressure, n, NU)
    locked = inner_radial_error(element, "none", n, NU_LOCK)
    print(f"\n{element}/{pressure} n={n}: inner u_rho error {err:+.4%} (nu = 0.3: {ref:+.4%}), "
          f"{element} displacement-only {locked:+.2%}")
    assert abs(err) <= 1.2 * abs(ref)
    assert locked <= -0.5


# ---------------------------------------------------------- 4. stiffness and rigid motions


def rigid_modes(nodes):
    """Columns: the six rigid motions (three translations, three infinitesimal rotations)."""
    modes = []
    for k in range(3):
        t = np.zeros_like(nodes)
        t[:, k] = 1.0
        modes.append(t.ravel())
    for k in range(3):
        modes.append(np.cross(np.eye(3)[k], nodes).ravel())
    return np.stack(modes, axis=1)


@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_stiffness_symmetric_with_six_rigid_modes(element, pressure):
    """Req. 4: K symmetric (1e-12), eigenvalues >= 0 with exactly 6 zero ones (|lambda| <=
    1e-10 lambda_max), spanned by the rigid motions; the finite-strain tangent at u = 0 is the
    same matrix (1e-10)."""
    system = distorted_box(element, 1 if element == "H27" else 2, pressure=pressure)
    u0 = np.zeros(system.n_dofs)
    K = system.evaluate(u0, system.initial_state())[1].toarray()
    scale = np.linalg.norm(K)
    assert np.linalg.norm(K - K.T) <= 1e-12 * scale
    lam = np.linalg.eigvalsh(0.5 * (K + K.T))
    modes = rigid_modes(system.mesh.nodes)
    assert lam[0] >= -1e-10 * lam[-1]
    assert np.sum(np.abs(lam) <= 1e-10 * lam[-1]) == 6
    assert np.linalg.norm(K @ modes) <= 1e-12 * scale * np.linalg.norm(modes)
    finite = distorted_box(element, 1 if element == "H27" else 2, "finite", pressure=pressure)
    K_f = finite.evaluate(u0, finite.initial_state())[1].toarray()
    assert np.linalg.norm(K_f - K) <= 1e-10 * scale


@pytest.mark.parametrize(("element", "pressure"), FORMULATIONS, ids=FORM_IDS)
def test_rigid_motions_give_no_internal_force(element, pressure):
    """Req. 4: at finite strain a translation (0.3 L) and a rigid rotation by 40 degrees about
    (1, 2, 2)/3 give |f_int| <= 1e-12 of the force of a stretch u = 0.3 X."""
    system = distorted_box(element, 1 if element == "H27" else 2, "finite", pressure=pressure)
    X, state = system.mesh.nodes, system.initial_state()

    def force(u):
        return np.linalg.norm(system.evaluate(u.ravel(), state, tangent=False)[0])

    ref = force(0.3 * X)
    assert force(np.broadcast_to([0.3, -0.1, 0.2], X.shape)) <= 1e-12 * ref
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    th = np.radians(40.0)
    W = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])  # W v = axis x v
    Q = np.cos(th) * np.eye(3) + np.sin(th) * W + (1 - np.cos(th)) * np.outer(axis, axis)
    assert np.allclose(Q @ Q.T, np.eye(3)) and np.allclose(Q @ axis, axis)
    assert force(X @ (Q - np.eye(3)).T) <= 1e-12 * ref


# ------------------------------------------------------- 5. finite-strain tangent vs FD


@pytest.mark.parametrize(("element", "pressure"), [("H8", "P0"), ("H27", "P1"), ("H8", "none")])
def test_finite_strain_plastic_tangent_matches_central_difference(element, pressure):
    """Req. 5: J2 (E = 1000, sigma_y = 1) at u = (F0 - I) X + noise, F0 with 15 % compression
    and shear, most points plastic: K equals the central difference of f_int column by column,
    step 1e-6 |u|_max, to 1e-6 relative in the Frobenius norm."""
    material = J2(1000.0, 0.3, 1.0)
    system = distorted_box(element, 1, "finite", material, pressure)
    X = system.mesh.nodes
    rng = np.random.default_rng(12)
    F0 = np.array([[1.05, 0.1, 0.0], [0.05, 0.97, 0.08], [0.0, -0.06, 0.85]])
    u = (X @ (F0 - np.eye(3)).T + 0.02 * rng.uniform(-1.0, 1.0, X.shape)).ravel()
    state = system.initial_state()
    f, K, resp = system.evaluate(u, state)
    assert np.mean(resp.state["alpha"] > 0.0) > 0.5
    K = K.toarray()
    K_fd = central_difference_tangent(system, u, state)
    assert np.linalg.norm(K - K_fd) <= 1e-6 * np.linalg.norm(K)


# ---------------------------------------------- 6. upsetting a perfectly plastic cube

SY, E_CUBE = 1.0, 1000.0


@pytest.mark.parametrize(("element", "pressure"),
                         [("H8", "P0"), ("H27", "P1"), ("H8", "none")], ids=["H8-P0", "H27-P1",
                                                                              "H8"])
def test_plastic_cube_upsetting_wall_force(element, pressure):
    """Req. 6: the cube octant [0, 1]^3 (distorted 2^3 Box, symmetry planes x, y, z = 0 on
    rollers), the face z = 1 pushed down by a frictionless rigid wall (u_z prescribed, u_x, u_y
    free) in 10 increments to H = 0.7 (-ln(H/H0) = 0.357), the faces x = 1, y = 1 free. At every
    increment: the wall force equals sigma_y A / J_e to 1e-8 (A the current area of the top face
    (1 + u_x)(1 + u_y), J_e = exp(-sigma_y / (3K)): Kirchhoff yield), i.e. sigma_y A to the
    elastic volume change sigma_y / (3K) = 4.0e-4; every point plastic; the lateral faces stay
    plane (u_x equal on x = 1 to 1e-10)."""
    material = J2(E_CUBE, 0.3, SY)
    mesh = Box((1.0, 1.0, 1.0), (2, 2, 2), element, distortion=0.3, seed=8)
    system = MechanicalSystem(mesh, material, section="3d", strain="finite", pressure=pressure)
    ns = mesh.node_sets
    rollers = np.concatenate([dofs_of(ns[f"{a}0"], [k]) for k, a in enumerate("xyz")])
    top = dofs_of(ns["z1"], [2])
    u, state = np.zeros(system.n_dofs), system.initial_state()
    J_e = np.exp(-SY / (3.0 * material.K))
    options = NewtonOptions(tol=1e-10, force_floor=1e-8 * E_CUBE)
    for H in np.linspace(0.97, 0.7, 10):
        values = np.concatenate([np.zeros(len(rollers)), np.full(len(top), H - 1.0)])
        res = newton(system, u, state, Constraints(np.concatenate([rollers, top]), values),
                     options=options)
        assert res.converged, res.message
        u, state = res.u, res.state
        ux = u[dofs_of(ns["x1"], [0])]
        uy = u[dofs_of(ns["y1"], [1])]
        assert np.ptp(ux) <= 1e-10 and np.ptp(uy) <= 1e-10
        area = (1.0 + ux.mean()) * (1.0 + uy.mean())
        force = -res.f_int[top].sum()
        assert force == pytest.approx(SY * area / J_e, rel=1e-8)
        assert abs(force / (SY * area) - 1.0) <= 1.01 * SY / (3.0 * material.K)
    assert np.all(state["alpha"] > 0.0)
