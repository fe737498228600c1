"""Stop rules: a target strain, density or load, or a user callback on the unit-cell measures.

A rule with a target is met when the measure lies on it to within the landing tolerance
(:mod:`powdercompact.solver.landing`): the driver locates the fraction of the step at which the
target is reached, so a stage ends on its target rather than at the first increment past it. A
stage that cannot reach its target (the strain limit, or the pores closed before it) fails with
:class:`TargetNotReached`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from powdercompact.cells.measures_2d import FULL_DENSITY
from powdercompact.errors import PowderCompactError
from powdercompact.solver.landing import Target

T_MAX = 3.0  # the longest strain-driven stage, in units of the control (a path length in strain)
# to_delta_R0 = delta/R0 = 1 - H/R0 (the top wall's approach, docs/scene.md) stops on Ez
DELTA_KEY = "to_delta_R0"
DELTA_MAX = 0.95  # to_delta_R0 < 0.95: Ez = ln(0.05) = -3.0, the strain limit T_MAX


def ez_of_delta(delta_R0: float) -> float:
    """The strain Ez = ln(H/R0) = ln(1 - delta/R0) at the top wall's approach delta/R0."""
    return math.log1p(-delta_R0)


def delta_of_ez(Ez: float) -> float:
    """The top wall's approach delta/R0 = 1 - H/R0 = 1 - e^Ez at the strain Ez."""
    return -math.expm1(Ez)


class TargetNotReached(PowderCompactError):
    """A stage ended (strain limit, closed pores) short of its stop target."""


@dataclass
class StopRule:
    """Stop when ``quantity`` (a measures key) reaches ``target``, or when callback(m) is True.

    t_end(path, start) gives the control value at which the target is met exactly when that
    follows from the path alone (strain and, for two driven walls, density targets); else T_MAX.
    """

    quantity: str | None = None
    target: float | None = None
    callback: Callable[[dict], bool] | None = None
    given: tuple[str, float] | None = None  # the scene's key and value where not to_<quantity>

    @property
    def landing(self) -> Target | None:
        """The target the driver lands on (None for a callback-only rule)."""
        return Target.of(self.quantity, self.target) if self.quantity is not None else None

    def reached(self, m: dict) -> bool:
        if self.callback is not None and self.callback(m):
            return True
        return self.quantity is not None and self.landing.met(m)

    def t_end(self, path, start, t_max=None, start_density=None, section="axisymmetric"):
        """Control length to the target from start = (Er, Ez) (and the density there): the
        path's own length when it has one, else what the path alone fixes (its ``length_to``),
        else ``t_max``."""
        t_max = T_MAX if t_max is None else t_max
        own = path.length()
        if own is not None:
            return own
        if self.quantity is None:
            return t_max
        if start_density is not None and not math.isfinite(start_density):
            start_density = None  # not reported: no length follows from it
        length = path.length_to(self.quantity, self.target, start, start_density, section)
        return t_max if length is None else length

    def short_of_target(self, m: dict, initial_density: float) -> str | None:
        """Why a stage must end before its target at measures ``m`` (None: it may go on).

        The pores count as closed at FULL_DENSITY; a particle that fills its cell from the
        start (a rectangle) has no pore to close; where the density is not reported (nan: the
        walls do not close the cell, measures_2d.bounded_volume) no verdict rests on it.
        """
        if self.quantity in (None, "density") or self.reached(m):
            return None
        density = float(m["density"])
        if not (math.isfinite(density) and math.isfinite(initial_density)):
            return None
        if initial_density < FULL_DENSITY <= density:
            return f"the pores closed (density {float(m['density']):.6g} >= {FULL_DENSITY:g})"
        return None

    def failure(self, m: dict, why: str) -> TargetNotReached:
        """The error of a stage that ended at ``m`` for reason ``why`` short of its target."""
        got = ", ".join(f"{k} = {float(m[k]):.6g}" for k in ("Ez", "Er", "density", "Sz_sy")
                        if k in m and k != self.quantity)
        if self.given is not None and self.given[0] == DELTA_KEY:
            return TargetNotReached(
                f"target {DELTA_KEY} = {self.given[1]:g} not reached: {why}; the stage reached "
                f"delta_R0 = {delta_of_ez(float(m['Ez'])):.6g} ({got})")
        shown = -self.target if self.quantity == "Sz_sy" else self.target
        return TargetNotReached(
            f"target to_{self.quantity} = {shown:g} not reached: {why}; the stage reached "
            f"{self.quantity} = {_shown(self.quantity, m)} ({got})")


def _shown(quantity, m):
    value = float(m[quantity])
    return f"{-value:.6g}" if quantity == "Sz_sy" else f"{value:.6g}"


def stop_rule(to_Ez=None, to_Er=None, to_density=None, to_Sz_sy=None, callback=None,
              to_delta_R0=None):
    """Build a StopRule from one of the scene's stop keys (``to_delta_R0`` lands on Ez, to the
    same 1e-9 as ``to_Ez``)."""
    if to_delta_R0 is not None:
        return StopRule("Ez", ez_of_delta(float(to_delta_R0)), callback,
                        given=(DELTA_KEY, float(to_delta_R0)))
    for key, q in (("to_Ez", "Ez"), ("to_Er", "Er"), ("to_density", "density"),
                   ("to_Sz_sy", "Sz_sy")):
        value = locals()[key]
        if value is not None:
            target = -value if q == "Sz_sy" else value  # scenes give Sz with compression < 0
            return StopRule(q, float(target), callback)
    return StopRule(callback=callback)
