"""Adaptive stepping (solver/stepping.py) and stop rules (loadpaths/stops.py), checked directly
against the rules docs/theory.md states: initial step, growth by `growth` after an easy
increment (at most `easy_iterations` Newton iterations), the cap `max`, cut-back by `cutback`,
landing exactly on t_end; a stop rule fires on its side of the target and t_end puts a strain
or density target exactly at the end of the stage (eq. 1 with eqs. 4, 5).
"""

import numpy as np
import pytest

from powdercompact.cells.measures_2d import density_at
from powdercompact.loadpaths import ClosedDie, Isostatic, Proportional, Uniaxial, stop_rule
from powdercompact.solver.stepping import StepOptions, run_steps


class _Result:
    def __init__(self, converged, iterations):
        self.converged, self.iterations, self.message = converged, iterations, ""
        self.residuals, self.retry_factor = [1.0] * (iterations + 1), None


def _steps(options, t_end=0.05, iterations=4, fail_at=()):
    """The step sizes the stepper tries for a fake solver (converging in ``iterations``)."""
    tried = []

    def attempt(t, dt):
        tried.append(dt)
        return _Result(len(tried) not in fail_at, iterations)

    log = run_steps(attempt, lambda t, res: False, 0.0, t_end, options)
    return np.array(tried), log


def test_steps_grow_by_growth_up_to_the_cap_and_land_on_the_end():
    """1e-3, then x1.5 after each increment of <= 4 iterations, capped at 1e-2; the last step
    is cut to land on t_end = 0.05 to 1e-15."""
    tried, log = _steps(StepOptions(initial=1e-3, max=1e-2, growth=1.5, easy_iterations=4))
    expected = [1e-3 * 1.5**k for k in range(6)]  # 1e-3 ... 7.59e-3
    assert tried[:6] == pytest.approx(expected, rel=1e-12)
    assert tried[6:-1] == pytest.approx(1e-2, rel=1e-12)
    assert log.t[-1] == pytest.approx(0.05, abs=1e-15)
    assert tried.sum() == pytest.approx(0.05, rel=1e-12)
    assert log.increments == len(tried) and log.cutbacks == 0


def test_a_hard_increment_does_not_grow_the_step():
    tried, _ = _steps(StepOptions(initial=1e-3, max=1e-2, easy_iterations=4), iterations=5,
                      t_end=5e-3)
    assert tried == pytest.approx([1e-3] * 5, rel=1e-12)


@pytest.mark.parametrize("events", ["implicit", "land"])
def test_the_step_grows_on_the_newton_iterations_alone(events):
    """The semi-smooth Newton holds arrivals within its run, so the growth rule reads the
    iterations alone, whatever the events and however many runs: four iterations are easy
    (the step grows by 1.5), five in one run or six over two runs hard (it stays)."""
    from powdercompact.solver.counters import Counts

    def tried(iterations, runs):
        sizes = []

        def attempt(t, dt):
            sizes.append(dt)
            res = _Result(True, iterations)
            res.counts = Counts(attempts=1, newton_runs=runs)
            return res

        run_steps(attempt, lambda t, res: False, 0.0, 1e-2,
                  StepOptions(initial=1e-3, max=1e-2, growth=1.5, easy_iterations=4,
                              contact_events=events))
        return sizes

    assert tried(4, 2)[:3] == pytest.approx([1e-3, 1.5e-3, 2.25e-3], rel=1e-12)
    assert tried(5, 1) == pytest.approx([1e-3] * 10, rel=1e-12)
    assert tried(6, 2) == pytest.approx([1e-3] * 10, rel=1e-12)


def test_a_failed_step_is_cut_back_and_counted():
    """A failure halves the step (cutback 0.5) and counts one cut-back; growth resumes after."""
    tried, log = _steps(StepOptions(initial=1e-3, max=1e-2, growth=1.5, cutback=0.5),
                        fail_at=(2,), t_end=4e-3)
    assert tried[:4] == pytest.approx([1e-3, 1.5e-3, 0.75e-3, 1.125e-3], rel=1e-12)
    assert log.cutbacks == 1
    assert log.increments == len(tried) - 1


def test_strain_stop_rules_fire_on_their_side_of_the_target():
    rule = stop_rule(to_Ez=-0.1)
    assert rule.reached({"Ez": -0.1}) and rule.reached({"Ez": -0.2})
    assert not rule.reached({"Ez": -0.0999})
    rule = stop_rule(to_density=0.8)
    assert rule.reached({"density": 0.8}) and not rule.reached({"density": 0.7999})
    rule = stop_rule(to_Sz_sy=-1.2)  # scenes give Sz with compression < 0; measures are > 0
    assert rule.reached({"Sz_sy": 1.2}) and not rule.reached({"Sz_sy": 1.19})


@pytest.mark.parametrize("path", [Isostatic(), ClosedDie(), Proportional(1.1 * np.pi)],
                         ids=["isostatic", "closed_die", "proportional"])
def test_t_end_puts_a_density_target_at_the_end_of_the_stage(path):
    """density_at(start + t_end (dEr, dEz)) = target to round-off, from a non-zero start."""
    start = (-0.01, -0.02)
    t = stop_rule(to_density=0.8).t_end(path, start, start_density=density_at(*start))
    dEr, dEz = path.direction()
    assert density_at(start[0] + t * dEr, start[1] + t * dEz) == pytest.approx(0.8, rel=1e-13)


def test_t_end_of_a_strain_target_and_density_at_follow_eq_1():
    """Ez target on a uniaxial path: t_end = (target - Ez0) / |dEz|. Eq. 1: the sphere
    (4/3 pi R0^3) in its cell, the cylinder of radius R and height 2 H (R = R0 e^Er,
    H = R0 e^Ez)."""
    assert stop_rule(to_Ez=-0.3).t_end(Uniaxial(), (0.0, -0.1)) == pytest.approx(0.2, abs=1e-15)
    Er, Ez = 0.03, -0.2
    cell = np.pi * np.exp(Er) ** 2 * 2 * np.exp(Ez)
    assert density_at(Er, Ez) == pytest.approx(4 / 3 * np.pi / cell, rel=1e-14)
