"""Runs load-path stages on a UnitCellModel: adaptive steps, contact, measures, observers.

Every converged increment is passed to the observers as an ``Increment`` (history rows, VTK
frames, checkpoints and progress all hang off this one event).
"""

from __future__ import annotations

import copy
import logging
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from powdercompact.cells.measures_2d import friction_measures as _friction_measures
from powdercompact.errors import SolverFailure
from powdercompact.solver.active_set import solve_with_contact
from powdercompact.solver.contact_events import deepest_entry, locate_contact
from powdercompact.solver.counters import Counts
from powdercompact.solver.friction import FrictionStart, initial_history, updated_history
from powdercompact.solver.landing import Lander
from powdercompact.solver.linear import default_solver
from powdercompact.solver.newton import NewtonOptions
from powdercompact.solver.stepping import StepOptions, run_steps
from powdercompact.solver.wall_control import unload

log = logging.getLogger(__name__)


@dataclass
class _Shorten:
    """An attempt not made: the step is to end at ``retry_factor`` of itself (a turning point)."""

    retry_factor: float
    message: str
    converged: bool = False


def _next_turn(path, t, dt):
    """A _Shorten when the step t -> t + dt passes one of the path's breakpoints, else None."""
    tol = 1e-12 * max(abs(t), 1.0)
    for b in path.breakpoints():
        if t + tol < b < t + dt - tol:
            return _Shorten((b - t) / dt, f"landing on the path's turning point at t = {b:.6g}")
    return None


@dataclass
class CellState:
    """The converged state of the cell: what a checkpoint stores.

    friction: the slip history of the walls with friction ({} without): per wall label
    ``<label>.state`` the stick/slip state of each candidate node at the last increment
    (solver.friction: 0 stick or not held, +-1 slipping; in 3D 1, solver.friction_3d),
    ``<label>.slip`` each candidate's
    accumulated slip |w_T| (length), ``<label>.dissipation`` the energy friction dissipated,
    sum of mu t_N |w_T| over the increments (force x length, as the nodal forces are).
    """

    u: np.ndarray
    material: dict
    active: dict
    positions: dict
    step: int = 0
    stage: int = 0
    friction: dict = field(default_factory=dict)

    def copy(self):
        return copy.deepcopy(self)


@dataclass
class Increment:
    """One converged increment, as observers see it.

    iterations: the linear solves (Newton corrections, the predictor's included) of the accepted
    attempt, over its Newton runs; counts: everything the increment cost, its rejected attempts
    included (solver.counters).
    """

    model: object
    cell: CellState
    measures: dict
    response: object
    f_int: np.ndarray
    iterations: int
    residuals: list = field(default_factory=list)
    counts: Counts = field(default_factory=Counts)
    friction: dict | None = None  # walls with friction: NewtonResult.friction of the increment


@dataclass
class Snapshot:
    """The committed state of a Driver: everything its next increment reads. A checkpoint
    stores one (observers.checkpoint), a restart restores it; nothing else reaches in.

    tangent: the CSR data of the predictor tangent on the model's fixed sparsity pattern (None
    before the first increment); counters: the run's totals (``total_iterations``,
    ``cutbacks`` as ints, ``counts``, ``pending`` as Counts dicts), {} to leave a driver's own.
    """

    cell: CellState
    f_int: np.ndarray | None
    measures: dict
    iterations: int
    tangent: np.ndarray | None = None
    counters: dict = field(default_factory=dict)


def initial_cell(model) -> CellState:
    return CellState(np.zeros(model.system.n_dofs), model.system.initial_state(),
                     {k: np.zeros(0, dtype=np.int64) for k in model.walls},
                     {k: w.position for k, w in model.walls.items()},
                     friction=initial_history(model.walls))


def friction_measures(model, history, results) -> dict:
    """The unit-cell measures of friction (measures_2d.friction_measures) for ``model``; a
    model with measures of its own (the 3D cell's wall families) gives them."""
    own = getattr(model, "friction_measures", None)
    if own is not None:
        return own(history, results)
    sy = getattr(model.material, "sigma_y", None) or 1.0
    volume = getattr(model, "volume", 1.0)
    return _friction_measures(model.R0, sy, volume, history, results)


class Driver:
    """Advance a model through stages; observers are callables taking an Increment."""

    def __init__(self, model, *, newton=None, stepping=None, observers=(), progress=None):
        self.model = model
        self.newton = newton or NewtonOptions(force_floor=model.force_floor,
                                              length_floor=model.length_floor)
        self.stepping = stepping or StepOptions()
        self.observers = list(observers)
        self.progress = progress
        self.pen_tol = model.penetration_tol
        # one per run: it keeps its symbolic factorisation; the section picks it (linear.py)
        self.solver = default_solver(getattr(model, "section", None))
        self.cell = initial_cell(model)
        self.engaged = tuple(model.walls)  # walls taking part in the current stage
        self.predictor = None  # (f_int, K) of the last converged increment
        self.total_iterations = 0
        self.cutbacks = 0
        self.counts = Counts()  # the whole run, every attempt
        self.pending = Counts()  # since the last committed increment
        self.last = None
        self.on_step = None  # on_step(stage_state) after each increment inside a stage (restarts)
        self.landers = []  # one per strain-driven stage: its landing trials
        self._located = None  # (t, dt, result): the trial that lands on a contact event

    # -- state ---------------------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        """The committed state, sharing its arrays (none is ever changed in place)."""
        c, last = self.cell, self.last
        cell = CellState(c.u, dict(c.material), dict(c.active), dict(c.positions), c.step,
                         c.stage, dict(c.friction))
        counters = {"total_iterations": int(self.total_iterations),
                    "cutbacks": int(self.cutbacks), "counts": self.counts.as_dict(),
                    "pending": self.pending.as_dict()}
        return Snapshot(cell, None if last is None else last.f_int,
                        {} if last is None else dict(last.measures),
                        0 if last is None else int(last.iterations),
                        None if self.predictor is None else self.predictor[1].data, counters)

    def restore(self, snap: Snapshot) -> None:
        """Continue from ``snap``, whose cell holds exactly this model's walls. ``last``
        becomes an Increment of the stored measures and internal forces (no element response
        is stored); the counters are taken over when the snapshot has them."""
        m = self.model
        cell = snap.cell.copy()
        for label, wall in m.walls.items():
            wall.position = cell.positions[label]
        self.cell = cell
        self.last = Increment(m, cell, dict(snap.measures), None, np.array(snap.f_int),
                              int(snap.iterations), [])
        pattern = m.system.pattern
        self.predictor = None
        if snap.tangent is not None and snap.tangent.shape == pattern.indices.shape:
            K = sp.csr_matrix((np.array(snap.tangent), pattern.indices, pattern.indptr),
                              shape=pattern.shape)
            self.predictor = (np.array(snap.f_int), K)
        for key, value in snap.counters.items():
            setattr(self, key, Counts(**value) if isinstance(value, dict) else int(value))

    @property
    def walls(self) -> dict:
        """The walls of the current stage: a wall the stage does not drive is no wall at all
        (uniaxial after a closed-die precompact has Sr = 0, not a fixed lateral wall)."""
        return {k: w for k, w in self.model.walls.items() if k in self.engaged}

    def engage(self, labels):
        """Take part only with ``labels``; the others lose their contacts."""
        self.engaged = tuple(k for k in self.model.walls if k in labels)
        for k in self.model.walls:
            if k not in self.engaged and len(self.cell.active[k]):
                self.cell.active[k] = np.zeros(0, dtype=np.int64)
                self.predictor = None

    # -- one increment -------------------------------------------------------------------------
    def solve_at(self, positions, cell=None, locate_events=False):
        """Converge the cell with the walls at ``positions`` from the committed state.

        locate_events: the caller rejects a step in which a node entered a wall deeper than
        pen_tol (refuse_deep_entry), so the attempt stops at the first such Newton run.
        """
        cell = cell or self.cell
        m = self.model
        for label, pos in positions.items():
            m.walls[label].position = pos
        walls = list(self.walls.values())
        active = {k: cell.active[k] for k in self.walls}
        start = self.predictor if cell is self.cell else None
        friction = None
        if any(w.friction.active for w in walls):
            friction = FrictionStart(cell.u, dict(cell.positions), {
                w.label: cell.friction[f"{w.label}.state"] for w in walls if w.friction.active})
        res = solve_with_contact(m.system, cell.u, cell.material, m.base, walls, active,
                                 newton_options=self.newton, solver=self.solver, start=start,
                                 event_depth=self.pen_tol if locate_events else None,
                                 friction=friction,
                                 semismooth=self.stepping.contact_events == "implicit")
        self.count(Counts(attempts=1, newton_runs=res.counts.newton_runs,
                          factorisations=res.counts.factorisations,
                          evaluations=res.counts.evaluations))
        return res

    def count(self, counts: Counts) -> None:
        """Book work done towards the next increment (and the run's totals)."""
        self.pending += counts
        self.counts += counts

    def refuse_deep_entry(self, res):
        """Refuse a converged step in which a node went deeper than pen_tol into a wall before
        being held (docs/theory.md section 8, "Contact events").

        res.retry_factor is then the secant estimate of the fraction at which the deepest
        entering node touched, (g0 + pen_tol/2) / (g0 + depth): the first trial of the regula
        falsi search that :meth:`trial` runs on it (contact_events.locate_contact).
        """
        event = deepest_entry(res) if res.converged else None
        if event is None or event.depth <= self.pen_tol:
            return
        (label, node), pen = event.key, event.depth
        g0 = max(self._committed_gap(event.key), 0.0)
        res.converged = False
        res.retry_factor = (g0 + 0.5 * self.pen_tol) / (g0 + pen)
        res.message = f"node {node} entered the {label} wall {pen:.2e} deep: shortening the step"

    def commit(self, positions, res):
        """Store the converged ``res`` (its active sets included) with the walls at positions."""
        c = self.cell
        active = self._all(res.active or {})
        c.u, c.material, c.active = res.u, res.state, active
        if c.friction:
            c.friction = updated_history(c.friction, res.friction, self.model.walls)
        c.positions = {**c.positions, **positions}
        for label, pos in positions.items():  # where the committed solve put them
            self.model.walls[label].position = pos
        c.step += 1
        self.predictor = (res.f_int, res.K)
        measures = self.measure(res.u, res.f_int, active)
        if c.friction:
            measures.update(friction_measures(self.model, c.friction, res.friction))
        inc = Increment(self.model, c, measures, res.response,
                        res.f_int, res.counts.factorisations, res.residuals, self.pending,
                        res.friction)
        self.pending = Counts()
        self.total_iterations += inc.iterations
        self.last = inc
        for obs in self.observers:
            obs(inc)
        return inc

    def measure(self, u, f_int, active):
        """The model's measures (its own names) of a state, with the current stage's walls."""
        return self.model.measure(u, f_int, active, self.engaged)

    # -- stages ----------------------------------------------------------------------------------
    def run(self, path, stop, resume=None):
        """Run one strain-driven stage (or an unload) until its stop rule fires.

        The stage lands on its target and on the targets of observers that ask for increments
        at given measures (``landing_targets()``, e.g. VTK frames at Ez or density); it raises
        TargetNotReached when it ends short of its target (powdercompact.loadpaths.stops).
        ``resume``: a stage state from :attr:`on_step` (a restart checkpoint taken inside this
        stage); the stage continues from it as if it had never stopped.
        """
        if path.force_controlled:
            return self.unload()
        m = self.model
        labels = m.wall_labels(path.walls)  # the model's walls for the path's (lateral: x, y)
        missing = set(labels) - set(m.walls)
        if missing:
            raise ValueError(f"{path.describe()} drives walls {sorted(missing)} "
                             "that this model does not have")
        self.engage(labels)
        start = tuple(map(float, resume["start"])) if resume is not None else self._strains()
        # a restart inside the stage keeps the stage's own start (its density included)
        rho0 = (float(resume["start_density"]) if resume is not None and "start_density" in resume
                else float(self.committed_measures()["density"]))
        path.begin(start, rho0, m.section)
        # a curved wall's cell is not eq. 1's: its density follows from no strain alone
        follows = getattr(m, "density_follows_strains", True)
        t_end = stop.t_end(path, start, start_density=rho0 if follows else None,
                           section=m.section)
        lander = Lander(lambda t, dt: self.trial(path, start, t, dt))
        self.landers.append(lander)
        ended = {}

        def attempt(t, dt):
            turn = _next_turn(path, t, dt)
            if turn is not None:  # land on the path's turning point first
                return turn
            targets = [stop.landing] if stop.landing is not None else []
            for obs in self.observers:
                targets += getattr(obs, "landing_targets", lambda: [])()
            return lander.attempt(t, dt, targets, self.committed_measures())

        def commit(t, res):
            inc = self.commit(m.positions(path, start, t), res)
            why = stop.short_of_target(inc.measures, self.initial_density)
            if why:
                ended["why"] = why
            return bool(why) or stop.reached(inc.measures)

        def after(state):
            if self.on_step is not None:
                self.on_step({**state, "start": [float(start[0]), float(start[1])],
                              "start_density": rho0})

        try:
            steplog = run_steps(attempt, commit, 0.0, t_end, self.stepping, self.progress,
                                where=lambda t: m.where(path, start, t),
                                resume=resume, after=after)
        except SolverFailure as exc:
            self.cutbacks += exc.last.cutbacks if exc.last else 0
            raise
        self.cutbacks += steplog.cutbacks
        self.cell.stage += 1
        last = self.committed_measures()
        if stop.quantity is not None and not stop.reached(last):
            raise stop.failure(last, ended.get("why") or
                               f"the stage ended at its strain limit ({t_end:g} along the path)")
        return steplog

    def trial(self, path, start, t, dt):
        """Converge the increment t -> t + dt from the committed state, with its measures; a
        step in which a node entered a wall too deep is refused with the fraction at which it
        touches, and the trial located there answers the stepper's retry (contact_events)."""
        if self._located is not None:
            lt, ldt, located = self._located
            self._located = None
            if lt == t and math.isclose(ldt, dt, rel_tol=1e-9, abs_tol=1e-15):
                return located
        res = self._trial(path, start, t, dt)
        if res.converged or res.retry_factor is None or not res.penetration:
            return res
        f, located = locate_contact(lambda f: self._trial(path, start, t, f * dt),
                                    self._gap, self._committed_gap, self.pen_tol, res)
        res.retry_factor = f
        if located is not None:
            self._located = (t, f * dt, located)
            res.message = f"{res.message}; landing on the touch at {f:.4g} of the step"
        return res

    def _trial(self, path, start, t, dt):
        land = self.stepping.contact_events == "land"
        res = self.solve_at(self.model.positions(path, start, t + dt), locate_events=land)
        if land:
            self.refuse_deep_entry(res)
        if res.converged:
            res.measures = self.measure(res.u, res.f_int, self._all(res.active))
        return res

    def _gap(self, res, key):
        """The gap of node key = (wall label, node) at a converged trial state (its walls where
        that trial put them)."""
        label, node = key
        return float(self.model.walls[label].gap(self._position(res.u, node))[0])

    def _committed_gap(self, key):
        label, node = key
        x = self._position(self.cell.u, node)
        return float(self.model.walls[label].gap(x, self.cell.positions[label])[0])

    def _position(self, u, node):
        """The current position of ``node`` under displacements u, as a (1, dim) array."""
        X = self.model.mesh.nodes
        return (X[node] + u.reshape(-1, X.shape[1])[node])[None]

    def _all(self, active):
        return {k: active.get(k, np.zeros(0, dtype=np.int64)) for k in self.model.walls}

    def committed_measures(self) -> dict:
        """The measures of the committed state (of the undeformed cell before any increment)."""
        if self.last is not None:
            return self.last.measures
        c = self.cell
        return self.measure(c.u, np.zeros(self.model.system.n_dofs), c.active)

    @property
    def initial_density(self) -> float:
        """The density of the undeformed cell: below FULL_DENSITY where there is a pore."""
        return float(self.model.initial_density)

    def _strains(self):
        """(Er, Ez) of the committed state, from wall positions or the particle's extent."""
        if self.last is not None:
            return self.last.measures["Er"], self.last.measures["Ez"]
        return 0.0, 0.0

    def unload(self, tol=1e-6, max_corrections=20, substeps=4):
        """Retreat the walls until every wall load is below tol x its peak (force control to 0)."""
        c = self.cell

        def step(positions):
            res = self.solve_at(positions)
            if res.converged:
                self.commit(positions, res)
            return res

        def cutback():
            self.cutbacks += 1

        out = unload(self.model.system, self.model.base, self.walls, c, self.last.f_int, step,
                     self.count, cutback, self.model.describe_positions, tol=tol,
                     max_corrections=max_corrections, substeps=substeps)
        c.stage += 1
        return out
