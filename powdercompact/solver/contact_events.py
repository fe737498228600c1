"""Landing a step on a contact event: the fraction of the step at which a node touches a wall.

A trial step in which a node entered a wall deeper than pen_tol is refused (docs/theory.md
section 8, "Contact events"). The fraction f of the step at which that node touches is the
root of h(f) = g(f) + pen_tol / 2, g the node's gap at the converged trial state of the step
shortened to f (its depth before it was held, where it entered); it is bracketed by the
committed state (f = 0, g >= 0) and the refused trial (f = 1), and found by the Illinois
variant of regula falsi (Dahlquist & Bjorck 1974, sec. 6.2.3), as targets are
(solver/landing.py). The located trial is committed as it is, so one event costs its refused
step and the trials of the search, not a chain of steps each landing short of the node.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Event:
    """The deepest node that entered a wall in a refused trial: (wall label, node), how deep."""

    key: tuple
    depth: float


def deepest_entry(res) -> Event | None:
    """The node that entered deepest in ``res`` (None when none entered)."""
    if not res.penetration:
        return None
    key, depth = max(res.penetration.items(), key=lambda kv: kv[1])
    return Event(key, float(depth))


def locate_contact(trial, gap, gap0, pen_tol, refused, max_tries=12):
    """(f, result): the fraction of the step that lands on the first node to touch, and the
    converged trial there; (f, None) when no trial landed within ``max_tries`` (f is then the
    largest fraction known to stay short of the touch, or half the smallest refused one).

    trial(f) converges the step shortened to f from the committed state (refusing it, with
    ``retry_factor`` set, when a node entered deeper than pen_tol); gap(res, key) is a node's
    gap at a converged trial state, gap0(key) at the committed one; ``refused`` is the trial
    of the whole step.
    """
    event = deepest_entry(refused)
    lo, hlo, hi, hhi, side = _bracket(event, gap0, pen_tol, 1.0)
    short = None  # (f, result) of the longest converged trial that stays short of the touch
    for _ in range(max_tries):
        f = (lo * hhi - hi * hlo) / (hhi - hlo)
        f = min(max(f, lo + 1e-6 * (hi - lo)), hi - 1e-6 * (hi - lo))
        res = trial(f)
        if res.converged and event.key in res.penetration:
            return f, res
        if res.converged:
            h = gap(res, event.key) + 0.5 * pen_tol
            lo, hlo = f, h
            hhi, side = (hhi / 2, 1) if side == 1 else (hhi, 1)
            short = (f, res)
            continue
        entered = deepest_entry(res)
        if res.retry_factor is None or entered is None:
            hi = f  # no convergence at f: the stepper retries short of it
            break
        if entered.key != event.key:  # another node touches first: bracket its touch instead
            event = entered
            if short is not None and event.key in short[1].penetration:
                return short  # it had already touched, within pen_tol, there
            lo, hlo, hi, hhi, side = _bracket(event, gap0, pen_tol, f)
            if short is not None:
                lo, hlo = short[0], gap(short[1], event.key) + 0.5 * pen_tol
            continue
        hi, hhi = f, -entered.depth + 0.5 * pen_tol
        hlo, side = (hlo / 2, -1) if side == -1 else (hlo, -1)
    if short is not None:
        return short
    return (lo if lo > 0 else 0.5 * hi), None


def _bracket(event, gap0, pen_tol, f_refused):
    """(lo, h(lo), hi, h(hi), side) of the node's touch between the committed state and the
    refused fraction."""
    g0 = max(float(gap0(event.key)), 0.0)
    return 0.0, g0 + 0.5 * pen_tol, f_refused, -event.depth + 0.5 * pen_tol, 0
