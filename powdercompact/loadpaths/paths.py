"""LoadPath classes. A strain-driven path moves its walls along a direction (dEr, dEz) per unit
control t (t is the length of the path in (Er, Ez) space, so the step cap is a strain cap).

Each class declares what a scene's [[load.stage]] of its kind may say: its own keys
(``Parameters``), the walls it drives or holds (``walls``), the stop keys it accepts
(``stop_keys``, with the reason for a refused one in ``stop_reasons``) and, for a fixed strain
ratio, its strain direction ``psi`` (dEz = dEr tan psi; paper, section 4.3). The scene's checks,
the runner and the stop rules read these and nothing else (docs/extending.md, "A load path").
"""

from __future__ import annotations

import math
from abc import ABC
from typing import ClassVar

import numpy as np
from pydantic import Field

from powdercompact.cells.measures_2d import density_rate
from powdercompact.registry import Declares, NoParameters, Parameters, Registry

# The stop keys a scene stage may give (loadpaths.stops.stop_rule turns one into a StopRule);
# to_delta_R0, the top wall's approach 1 - H/R0, is to_Ez = ln(1 - delta/R0) by another name.
STOP_KEYS = ("to_Ez", "to_Er", "to_density", "to_Sz_sy", "to_delta_R0")


class LoadPath(Declares, ABC):
    """A schedule for the walls; subclasses set which walls they drive and their direction."""

    name: ClassVar[str]
    walls: ClassVar[tuple[str, ...]]
    stop_keys: ClassVar[tuple[str, ...]] = ("to_Ez", "to_density", "to_Sz_sy", "to_delta_R0")
    stop_reasons: ClassVar[dict[str, str]] = {}
    force_controlled: ClassVar[bool] = False
    Parameters: ClassVar[type[Parameters]] = NoParameters
    psi_pi: float | None = None  # psi / pi of a fixed strain ratio, None when a wall is free

    @property
    def psi(self) -> float | None:
        """The strain direction psi (radians): (dEr, dEz) along (cos psi, sin psi)."""
        return None if self.psi_pi is None else self.psi_pi * math.pi

    def direction(self) -> tuple[float, float]:
        """(dEr/dt, dEz/dt) of the driven walls (cos psi, sin psi for a fixed ratio)."""
        if self.psi is None:
            raise NotImplementedError(f"{type(self).__name__} gives no direction")
        return tuple(0.0 if abs(x) < 1e-12 else float(x)  # closed die: dEr exactly 0
                     for x in (math.cos(self.psi), math.sin(self.psi)))

    def strains(self, start, t) -> tuple[float, float]:
        """(Er, Ez) at control t from start = (Er0, Ez0)."""
        dEr, dEz = self.direction()
        return start[0] + t * dEr, start[1] + t * dEz

    def positions(self, R0, start, t):
        """Wall positions {label: H or R} at control t from start = (Er0, Ez0)."""
        Er, Ez = self.strains(start, t)
        out = {}
        if "top" in self.walls:
            out["top"] = R0 * np.exp(Ez)
        if "lateral" in self.walls:
            out["lateral"] = R0 * np.exp(Er)
        return out

    def begin(self, start, density: float, section: str) -> None:
        """Told where the stage starts (strains (Er, Ez), density, section) before it runs; a
        path whose schedule depends on it (a turn at a density) plans it here."""

    def breakpoints(self) -> tuple[float, ...]:
        """Control values the stepper lands on (where the path turns); none for a straight one."""
        return ()

    def length(self) -> float | None:
        """The path's own length in t when it ends by itself (None: its stop rule ends it)."""
        return None

    def length_to(self, quantity, target, start, start_density=None,
                  section="axisymmetric") -> float | None:
        """Control length from start = (Er, Ez) to ``quantity`` = ``target`` when the path alone
        fixes it (a strain it drives; the density when it drives both walls, eq. 1), else None."""
        dEr, dEz = self.direction()
        if quantity == "Ez" and dEz != 0:
            return (target - start[1]) / dEz
        if quantity == "Er" and dEr != 0:
            return (target - start[0]) / dEr
        if quantity == "density" and set(self.walls) == {"top", "lateral"} and start_density:
            return math.log(target / start_density) / density_rate(dEr, dEz, section)
        return None

    def holds(self, wall: str) -> bool:
        """Whether the path keeps ``wall`` where it is (closed die's lateral wall)."""
        if wall not in self.walls or self.force_controlled:
            return False
        dEr, dEz = self.direction()
        return (dEr if wall == "lateral" else dEz) == 0

    def describe(self) -> str:
        return self.name


class ProportionalParameters(Parameters):
    psi_pi: float = Field(ge=1, le=1.5, description="psi / pi of dEz = dEr tan psi")


class Proportional(LoadPath):
    """Proportional straining dEz = dEr tan(psi), pi <= psi <= 3 pi / 2 (paper, section 4.3)."""

    name = "proportional"
    walls = ("top", "lateral")
    stop_keys = ("to_Ez", "to_Er", "to_density", "to_Sz_sy", "to_delta_R0")
    Parameters = ProportionalParameters

    def __init__(self, psi: float):
        if not (np.pi - 1e-12 <= psi <= 1.5 * np.pi + 1e-12):
            raise ValueError(f"psi must lie in [pi, 3 pi/2], got {psi / np.pi:.4g} pi")
        self.psi_pi = float(psi) / math.pi

    @classmethod
    def from_parameters(cls, params):
        path = cls(params.psi_pi * math.pi)
        path.psi_pi = float(params.psi_pi)  # exactly the scene's value
        return path

    def describe(self):
        return f"proportional psi = {self.psi_pi:.4g} pi"


class ClosedDie(LoadPath):
    """Closed die compaction, Er = 0 (psi = 3 pi / 2)."""

    name = "closed_die"
    walls = ("top", "lateral")
    stop_reasons = {"to_Er": "Er = 0 on this path"}
    psi_pi = 1.5


class Isostatic(LoadPath):
    """Isostatic straining, Er = Ez (psi = 5 pi / 4)."""

    name = "isostatic"
    walls = ("top", "lateral")
    stop_reasons = {"to_Er": "Er = Ez on this path: use to_Ez"}
    psi_pi = 1.25


class Uniaxial(LoadPath):
    """Uniaxial compression, Sr = 0: no lateral wall, the top wall driven down."""

    name = "uniaxial"
    walls = ("top",)
    stop_reasons = {"to_Er": "R is free on this path (Sr = 0)"}

    def direction(self):
        return 0.0, -1.0


class RadialCompression(LoadPath):
    """Radial compression, Sz = 0: no top wall, the lateral wall driven inwards."""

    name = "radial"
    walls = ("lateral",)
    stop_keys = ("to_Er", "to_density")
    stop_reasons = {"to_Ez": "H is free on this path (Sz = 0)", "to_Sz_sy": "Sz = 0 on this path",
                    "to_delta_R0": "H is free on this path (Sz = 0)"}

    def direction(self):
        return -1.0, 0.0


class Unload(LoadPath):
    """Walls retreat until their loads vanish (force control to zero, solved by displacement)."""

    name = "unload"
    walls = ()
    stop_keys = ()
    force_controlled = True

    def direction(self):
        return 0.0, 0.0


LOADPATHS = Registry("powdercompact.loadpaths", LoadPath, kind="load path")
for _cls in (Proportional, ClosedDie, Isostatic, Uniaxial, RadialCompression, Unload):
    LOADPATHS.register(_cls)
