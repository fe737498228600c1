"""Verification of the plastic solver: closed-form plastic solutions at the structural level.

Every test states the number it checks and where that number comes from:

- Quadratic convergence of full Newton with the consistent tangent dP/dF in a plastic
  increment: r_{k+1} <= C r_k^2 once r_k < 1e-3, C set 5x (upsetting) and 2.7x (thick sphere)
  above the largest ratio measured; the yield check without its tolerance (phi_trial > 0) gives
  ratios of 0.7-10 in upsetting and 9-17 in the sphere, and fails both.
- Homogeneous upsetting of a cylinder (finite strain, perfectly plastic, Hencky elasticity):
  Kirchhoff tau_zz = -sigma_y, elastic volume ln J_e = tau_m / K = -sigma_y / (3K), radius
  R = R0 sqrt(J_e H0 / H), accumulated plastic strain alpha = ln(H0/H) - sigma_y/E.
- Limit loads (small strain, the classical setting): hollow sphere p_L = 2 sigma_y ln(b/a)
  (Hill 1950, The Mathematical Theory of Plasticity, ch. V) and thick cylinder in plane strain
  p_L = (2/sqrt 3) sigma_y ln(b/a) (Hill 1950, ch. V; von Mises yield, incompressible flow).
- Step-size independence on a proportional path, cut-back recovery of run_steps.
- Objectivity: a stressed plane-strain body rotated rigidly by 90 degrees.

Run with ``-s`` to see the Newton iteration counts and residual histories.
"""

from __future__ import annotations

import numpy as np
import pytest

from powdercompact.assembly.loads import edge_load, radial_pressure
from powdercompact.assembly.system import MechanicalSystem
from powdercompact.elements import get_family
from powdercompact.materials import J2
from powdercompact.mesh import QuarterAnnulus, Rectangle
from powdercompact.solver.newton import Constraints, NewtonOptions, newton
from powdercompact.solver.stepping import StepOptions, run_steps

E, NU, SY = 1000.0, 0.3, 1.0
R0 = H0 = 1.0
A_IN, B_OUT = 1.0, 2.0
OPTIONS = NewtonOptions(force_floor=1e-5 * E * R0**2)
MIXED = [pytest.param("Q4", "P0", id="Q4-P0"), pytest.param("Q9", "P1", id="Q9-P1")]
# r_{k+1} <= C r_k^2 (v0.1.0+, meshes below): largest ratio measured 2.03e-3 in upsetting (Q4/P0,
# Q9/P1, 2 x 2) and 1.1 in the thick sphere (Q4/P0 at delta = 0.005, its first plastic step);
# with YIELD_TOL = 0 they read 0.7-10 and 9-17.
C_UPSETTING = 0.01
C_SPHERE = 3.0
ROUND_OFF = 1e-11  # relative residuals below this are round-off, not convergence rate


def cauchy(system, u, P):
    """Cauchy stress sigma = P F^T / J (e, q, 3, 3) and J (e, q) at displacement u."""
    F = np.eye(3) + system.gradient(u)
    J = np.linalg.det(F)
    return np.einsum("eqiJ,eqkJ->eqik", P, F) / J[..., None, None], J


# --- homogeneous compression of a cylinder (axisymmetric, roller conditions) -------------------


def cylinder(element, pressure, n=2, fast=True):
    mesh = Rectangle(R0, H0, n, n, element=element)
    system = MechanicalSystem(mesh, J2(E, NU, SY), section="axisymmetric", strain="finite",
                              pressure=pressure, fast=fast)
    ns = mesh.node_sets
    fixed = np.concatenate([2 * ns["left"], 2 * ns["bottom"] + 1])
    top = 2 * ns["top"] + 1
    return system, fixed, top


def compression(system, fixed, top, fraction):
    """Constraints for the top lowered by ``fraction`` of H0, the axis and bottom on rollers."""
    values = np.concatenate([np.zeros(len(fixed)), np.full(len(top), -fraction * H0)])
    return Constraints(np.concatenate([fixed, top]), values)


def compress(element, pressure, step, end=0.5, options=OPTIONS, fast=True):
    """Upset to H = (1 - end) H0 by run_steps with increments of ``step`` H0 (cut back if need be).
    fast: the compiled point loops (False: the numpy forms, as small strain and plugins use).

    Returns (system, last NewtonResult, StepLog).
    """
    system, fixed, top = cylinder(element, pressure, fast=fast)
    done = {"u": np.zeros(system.n_dofs), "state": system.initial_state(), "res": None}

    def attempt(t, dt):
        return newton(system, done["u"], done["state"], compression(system, fixed, top, t + dt),
                      options=options)

    def commit(t, res):
        done.update(u=res.u, state=res.state, res=res)
        return False

    log = run_steps(attempt, commit, 0.0, end, StepOptions(initial=step, max=step,
                                                           max_cutbacks=20))
    return system, done["res"], log


@pytest.mark.parametrize("element, pressure", MIXED)
def test_homogeneous_compression_to_half_height(element, pressure):
    """Upsetting to H = H0/2 (ln(H/H0) = -0.693), frictionless: the closed form at every point.

    Yield is on the Kirchhoff stress (exponential-map J2), so tau_zz = -sigma_y exactly and the
    Cauchy stress is -sigma_y / J_e with J_e = exp(-sigma_y / (3K)) (Hencky: K ln J = tau_m).
    Comparing R with R0 sqrt(H0/H) alone would be off by 2e-4: the elastic volume is included.
    """
    system, res, log = compress(element, pressure, step=0.05)
    print(f"\ncompression {element}/{pressure}: {log.increments} increments, {log.cutbacks} "
          f"cut-backs, Newton iterations per increment {log.iterations}")
    sigma, J = cauchy(system, res.u, res.response.P)
    K = system.material.K
    J_e = np.exp(-SY / (3.0 * K))
    H = 0.5 * H0
    assert np.log(H / H0) <= -0.69
    assert np.all(res.state["alpha"] > 0.0)
    np.testing.assert_allclose(J * sigma[..., 1, 1], -SY, rtol=1e-6)  # Kirchhoff tau_zz
    np.testing.assert_allclose(sigma[..., 1, 1], -SY / J_e, rtol=1e-6)
    for i, j in [(0, 0), (2, 2), (0, 1)]:
        assert np.abs(sigma[..., i, j]).max() < 1e-6 * SY
    np.testing.assert_allclose(J, J_e, rtol=1e-8)
    right = system.mesh.node_sets["right"]
    radius = system.mesh.nodes[right, 0] + res.u[2 * right]
    np.testing.assert_allclose(radius, R0 * np.sqrt(J_e * H0 / H), rtol=1e-6)
    np.testing.assert_allclose(res.state["alpha"], np.log(H0 / H) - SY / E, rtol=1e-6)


@pytest.mark.parametrize("element, pressure", MIXED)
def test_homogeneous_compression_needs_few_newton_iterations(element, pressure):
    """The solution is homogeneous, so every point has the same tangent: 10 equal increments
    of 5 % each converge in at most 4 iterations (measured 3).

    Regression test of the yield check: with 'plastic = phi_trial > 0' a converged plastic
    point re-evaluated in Newton's predictor was flagged plastic or elastic by round-off, the
    predictor mixed continuum-plastic and elastic tangents at random, and this run took up to 25
    iterations, failing in increment 4 (Q4/P0) or 7 (Q9/P1).
    """
    system, fixed, top = cylinder(element, pressure)
    u, state, iterations = np.zeros(system.n_dofs), system.initial_state(), []
    for k in range(1, 11):
        res = newton(system, u, state, compression(system, fixed, top, 0.5 * k / 10),
                     options=OPTIONS)
        iterations.append(res.iterations)
        assert res.converged and res.iterations <= 4, iterations
        u, state = res.u, res.state
    print(f"\nfixed increments {element}/{pressure}: iterations {iterations}")


# --- quadratic convergence ----------------------------------------------------------------------


def assert_quadratic(residuals, label, C):
    """r_{k+1} <= C r_k^2 for every pair with r_k < 1e-3, above round-off; returns the ratios."""
    r = np.asarray(residuals)
    pairs = [(a, b) for a, b in zip(r[:-1], r[1:], strict=True) if a < 1e-3 and b > ROUND_OFF]
    ratios = [b / a**2 for a, b in pairs]
    print(f"{label}: residuals {np.array2string(r, precision=2)}; "
          f"r_k+1/r_k^2 = {[float(f'{x:.2g}') for x in ratios]}")
    assert r[-1] <= OPTIONS.tol  # converged: |r| <= tol f_ref
    for a, b in pairs:
        assert b <= C * a**2, f"{label}: {b:.3e} > {C} * {a:.3e}^2"
    return ratios


@pytest.mark.parametrize("fast", [pytest.param(True, id="compiled"),
                                  pytest.param(False, id="numpy")])
@pytest.mark.parametrize("element, pressure", MIXED)
def test_quadratic_convergence_in_plastic_compression(element, pressure, fast):
    """Every converged increment of the upsetting run (finite strain, mixed element), on the
    compiled J2 loop and on the numpy return both (each has its own yield check)."""
    _, _, log = compress(element, pressure, step=0.05, fast=fast)
    print()
    ratios = [x for k, r in enumerate(log.residuals)
              for x in assert_quadratic(r, f"compression {element} t={log.t[k]:.4f}",
                                        C_UPSETTING)]
    assert len(ratios) >= 5  # the asymptotic regime is seen, not skipped
    print(f"max r_k+1/r_k^2 = {max(ratios):.3g}")


def test_quadratic_convergence_in_plastic_sphere_increment():
    """Thick sphere, finite strain, Q4/P0 and Q9/P1: increments after yield (inner u = delta n).

    Also the finite-strain limit state: once fully plastic the nominal pressure (per reference
    area) is Hill's limit on the current radii, p = (a/A)^2 2 sigma_y ln(b/a) (rigid-plastic,
    Cauchy ~ Kirchhoff to sigma_m/K ~ 1e-3); checked for Q9/P1 to 1e-3, measured 6e-5.
    """
    print()
    ratios = []
    for element, pressure, n_radial, n_theta in [("Q4", "P0", 8, 4), ("Q9", "P1", 4, 2)]:
        sphere = AnnulusProblem("axisymmetric", element, pressure, n_radial, n_theta,
                                strain="finite")
        mesh = sphere.system.mesh
        for delta, res in sphere.run(np.linspace(0.005, 0.05, 4)):
            assert res.state["alpha"].max() > 0.0
            ratios += assert_quadratic(res.residuals, f"sphere {element} delta={delta:.3f}",
                                       C_SPHERE)
            x = mesh.nodes + res.u.reshape(-1, 2)
            a, b = (np.linalg.norm(x[mesh.node_sets[k]], axis=1).mean() for k in ("inner", "outer"))
            hill = (a / A_IN) ** 2 * 2.0 * SY * np.log(b / a)
            print(f"  p = {sphere.pressure(res):.6f}, current-radii limit {hill:.6f}")
            if element == "Q9":
                assert sphere.pressure(res) == pytest.approx(hill, rel=1e-3)
    assert len(ratios) >= 1  # often r jumps from ~1e-2 to ~1e-7 and then to round-off


# --- limit loads of the thick sphere and cylinder -----------------------------------------------


class AnnulusProblem:
    """Quarter annulus a <= r <= b with symmetry rollers, the inner surface moved by delta n.

    The pressure is read from the reactions by virtual work: p = (sum_a f_a . n_a) /
    (sum_a g_a . n_a), with f the internal forces and g the consistent nodal forces of a unit
    pressure on the inner edge (reference configuration); the denominator is the discrete inner
    area (2 pi a^2 for the hemisphere, pi a / 2 for the quarter cylinder, to O(h^2)).
    """

    def __init__(self, section, element, pressure, n_radial, n_theta, strain="small"):
        mesh = QuarterAnnulus(A_IN, B_OUT, n_radial, n_theta, element=element)
        self.system = MechanicalSystem(mesh, J2(E, NU, SY), section=section, strain=strain,
                                       pressure=pressure)
        ns, X = mesh.node_sets, mesh.nodes
        self.inner = ns["inner"]
        self.n = X[self.inner] / np.linalg.norm(X[self.inner], axis=1)[:, None]  # (m, 2)
        inner_dofs = np.concatenate([2 * self.inner, 2 * self.inner + 1])
        rollers = np.unique(np.concatenate([2 * ns["axis"], 2 * ns["symmetry"] + 1]))
        self.rollers = np.setdiff1d(rollers, inner_dofs)  # inner nodes on an axis: n has 0 there
        self.dofs = np.concatenate([inner_dofs, self.rollers])
        g = edge_load(X, mesh.edge_sets["inner"], get_family(element).edge,
                      radial_pressure(1.0), section)
        self.area = self.normal_sum(g)

    def normal_sum(self, f):
        """sum_a f_a . n_a over the inner nodes of a nodal vector f (n_dofs,)."""
        fa = np.stack([f[2 * self.inner], f[2 * self.inner + 1]], axis=1)  # (m, 2)
        return float(np.sum(fa * self.n))

    def constraints(self, delta):
        values = np.concatenate([delta * self.n[:, 0], delta * self.n[:, 1],
                                 np.zeros(len(self.rollers))])
        return Constraints(self.dofs, values)

    def pressure(self, res):
        return self.normal_sum(res.f_int) / self.area

    def run(self, deltas, options=OPTIONS):
        """Yield (delta, NewtonResult) for each inner displacement in turn."""
        u, state = np.zeros(self.system.n_dofs), self.system.initial_state()
        for delta in deltas:
            res = newton(self.system, u, state, self.constraints(delta), options=options)
            assert res.converged, f"delta = {delta}: {res.message}"
            u, state = res.u, res.state
            yield delta, res


P_LIMIT = {
    "axisymmetric": 2.0 * SY * np.log(B_OUT / A_IN),  # hollow sphere
    "plane_strain": 2.0 / np.sqrt(3.0) * SY * np.log(B_OUT / A_IN),  # thick cylinder
}
DELTAS = np.linspace(0.002, 0.03, 15)  # inner displacement; sigma_y a / E = 0.001
# (element, pressure, n_radial, n_theta): the same 8 corner-node rings radially for all
LIMIT_ELEMENTS = [("Q4", "P0", 8, 4), ("Q9", "P1", 4, 2), ("Q4", "none", 8, 4),
                  ("T3", "none", 8, 4)]


def pressure_curve(section, element, pressure, n_radial, n_theta):
    problem = AnnulusProblem(section, element, pressure, n_radial, n_theta)
    curve = [(problem.pressure(res), res.iterations) for _, res in problem.run(DELTAS)]
    p, its = np.array(curve).T
    err = p / P_LIMIT[section] - 1.0
    print(f"{section} {element}/{pressure}: p/p_L - 1 = "
          f"{np.array2string(err[[0, 2, 4, 9, 14]], precision=4)} at delta = "
          f"{DELTAS[[0, 2, 4, 9, 14]]}; iterations {its.astype(int).tolist()}")
    return err


@pytest.mark.parametrize("section", ["axisymmetric", "plane_strain"])
def test_limit_load_mixed_elements_and_locking_of_displacement_elements(section):
    """Small strain, displacement control to delta = 30 sigma_y a / E.

    Mixed elements reach a plateau at p_L (measured, v0.1.0+, these meshes: sphere Q4/P0
    +2.5e-3, Q9/P1 +4.1e-5; cylinder Q4/P0 +1.5e-3, Q9/P1 +1.2e-5): bounds 5e-3 and 1e-4, twice
    the larger of the two sections. Displacement-only elements lock under
    isochoric flow: at the same delta Q4 overshoots by 16 % (sphere) and 3.9 % (cylinder), T3
    by 7.3 % and 2.4 %, and their pressure is still rising.
    """
    print()
    errors = {el[:2]: pressure_curve(section, *el) for el in LIMIT_ELEMENTS}
    for key, bound in [(("Q4", "P0"), 5e-3), (("Q9", "P1"), 1e-4)]:
        err = errors[key]
        assert abs(err[-1]) < bound, (key, err[-1])
        assert abs(err[-1] - err[-5]) < 2e-4  # a plateau: the limit is reached, not crossed
    for key in [("Q4", "none"), ("T3", "none")]:
        err = errors[key]
        assert err[-1] > 0.02 and err[-1] > errors[("Q4", "P0")][-1] + 0.01, (key, err[-1])
        assert err[-1] - err[-5] > 1e-3  # still rising: locking, not a limit load


# --- step size and cut-backs --------------------------------------------------------------------


def test_step_count_independence_on_proportional_path():
    """5 and 50 increments to half height end at the same stress and plastic strain (1e-8).

    Perfect plasticity with fixed principal axes: the exponential-map return is exact for any
    increment, so the answer cannot depend on the step (only on round-off and Newton's tol).
    """
    print()
    ends = {}
    for step in (0.1, 0.01):
        system, res, log = compress("Q4", "P0", step)
        print(f"step {step}: {log.increments} increments, {log.cutbacks} cut-backs, "
              f"iterations {log.iterations}")
        assert log.increments >= round(0.5 / step)
        ends[step] = cauchy(system, res.u, res.response.P)[0], res.state["alpha"]
    np.testing.assert_allclose(ends[0.1][0], ends[0.01][0], rtol=1e-8, atol=1e-8 * SY)
    np.testing.assert_allclose(ends[0.1][1], ends[0.01][1], rtol=1e-8)


def test_run_steps_cuts_back_a_step_too_large_and_still_arrives():
    """One step to half height with max_iterations = 4 cannot converge: run_steps cuts back
    (factor 0.5), grows again on easy increments, reaches t = 0.5 and matches the smooth run."""
    hard = NewtonOptions(force_floor=OPTIONS.force_floor, max_iterations=4)
    system, res, log = compress("Q4", "P0", step=0.5, options=hard)
    print(f"\ncut-backs {log.cutbacks}, t {np.round(log.t, 4).tolist()}, "
          f"iterations {log.iterations}")
    assert log.cutbacks > 0
    assert log.t[-1] == pytest.approx(0.5, abs=1e-12)
    _, smooth, _ = compress("Q4", "P0", step=0.05)
    np.testing.assert_allclose(cauchy(system, res.u, res.response.P)[0],
                               cauchy(system, smooth.u, smooth.response.P)[0],
                               rtol=1e-6, atol=1e-6 * SY)
    np.testing.assert_allclose(res.u, smooth.u, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(res.state["alpha"], smooth.state["alpha"], rtol=1e-6)


# --- objectivity ----------------------------------------------------------------------------------


def rotation_2d(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def test_rigid_rotation_of_a_stressed_body_is_objective():
    """Plane strain, finite strain, Q4/P0: a block upset by 10 % between sticking platens
    (inhomogeneous plastic state), then its top and bottom nodes rotated rigidly by 90 degrees in
    18 increments with the other nodes free. The free nodes follow the rotation, the Cauchy
    stress becomes Q sigma Q^T and the equivalent plastic strain does not change."""
    mesh = Rectangle(1.0, 1.0, 4, 4, element="Q4")
    system = MechanicalSystem(mesh, J2(E, NU, SY), section="plane_strain", strain="finite",
                              pressure="P0")
    X = mesh.nodes
    held = np.unique(np.concatenate([mesh.node_sets["bottom"], mesh.node_sets["top"]]))
    dofs = np.concatenate([2 * held, 2 * held + 1])
    top = np.isin(held, mesh.node_sets["top"]).astype(float)
    u, state = np.zeros(system.n_dofs), system.initial_state()
    for k in range(1, 5):
        values = np.concatenate([np.zeros(len(held)), -0.025 * k * top])
        res = newton(system, u, state, Constraints(dofs, values), options=OPTIONS)
        assert res.converged, res.message
        u, state = res.u, res.state
    assert state["alpha"].max() > 0.05 and np.ptp(state["alpha"]) > 0.01
    x0 = X + u.reshape(-1, 2)
    sigma0 = cauchy(system, u, res.response.P)[0]
    eqps0 = system.material.plastic_strain_measure(state)
    iterations = []
    for theta in np.radians(np.arange(5.0, 90.1, 5.0)):
        x_held = x0[held] @ rotation_2d(theta).T
        values = np.concatenate([x_held[:, 0] - X[held, 0], x_held[:, 1] - X[held, 1]])
        res = newton(system, u, state, Constraints(dofs, values), options=OPTIONS)
        assert res.converged, res.message
        u, state = res.u, res.state
        iterations.append(res.iterations)
    print(f"\nrotation increments of 5 degrees: iterations {iterations}")
    Q2 = rotation_2d(np.pi / 2)
    np.testing.assert_allclose(X + u.reshape(-1, 2), x0 @ Q2.T, atol=1e-9)
    Q = np.eye(3)
    Q[:2, :2] = Q2
    sigma = cauchy(system, u, res.response.P)[0]
    np.testing.assert_allclose(sigma, Q @ sigma0 @ Q.T, atol=1e-7 * SY)
    np.testing.assert_allclose(system.material.plastic_strain_measure(state), eqps0, atol=1e-10)
