"""LoadPath classes. A strain-driven path moves its walls along a direction (dEr, dEz) per unit
control t (t is the length of the path in (Er, Ez) space, so the step cap is a strain cap).
"""

from __future__ import annotations

from abc import ABC
from typing import ClassVar

import numpy as np

from powdercompact.registry import Registry


class LoadPath(ABC):
    """A schedule for the walls; subclasses set which walls they drive and their direction."""

    name: ClassVar[str]
    walls: ClassVar[tuple[str, ...]]
    force_controlled: ClassVar[bool] = False

    def direction(self) -> tuple[float, float]:
        """(dEr/dt, dEz/dt) of the driven walls."""
        raise NotImplementedError

    def positions(self, R0, start, t):
        """Wall positions {label: H or R} at control t from start = (Er0, Ez0)."""
        dEr, dEz = self.direction()
        Er, Ez = start[0] + t * dEr, start[1] + t * dEz
        out = {}
        if "top" in self.walls:
            out["top"] = R0 * np.exp(Ez)
        if "lateral" in self.walls:
            out["lateral"] = R0 * np.exp(Er)
        return out

    def describe(self) -> str:
        return self.name


class Proportional(LoadPath):
    """Proportional straining dEz = dEr tan(psi), pi <= psi <= 3 pi / 2 (paper, section 4.3)."""

    name = "proportional"
    walls = ("top", "lateral")

    def __init__(self, psi: float):
        if not (np.pi - 1e-12 <= psi <= 1.5 * np.pi + 1e-12):
            raise ValueError(f"psi must lie in [pi, 3 pi/2], got {psi / np.pi:.4g} pi")
        self.psi = float(psi)

    def direction(self):
        return float(np.cos(self.psi)), float(np.sin(self.psi))

    def describe(self):
        return f"proportional psi = {self.psi / np.pi:.4g} pi"


class ClosedDie(Proportional):
    """Closed die compaction, Er = 0 (psi = 3 pi / 2)."""

    name = "closed_die"

    def __init__(self):
        super().__init__(1.5 * np.pi)

    def direction(self):
        return 0.0, -1.0


class Isostatic(Proportional):
    """Isostatic straining, Er = Ez (psi = 5 pi / 4)."""

    name = "isostatic"

    def __init__(self):
        super().__init__(1.25 * np.pi)


class Uniaxial(LoadPath):
    """Uniaxial compression, Sr = 0: no lateral wall, the top wall driven down."""

    name = "uniaxial"
    walls = ("top",)

    def direction(self):
        return 0.0, -1.0


class RadialCompression(LoadPath):
    """Radial compression, Sz = 0: no top wall, the lateral wall driven inwards."""

    name = "radial"
    walls = ("lateral",)

    def direction(self):
        return -1.0, 0.0


class Unload(LoadPath):
    """Walls retreat until their loads vanish (force control to zero, solved by displacement)."""

    name = "unload"
    walls = ()
    force_controlled = True


LOADPATHS = Registry("powdercompact.loadpaths", LoadPath)
for _cls in (Proportional, ClosedDie, Isostatic, Uniaxial, RadialCompression, Unload):
    LOADPATHS.register(_cls)
