"""Cyclic closed-die compaction: to high_density, then ``loops`` unload-reload loops in which
the top wall retreats to the height of low_density and comes back to high_density.

A registered load path declares what its [[load.stage]] may say: its own keys
(``Parameters``), the walls it drives (``walls``), the stop keys it accepts (none here: the
path ends by itself after its last reload) and its strain direction (Er = 0 throughout, the
closed die's psi = 3 pi / 2). Along a closed die ln(density) changes by -dEz (eq. 1 with
Er fixed), so the control t, the path length in strain, is also the change in ln(density).
The turning points are breakpoints: the stepper lands on each, so every loop reaches both
densities exactly.
"""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from powdercompact.cells.measures_2d import FULL_DENSITY, density_rate
from powdercompact.loadpaths import LoadPath
from powdercompact.loadpaths.stops import TargetNotReached
from powdercompact.registry import Parameters


class CyclicParameters(Parameters):
    """The densities the loops run between and their number."""

    low_density: float = Field(gt=0, lt=1, description="density the wall retreats to")
    high_density: float = Field(gt=0, lt=FULL_DENSITY, description="density of each reload")
    loops: int = Field(ge=1, le=100, description="unload-reload loops after the first loading")

    @model_validator(mode="after")
    def _ordered(self) -> CyclicParameters:
        if self.low_density >= self.high_density:
            raise ValueError(f"low_density: must be below high_density (got "
                             f"{self.low_density!r} >= {self.high_density!r})")
        return self


class CyclicClosedDie(LoadPath):
    """Closed die (Er = 0) to high_density, then loops between low_density and high_density."""

    name = "cyclic_closed_die"
    walls = ("top", "lateral")
    stop_keys = ()
    Parameters = CyclicParameters
    psi_pi = None  # Ez reverses: no fixed strain ratio for the scene's target checks

    def __init__(self, low_density, high_density, loops):
        self.low, self.high, self.loops = float(low_density), float(high_density), int(loops)
        self.first = self.swing = None  # path lengths, known once the start is (begin)

    def direction(self):
        return 0.0, -1.0  # the first loading; each loop reverses it and back

    def begin(self, start, density, section):
        if density > self.high:
            raise TargetNotReached(f"cyclic_closed_die: the stage starts at density "
                                   f"{density:.6g}, above high_density = {self.high:g}")
        rate = density_rate(*self.direction(), section)  # d ln(density) / dt, 1 in a closed die
        self.first = math.log(self.high / density) / rate
        self.swing = math.log(self.high / self.low) / rate

    def descent(self, t):
        """How far the top wall has come down (-dEz) at control t."""
        if t <= self.first:
            return t
        leg, into = divmod(t - self.first, self.swing)
        return self.first - into if int(leg) % 2 == 0 else self.first - self.swing + into

    def strains(self, start, t):
        return start[0], start[1] - self.descent(t)

    def breakpoints(self):
        return tuple(self.first + k * self.swing for k in range(2 * self.loops))

    def length(self):
        return None if self.first is None else self.first + 2 * self.loops * self.swing

    def describe(self):
        return (f"cyclic closed die: {self.loops} loop(s) between density {self.low:g} and "
                f"{self.high:g}")
