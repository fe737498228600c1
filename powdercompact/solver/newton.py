"""Full Newton with the consistent tangent, a backtracking line search and stated criteria.

Convergence (docs/theory.md, "Solver criteria"): the free-dof residual satisfies
||r_f|| <= tol * f_ref, with f_ref = max(||f_int||, ||f_ext||, force_floor) over all dofs (the
reactions set the scale when the load is imposed by displacement), and either the last
correction satisfies ||du|| <= sqrt(tol) * max(||u||, length_floor) or the residual is already
a thousand times below its tolerance.
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from powdercompact.solver.constraints import Constraints
from powdercompact.solver.counters import Counts
from powdercompact.solver.linear import default_solver

log = logging.getLogger(__name__)

__all__ = ["Constraints", "NewtonOptions", "NewtonResult", "newton"]


@dataclass
class NewtonResult:
    """What one Newton run (or one active-set loop of runs) returns; every field is declared.

    active / penetration are filled by the active-set loop (solver.active_set): the held nodes
    per wall and how deep each entering node had gone; measures by the driver's trial (the
    unit-cell measures of a converged trial state, for landing on targets); retry_factor, when
    set on a refused result, is the fraction of the step to retry with (an event inside it).
    """

    converged: bool
    u: np.ndarray
    state: dict | None = None
    response: object = None
    f_int: np.ndarray | None = None
    K: object = None  # tangent at the converged point: the next increment's predictor
    residuals: list = field(default_factory=list)
    message: str = ""
    counts: Counts = field(default_factory=lambda: Counts(newton_runs=1))
    active: dict | None = None
    penetration: dict = field(default_factory=dict)
    measures: dict | None = None
    retry_factor: float | None = None
    friction: dict | None = None  # walls with friction: {label: (nodes, states, w_T, t_T, t_N)}
    states: dict | None = None  # walls with friction: the stick/slip state of every candidate
    # at convergence, the largest |target - value| of a constrained component (length): what
    # the final correction left of the conditions, round-off when they are met
    held_error: float = 0.0

    @property
    def iterations(self) -> int:
        """Residuals after the first (over every Newton run of an active-set loop): the measure
        of how hard an increment was that the step-size growth rule uses; the linear solves
        themselves are ``counts.factorisations``."""
        return max(len(self.residuals) - 1, 0)


@dataclass
class NewtonOptions:
    tol: float = 1e-8
    max_iterations: int = 25
    force_floor: float = 1e-12
    length_floor: float = 1e-12
    line_search: bool = True
    max_backtracks: int = 5
    divergence: float = 1e8


def _free_mask(n, dofs):
    mask = np.ones(n, dtype=bool)
    mask[dofs] = False
    return mask


def newton(system, u0, state0, constraints, f_ext=None, options=None, solver=None, start=None,
           contact=None):
    """Solve f_int(u) = f_ext on the free dofs with the constrained components at their
    targets, starting from u0 (components in the nodal frames of ``constraints``).

    start = (f, K) at u0, when known (the previous increment's converged force and tangent):
    the predictor then extrapolates along the last consistent tangent and costs no evaluation.
    A constraint with a ``relinearise`` (a curved wall) is re-linearised after every iteration
    and the run converges only once it is met (docs/theory.md section 8).
    contact: the semi-smooth Newton of contact (solver.active_set.ActiveSet): every correction
    is checked by ``contact.hold(u, du, r + K du)``, which returns the constraints of the
    active set the linearised iterate calls for, or None; the correction is then solved again
    from u with them, so a node that arrives costs a linear solve, not a Newton run
    (docs/theory.md section 8, "Semi-smooth Newton").
    """
    opt = options or NewtonOptions()
    solver = solver or default_solver()
    n = system.n_dofs
    f_ext = np.zeros(n) if f_ext is None else f_ext
    rot = constraints.rotation(n)
    u = u0.copy()
    dv_c = constraints.values - _local(rot, u0)[constraints.dofs]
    res = NewtonResult(False, u)
    if start is None:
        res.counts.evaluations += 1
    f, K = start if start is not None else system.evaluate(u, state0)[:2]
    step = _correction(solver, rot, K, f - f_ext, constraints, dv_c, u, res, contact)
    if step is None:
        return res
    du, constraints, rot, free, _, du_c = step
    r_prev = np.inf
    for it in range(opt.max_iterations + 1):
        u_try, f, K, resp, r_norm = _step(system, u, du, state0, f_ext, free, rot, opt, r_prev,
                                          it, res.counts, constraints.combine, du_c)
        if not np.isfinite(r_norm):
            res.message = "residual is not finite"
            return res
        u = u_try
        dv_c, rot = _relinearise(constraints, u, rot)
        if _curved_slip(constraints):  # the slip equations in the frames of u, where they hold
            r_norm = float(np.linalg.norm(constraints.combine(_local(rot, f - f_ext))[free]))
        f_ref = max(np.linalg.norm(f), np.linalg.norm(f_ext), opt.force_floor)
        res.residuals.append(r_norm / f_ref)
        log.debug("newton it %d: |r|/f_ref = %.3e", it, r_norm / f_ref)
        scale = max(np.linalg.norm(u), opt.length_floor)
        small_du = np.linalg.norm(du) <= np.sqrt(opt.tol) * scale
        held = dv_c is None or np.linalg.norm(dv_c) <= 1e-3 * np.sqrt(opt.tol) * scale
        if r_norm <= opt.tol * f_ref and held and (small_du or r_norm <= 1e-3 * opt.tol * f_ref):
            res.converged, res.u, res.response, res.f_int, res.K = True, u, resp, f, K
            res.held_error = float(np.abs(constraints.values - _local(rot, u)[constraints.dofs])
                                   .max(initial=0.0))
            res.state = resp.state
            return res
        if res.residuals[-1] > opt.divergence or it == opt.max_iterations:
            break
        r_prev = r_norm
        step = _correction(solver, rot, K, f - f_ext, constraints, dv_c, u, res, contact)
        if step is None:
            return res
        du, constraints, rot, free, changed, du_c = step
        if changed:  # the line search compares residuals over the new free dofs
            r_prev = float(np.linalg.norm(constraints.combine(_local(rot, f - f_ext), u)[free]))
    res.message = f"no convergence in {opt.max_iterations} iterations " \
                  f"(relative residual {res.residuals[-1]:.2e})"
    return res


def _correction(solver, rot, K, r, constraints, dv_c, u, res, contact):
    """(du, constraints, rotation, free mask, changed, du_c): the Newton correction at u,
    solved again with the active set its linearised iterate calls for until the set agrees
    (``contact``; None: the constraints as they are); None after a failed linear solve.
    du_c: when the set changed, the part of du that moves the constraints to their new targets
    (global axes; None otherwise), which the line search takes whole (_step)."""
    n = len(r)
    changed = False
    if contact is not None:
        contact.begin()
    while True:
        free = _free_mask(n, constraints.dofs)
        du = _solve(solver, rot, K, r, free, constraints, dv_c, res, u)
        new = None if du is None or contact is None else contact.hold(u, du, r + K @ du)
        if new is None:
            return None if du is None else (du, constraints, rot, free, changed,
                                            _targets_step(constraints, dv_c, rot, n)
                                            if changed else None)
        constraints, changed = new, True
        rot = constraints.rotation(n)
        dv_c = constraints.values - _local(rot, u)[constraints.dofs]


def _targets_step(constraints, dv_c, rot, n):
    """The increment (global axes) that puts the constraints of a new set on their targets:
    dv_c on the constrained components, nothing on the free ones; None when there is none."""
    if dv_c is None or not np.any(dv_c):
        return None
    dv = np.zeros(n)
    dv[constraints.dofs] = dv_c
    return dv if rot is None else rot.T @ dv


def _local(rot, u):
    """u in the nodal frames (v = R u), or u itself when no node is rotated."""
    return u if rot is None else rot @ u


def _curved_slip(constraints) -> bool:
    """Whether nodes slip with a force on a curved wall: their slip equation t_T - mu q t_N = 0
    is along the wall's tangent at the node, so its residual is measured in the frames
    re-linearised at the iterate (in the frames of the previous one it misses the frame's turn
    times t_N: up to 2e-6 of the largest t_N under a sphere, mu = 0.1). Frictionless runs and
    planes never take it, nor mu = 0: its slip row is the frictionless wall's free component,
    measured as that one is, so that mu = 0 repeats the frictionless run."""
    return constraints.slip is not None and constraints.relinearise is not None and any(
        t.wall.curved and t.wall.friction.mu > 0 for t in constraints.tangential)


def _relinearise(constraints, u, rot):
    """(corrections of the constrained components, rotation) at u: None and the old rotation
    for linear constraints (met exactly after the predictor)."""
    if constraints.relinearise is None:
        return None, rot
    frames, dv_c = constraints.relinearise(u)
    return dv_c, Constraints.rotation_of(len(u), frames)


def _solve(solver, rot, K, r, free, constraints, dv_c, res, u=None):
    """The correction du (global axes) for residual r with the constrained components moved by
    dv_c (None: not at all); None after a failed linear solve (res.message says why). The
    slip equations of walls with friction (``constraints.slip``) make the system unsymmetric:
    it is solved as such (solver.linear), the frictionless one as before; in 3D they are
    linearised at u first (solver.friction_3d)."""
    n = len(r)
    dv = np.zeros(n)
    dofs = constraints.dofs
    if dv_c is not None:
        dv[dofs] = dv_c
    if rot is not None:
        K, r = (rot @ K @ rot.T).tocsr(), rot @ r
    if constraints.slip is not None:
        constraints.linearise(u, r, K)
        K, r = constraints.combine(K), constraints.combine(r, u)
    rhs = -r[free] - (K @ dv)[free] if dv_c is not None else -r[free]
    done = solver.factorisations
    linear = solver.solve if constraints.slip is None else solver.solve_unsymmetric
    try:
        dv[free] = linear(_free_block().take(K, free), rhs)
    except (RuntimeError, np.linalg.LinAlgError) as exc:
        res.message = f"linear solve failed: {exc}"
        return None
    finally:
        res.counts.factorisations += solver.factorisations - done
    return dv if rot is None else rot.T @ dv


class _FreeBlock:
    """K[free][:, free] of a CSR K by an index map into K.data, rebuilt only when the free dofs
    or K's pattern change (the pattern is the assembly's, fixed between active-set changes):
    the same entries in the same order as scipy's fancy indexing, without its two copies."""

    def __init__(self):
        self._key = None

    def take(self, K, free):
        K = K.tocsr()
        if not K.has_canonical_format:
            return K[free][:, free]
        if not self._matches(K, free):
            self._build(K, free)
        return sp.csr_matrix((K.data[self._take], self._indices, self._indptr),
                             shape=self._shape)

    def _matches(self, K, free):
        if self._key is None:
            return False
        indptr, indices, mask = self._key
        return (K.indices.shape == indices.shape and indptr.shape == K.indptr.shape
                and np.array_equal(free, mask) and np.array_equal(K.indptr, indptr)
                and np.array_equal(K.indices, indices))

    def _build(self, K, free):
        n = K.shape[0]
        rows = np.repeat(np.arange(n), np.diff(K.indptr))
        self._take = np.nonzero(free[rows] & free[K.indices])[0]
        renumber = np.cumsum(free) - 1  # monotone, so CSR order is kept
        m = int(free.sum())
        self._indices = renumber[K.indices[self._take]].astype(np.int32)
        self._indptr = np.searchsorted(renumber[rows[self._take]],
                                       np.arange(m + 1)).astype(np.int32)
        self._shape = (m, m)
        self._key = (K.indptr.copy(), K.indices.copy(), free.copy())


_LOCAL = threading.local()


def _free_block() -> _FreeBlock:
    """This thread's _FreeBlock (runs of a sweep may share a process on threads)."""
    if not hasattr(_LOCAL, "block"):
        _LOCAL.block = _FreeBlock()
    return _LOCAL.block


def _step(system, u, du, state0, f_ext, free, rot, opt, r_prev, it, counts,
          combine=lambda v, u=None: v, du_c=None):
    """Apply du, backtracking (halving) while the free residual grows (not on the predictor);
    combine: the slip equations of the constraints (Constraints.combine). The part du_c that
    puts the constraints of a new set on their targets (an arrival, a stick point) is taken
    whole at every trial length: a linear condition is not imposed again (a curved wall's are,
    but not the planes beside it), so a shortened one stayed unmet at convergence (a stuck node
    off its stick point by up to 0.016 R0 in a sticking unload)."""
    alpha = 1.0
    for _ in range(opt.max_backtracks + 1):
        u_try = u + alpha * du if du_c is None or alpha == 1.0 else \
            u + alpha * du + (1.0 - alpha) * du_c
        counts.evaluations += 1
        try:
            with np.errstate(all="ignore"):
                f, K, resp = system.evaluate(u_try, state0)
        except ZeroDivisionError:  # the compiled material at an inverted point: no state there
            f = K = resp = None
            r_norm = np.inf
        else:
            r_norm = float(np.linalg.norm(combine(_local(rot, f - f_ext), u_try)[free]))
        if not opt.line_search or it == 0 or (np.isfinite(r_norm) and r_norm < r_prev):
            break
        alpha *= 0.5
    return u_try, f, K, resp, r_norm
