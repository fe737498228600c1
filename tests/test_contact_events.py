"""Landing a step on the touch of a node (solver/contact_events.py), on gaps whose root is known.

A stand-in trial converges when no node is deeper than pen_tol and is refused (retry_factor
set) otherwise, as Driver.trial does; a node's gap is a given function of the step fraction f.
"""

from __future__ import annotations

import numpy as np
import pytest

from powdercompact.solver.contact_events import deepest_entry, locate_contact

TOL = 1e-6  # pen_tol


class _Trial:
    """Trials of the step shortened to f with node gaps g_k(f); records every fraction tried."""

    def __init__(self, gaps, converges_below=np.inf):
        self.gaps, self.converges_below, self.tried = gaps, converges_below, []

    def __call__(self, f):
        self.tried.append(f)
        return _Result({k: g(f) for k, g in self.gaps.items()}, f < self.converges_below)

    def gap(self, res, key):
        return res.g[key]

    def gap0(self, key):
        return self.gaps[key](0.0)


class _Result:
    def __init__(self, g, newton_converged):
        self.g = g
        self.penetration = {k: -v for k, v in g.items() if v < 0}
        deep = any(v < -TOL for v in g.values())
        self.converged = newton_converged and not deep
        self.retry_factor = 0.5 if newton_converged and deep else None


def test_a_curved_gap_is_landed_within_the_tolerance_in_a_few_trials():
    """g(f) = 1e-3 (1 - 3 f + f^2): the touch at f = (3 - sqrt 5) / 2 = 0.382; the landed
    trial has the node in contact no deeper than pen_tol, in at most 6 trials (Illinois
    converges superlinearly; bisection would need about 10 for the band 1e-6 / 1e-3)."""
    node = ("top", 7)
    trial = _Trial({node: lambda f: 1e-3 * (1 - 3 * f + f * f)})
    refused = trial(1.0)
    f, res = locate_contact(trial, trial.gap, trial.gap0, TOL, refused)
    assert res is not None and res.converged and node in res.penetration
    assert 0 < res.penetration[node] <= TOL
    assert abs(f - (3 - np.sqrt(5)) / 2) < 2 * TOL / 1e-3
    assert len(trial.tried) - 1 <= 6


def test_a_node_that_touches_first_is_landed_on_instead():
    """Node b touches at f = 0.2, before node a (the deepest at the whole step, touching at
    0.5): the search switches to b and lands with b in contact and a still open."""
    a, b = ("top", 1), ("top", 2)
    trial = _Trial({a: lambda f: 1e-3 * (0.5 - f), b: lambda f: 1e-4 * (0.2 - f)})
    refused = trial(1.0)
    assert deepest_entry(refused).key == a
    f, res = locate_contact(trial, trial.gap, trial.gap0, TOL, refused)
    assert res is not None and b in res.penetration and a not in res.penetration
    assert abs(f - 0.2) < 2 * TOL / 1e-4


def test_a_step_that_does_not_converge_at_the_estimated_touch_is_retried_at_half_of_it():
    """Newton fails beyond f = 0.1 and the touch is at 0.5: the first estimate (0.5) fails, so
    nothing is landed and the stepper is given half of that fraction, as for a divergence."""
    node = ("lateral", 3)
    trial = _Trial({node: lambda f: 1e-3 * (0.5 - f)}, converges_below=0.1)
    refused = _Result({node: -5e-4}, True)
    f, res = locate_contact(trial, trial.gap, trial.gap0, TOL, refused)
    assert res is None and len(trial.tried) == 1
    assert f == pytest.approx(0.5 * trial.tried[0])


def test_when_no_trial_lands_the_longest_one_short_of_the_touch_is_committed():
    """One trial allowed and a gap that closes late, g = 1e-3 (1 - (f / 0.9)^3), touching at
    f = 0.9: the secant estimate (0.729) falls short, and that converged trial is what the
    stepper commits (no node in contact)."""
    node = ("top", 4)
    trial = _Trial({node: lambda f: 1e-3 * (1 - (f / 0.9) ** 3)})
    refused = trial(1.0)
    f, res = locate_contact(trial, trial.gap, trial.gap0, TOL, refused, max_tries=1)
    assert res is not None and res.converged and node not in res.penetration
    assert f == trial.tried[-1] < 0.9
