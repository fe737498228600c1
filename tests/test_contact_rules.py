"""The contact rules of docs/theory.md, section 8, checked directly at every converged increment.

- no held node pulls on its wall: normal force >= -force_tol x the largest contact force
  (ActiveSetOptions.force_tol = 1e-10), and no free node lies inside a wall (gap >= -gap_tol,
  gap_tol = 1e-10 R0);
- nodes are released when the load falls and come back into contact when it rises again;
- a contact event is located: no node of a committed step went deeper than pen_tol into a wall
  before being held; without the location the load departs from the located curve (up to 70 %
  in docs/theory.md);
- at most StepOptions.max_events shortened attempts in a row, after which a step counts as a
  cut-back; a restart of the active set with every contact open keeps the Newton iterations of
  the abandoned attempt in the count.
Level-1 sphere (Q4/P0, finite strain): a few seconds per run.
"""

import numpy as np
import pytest

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import Driver
from powdercompact.errors import SolverFailure
from powdercompact.loadpaths import Isostatic, Uniaxial, Unload, stop_rule
from powdercompact.materials import J2
from powdercompact.mesh import QuarterDisk
from powdercompact.solver import active_set
from powdercompact.solver.newton import NewtonResult
from powdercompact.solver.stepping import StepOptions, run_steps

E, NU, SY = 1000.0, 0.3, 1.0
FORCE_TOL, GAP_TOL = 1e-10, 1e-10  # ActiveSetOptions defaults (relative force, length / R0)


def _contact_state(model, inc):
    """(stage, held node ids per wall, smallest force / largest force, smallest free gap)."""
    x = model.mesh.nodes + inc.cell.u.reshape(-1, 2)
    forces = {k: w.normal_forces(inc.f_int, inc.cell.active[k], x)
              for k, w in model.walls.items()}
    scale = max(np.abs(f).max(initial=0.0) for f in forces.values())
    fmin = min(f.min(initial=np.inf) for f in forces.values())
    gmin = min(w.gap(x[np.setdiff1d(w.candidates, inc.cell.active[k])]).min(initial=np.inf)
               for k, w in model.walls.items())
    held = {k: set(inc.cell.active[k].tolist()) for k in model.walls}
    return inc.cell.stage, held, fmin / scale if scale > 0 else 0.0, gmin


@pytest.fixture(scope="module", params=["land", "implicit"])
def cycle(request):
    """Isostatic to Ez = -0.03, unloaded to zero load, re-loaded isostatically to Ez = -0.04;
    with contact events landed, and held implicitly (the semi-smooth Newton: arrivals held
    inside the iteration, docs/theory.md section 8), where the same rules must hold."""
    model = UnitCellModel(QuarterDisk(level=1), J2(E, NU, SY))
    rows = []
    driver = Driver(model, observers=[lambda inc: rows.append(_contact_state(model, inc))],
                    stepping=StepOptions(contact_events=request.param))
    driver.run(Isostatic(), stop_rule(to_Ez=-0.03))
    driver.run(Unload(), None)
    # the state the unload stage leaves (a wall it opened is put back, holding one node)
    rows.append((1, {k: set(v.tolist()) for k, v in driver.cell.active.items()}, 0.0, np.inf))
    driver.run(Isostatic(), stop_rule(to_Ez=-0.04))
    return rows


def test_no_held_node_pulls_and_no_free_node_penetrates(cycle):
    """Measured at level 1: smallest held force +9e-4 of the largest, smallest free gap
    +2e-6 R0; a node kept in tension (never released) reads -1 here."""
    assert min(r[2] for r in cycle) >= -FORCE_TOL
    assert min(r[3] for r in cycle) >= -GAP_TOL


def test_nodes_are_released_on_unloading_and_contact_again_on_reloading(cycle):
    """Level 1: the top contact goes 3 -> 1 node and the lateral 2 -> 1 on unloading; reloading
    past the first loading brings both back to at least the nodes held at its peak."""
    peak = [r[1] for r in cycle if r[0] == 0][-1]
    unloaded = [r[1] for r in cycle if r[0] == 1][-1]
    reloaded = [r[1] for r in cycle if r[0] == 2][-1]
    for wall in ("top", "lateral"):
        assert len(unloaded[wall]) < len(peak[wall]), f"no {wall} node released"
        assert len(unloaded[wall]) >= 1, f"the {wall} wall must still touch at zero load"
        assert reloaded[wall] >= peak[wall], f"released {wall} nodes not back in contact"


def _uniaxial(locate, to_Ez=-0.03):
    """Level-1 uniaxial run; returns (Lz, Ez, deepest penetration of each committed step, tol)."""
    model = UnitCellModel(QuarterDisk(level=1), J2(E, NU, SY), walls=("top",))
    driver = Driver(model)
    if not locate:
        driver.refuse_deep_entry = lambda res: None
    rows, deepest = [], []
    commit = driver.commit

    def recording_commit(positions, res):
        deepest.append(max(res.penetration.values(), default=0.0))
        return commit(positions, res)

    driver.commit = recording_commit
    driver.observers.append(lambda inc: rows.append((inc.measures["Lz"], inc.measures["Ez"])))
    driver.run(Uniaxial(), stop_rule(to_Ez=to_Ez))
    L, Ez = np.array(rows).T
    return L, Ez, np.array(deepest), driver.pen_tol


@pytest.fixture(scope="module")
def located():
    return _uniaxial(locate=True)


def test_a_located_step_lands_within_the_penetration_tolerance(located):
    """Every committed step: deepest entering node <= pen_tol (0.96 pen_tol measured); and
    nodes did enter (the contact grew from 1 to 2 nodes), so the bound was exercised."""
    _, _, deepest, tol = located
    assert deepest.max() <= tol
    assert deepest.max() > 0.1 * tol


def test_without_event_location_the_load_jumps(located):
    """Switched off, a node snaps on from 350 pen_tol deep and Lz departs from the located curve
    by 45 % at one increment (level 1; docs/theory.md: up to 70 %). Bound: more than 20 %."""
    L, Ez, _, tol = located
    L2, Ez2, deepest, _ = _uniaxial(locate=False)
    assert deepest.max() > 100 * tol
    departure = np.abs(L2 / np.interp(-Ez2, -Ez, L) - 1).max()
    assert departure > 0.2


@pytest.mark.parametrize("depth, refused", [(0.5, False), (1.0, False), (1.5, True), (30.0, True)])
def test_a_step_is_refused_exactly_when_a_node_entered_deeper_than_pen_tol(depth, refused):
    """refuse_deep_entry's rule, at depths in units of pen_tol: a converged step whose
    deepest entering node is at most pen_tol deep stands; any deeper is refused with a retry
    fraction in (0, 1) (the regula falsi search then starts from it)."""
    model = UnitCellModel(QuarterDisk(level=1), J2(E, NU, SY), walls=("top",))
    driver = Driver(model)
    node = int(model.walls["top"].candidates[-1])
    res = NewtonResult(True, np.zeros(model.system.n_dofs))
    res.penetration = {("top", node): depth * driver.pen_tol}
    driver.refuse_deep_entry(res)
    assert res.converged is (not refused)
    assert (res.retry_factor is not None) is refused
    if refused:  # the secant estimate (g0 + pen_tol/2) / (g0 + depth), g0 the committed gap
        g0 = driver._committed_gap(("top", node))
        assert res.retry_factor == pytest.approx((g0 + 0.5 * driver.pen_tol)
                                                 / (g0 + depth * driver.pen_tol), rel=1e-12)
        assert 0.0 < res.retry_factor < 1.0


class _Result:
    """A stand-in for NewtonResult as run_steps sees it."""

    def __init__(self, converged, retry=None):
        self.converged, self.iterations, self.residuals, self.message = converged, 2, [1, 0], ""
        self.retry_factor = retry


def test_event_location_gives_up_after_max_events_shortened_attempts():
    """An event that is never landed on: exactly max_events shortened attempts (each at
    retry x the step), then the step counts as a cut-back; a converged step resets the count."""
    steps = []

    def attempt(t, dt):
        steps.append(dt)
        if len(steps) <= 4:
            return _Result(False, retry=0.5)
        return _Result(True)

    options = StepOptions(initial=0.1, max=1.0, max_events=3)
    log = run_steps(attempt, lambda t, res: True, 0.0, 1.0, options)
    assert steps[:4] == pytest.approx([0.1, 0.05, 0.025, 0.0125])
    assert log.cutbacks == 1  # the 4th refusal is a cut-back: 0.5 x 0.0125
    assert steps[4] == pytest.approx(0.5 * 0.0125)


def test_a_located_event_resumes_the_previous_step_size():
    """After landing on the event the stepper carries on with the step that was working."""
    steps = []

    def attempt(t, dt):
        steps.append(dt)
        return _Result(False, retry=0.25) if len(steps) == 2 else _Result(True)

    run_steps(attempt, lambda t, res: len(steps) >= 4, 0.0, 1.0,
              StepOptions(initial=0.1, max=1.0, growth=1.0, max_events=3))
    assert steps == pytest.approx([0.1, 0.1, 0.025, 0.1])


def test_max_cutbacks_ends_the_run_with_a_failure():
    def attempt(t, dt):
        return _Result(False)

    with pytest.raises(SolverFailure) as info:
        run_steps(attempt, lambda t, res: False, 0.0, 1.0, StepOptions(max_cutbacks=3))
    assert info.value.last.cutbacks == 4  # the 4th cut-back in a row exceeds 3


def test_an_active_set_restart_keeps_the_abandoned_iterations(monkeypatch):
    """A Newton failure with the inherited set restarts with every contact open; the returned
    residual history holds the failed run's residuals too (every iteration is counted)."""
    model = UnitCellModel(QuarterDisk(level=1), J2(E, NU, SY))
    driver = Driver(model)
    driver.run(Isostatic(), stop_rule(to_Ez=-0.002))
    held = {k: v.copy() for k, v in driver.cell.active.items()}
    assert any(len(v) for v in held.values())
    calls = []
    real = active_set.newton

    def failing_first(*args, **kwargs):
        res = real(*args, **kwargs)
        calls.append((len(res.residuals), args[3].dofs.size))
        if len(calls) == 1:
            return NewtonResult(False, res.u, residuals=list(res.residuals), message="forced")
        return res

    monkeypatch.setattr(active_set, "newton", failing_first)
    positions = {k: v * (1 - 1e-3) for k, v in driver.cell.positions.items()}
    res = driver.solve_at(positions)
    assert res.converged
    assert len(calls) >= 2
    assert calls[1][1] == model.base.dofs.size  # the restart holds no wall dof
    assert len(res.residuals) == sum(n for n, _ in calls)


def test_a_roller_on_a_node_a_wall_put_in_a_frame_is_written_in_that_frame():
    """solver.active_set._base_in_frames (pins active_set internals): node 3 held by u_z = 0.25
    and put by a wall into the frame R = [[0, -1], [1, 0]] (local = R global): e_z has the
    local components R[:, 1] = (-1, 0), so the condition becomes v_0 = -0.25 on dof 2 x 3 + 0;
    node 1's u_r = 0.5 in no new frame, and a node already in a base frame, stay as they are."""
    from powdercompact.solver.constraints import Constraints

    R = np.array([[0.0, -1.0], [1.0, 0.0]])
    base = Constraints(np.array([2, 7]), np.array([0.5, 0.25]))
    dofs, values = active_set._base_in_frames(base, {3: R}, 2)
    np.testing.assert_array_equal(dofs, [2, 6])
    np.testing.assert_array_equal(values, [0.5, -0.25])
    assert active_set._base_in_frames(base, {}, 2) == (base.dofs, base.values)
    tilted = np.array([[0.8, 0.6], [-0.6, 0.8]])
    with pytest.raises(ValueError, match="node 3: the condition on its component 1"):
        active_set._base_in_frames(base, {3: tilted}, 2)
