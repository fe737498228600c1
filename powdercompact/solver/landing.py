"""Event location on a monitored quantity: land an increment on a target value.

A stop rule (``to_Sz_sy = -1``) or a requested VTK frame (``vtk_at_Ez = [-0.005]``) names a
value of one unit-cell measure. A step that carries the measure past such a value beyond the
target's tolerance is not committed: the fraction f of the step at which the measure meets the
target is located by the Illinois variant of regula falsi (Dahlquist & Bjorck 1974, sec. 6.2.3)
on the converged trial states from the committed one, as contact events are located on a
node's gap. The stepper then retries the shortened step, which :class:`Lander` answers from
its cache, so the increment it commits lies on the target to within ``Target.tol``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# |measure - target| at which a target counts as met: strains and density are exact functions
# of the wall positions and nodal coordinates (round-off ~1e-15), a stress is known to about the
# Newton tolerance (1e-8 relative) of the wall reactions.
EXACT_TOL = 1e-9
STRESS_RTOL = 1e-6
STRESS_KEYS = ("Sz_sy", "Sr_sy", "Sm_sy", "S_sy", "pz_sy", "pr_sy")


def tolerance(quantity: str, value: float) -> float:
    """The landing tolerance of a target, in the units of the measure."""
    return STRESS_RTOL * max(abs(value), 1.0) if quantity in STRESS_KEYS else EXACT_TOL


@dataclass(frozen=True)
class Target:
    """A value of measure ``quantity`` approached from one side: ``rising`` quantities (density,
    compressive stress) grow during compaction, the others (Ez, Er) fall."""

    quantity: str
    value: float
    rising: bool
    tol: float

    @classmethod
    def of(cls, quantity: str, value: float) -> Target:
        return cls(quantity, float(value), quantity not in ("Ez", "Er"),
                   tolerance(quantity, float(value)))

    def gap(self, m: dict) -> float:
        """How far the measures ``m`` are from the target: > 0 before it, < 0 past it."""
        d = self.value - float(m[self.quantity])
        return d if self.rising else -d

    def met(self, m: dict) -> bool:
        return self.gap(m) <= self.tol

    def describe(self) -> str:
        return f"{self.quantity} = {self.value:.6g}"


class Lander:
    """Shorten an increment that passes a target so that it ends on it (module docstring).

    ``trial(t, dt)`` converges the cell from the committed state at control t to t + dt and
    returns the NewtonResult with its trial measures as ``result.measures`` (None when it did
    not converge). ``attempts`` counts the trial solves made to locate targets.
    """

    def __init__(self, trial, max_tries: int = 40):
        self.trial = trial
        self.max_tries = max_tries
        self.cache = None  # (t, dt, result) of the located increment
        self.attempts = 0

    def attempt(self, t, dt, targets, m0):
        """The trial increment (t, dt), shortened onto the nearest target it passes."""
        if self.cache is not None:
            ct, cdt, res = self.cache
            self.cache = None
            if ct == t and math.isclose(cdt, dt, rel_tol=1e-9, abs_tol=1e-15):
                return res
        res = self.trial(t, dt)
        m1 = res.measures
        if not res.converged or m1 is None:
            return res
        crossed = [(g0 / (g0 - g1), tg, g0, g1) for tg in targets
                   if (g0 := tg.gap(m0)) > tg.tol and (g1 := tg.gap(m1)) < -tg.tol]
        if not crossed:
            return res
        _, target, g0, g1 = min(crossed, key=lambda c: c[0])
        return self._locate(t, dt, target, g0, g1, res)

    def _locate(self, t, dt, target, g0, g1, res):
        """Illinois iteration on f in (0, 1) for target.gap = 0; bracket [lo, hi], g(lo) > 0."""
        lo, hi, glo, ghi, side = 0.0, 1.0, g0, g1, 0
        for _ in range(self.max_tries):
            f = (lo * ghi - hi * glo) / (ghi - glo)
            f = min(max(f, lo + 1e-6 * (hi - lo)), hi - 1e-6 * (hi - lo))
            self.attempts += 1
            trial = self.trial(t, f * dt)
            m = trial.measures
            if not trial.converged or m is None:
                # A contact event or a divergence inside the step: retry short of it first.
                retry = trial.retry_factor or 0.5
                res.converged, res.retry_factor = False, f * retry
                res.message = f"locating {target.describe()}: {trial.message}"
                return res
            g = target.gap(m)
            if abs(g) <= target.tol:
                self.cache = (t, f * dt, trial)
                res.converged, res.retry_factor = False, f
                res.message = f"landing on {target.describe()} at {f:.4g} of the step"
                return res
            if g > 0:
                lo, glo = f, g
                ghi, side = (ghi / 2, 1) if side == 1 else (ghi, 1)
            else:
                hi, ghi = f, g
                glo, side = (glo / 2, -1) if side == -1 else (glo, -1)
        res.converged, res.retry_factor = False, lo if lo > 0 else 0.5
        res.message = f"could not land on {target.describe()} in {self.max_tries} trials"
        return res
