"""Stage targets no run could reach, found from the unit-cell kinematics alone
(unitcell.density_at: density = (2/3) exp(-(2 Er + Ez)), DESIGN "The unit cell")."""

from __future__ import annotations

import math

from powdercompact.scene.base import INITIAL_DENSITY
from powdercompact.scene.stages import Stage
from powdercompact.unitcell import density_at


class _Path:
    """Where a run stands between stages: Er, Ez when known, and a density it has reached."""

    def __init__(self) -> None:
        self.Er: float | None = 0.0
        self.Ez: float | None = 0.0
        self.density = INITIAL_DENSITY
        self.exact = True  # density is the density, not only a lower bound

    def check(self, n: int, stage: Stage) -> list[str]:
        """Problems with stage ``n``'s target given where it starts; then move to its end."""
        key, target = stage.stop
        where = f"[load.stage {n}] {key}"
        start = {"to_Ez": self.Ez, "to_Er": self.Er, "to_density": self.density}.get(key)
        if key == "to_density" and target <= self.density:
            bound = "" if self.exact else "at least "
            return [f"{where}: must exceed the density where the stage starts "
                    f"({bound}{self.density:.4g}) (got {target!r})"]
        if key in ("to_Ez", "to_Er") and start is not None and target >= start:
            return [f"{where}: must be below the {key[3:]} where the stage starts "
                    f"({start:.4g}) (got {target!r}); compression is negative"]
        if stage.psi is not None:
            return self._along(where, stage, key, target)
        self._free(stage.kind, key, target)
        return []

    def _along(self, where: str, stage: Stage, key: str, target: float) -> list[str]:
        """A fixed strain ratio: (Er, Ez) moves by s (cos psi, sin psi), s >= 0."""
        psi = stage.psi * math.pi
        c, s = (0.0 if abs(x) < 1e-12 else x for x in (math.cos(psi), math.sin(psi)))
        if (key == "to_Ez" and s == 0) or (key == "to_Er" and c == 0):
            held = key[3:]
            return [f"{where}: {held} is held fixed on a {stage.kind} stage with psi_pi = "
                    f"{stage.psi:g}; use another stop key"]
        if key == "to_Sz_sy" or self.Er is None or self.Ez is None:
            self._free(stage.kind, key, target)
            return []
        rate = -(2 * c + s)  # d ln(density) / d(path length), > 0 for pi <= psi <= 3pi/2
        full = math.log(1.0 / self.density) / rate
        length = {"to_Ez": lambda: (target - self.Ez) / s,
                  "to_Er": lambda: (target - self.Er) / c,
                  "to_density": lambda: math.log(target / self.density) / rate}[key]()
        if key != "to_density" and length >= full:
            limit = (self.Ez + full * s) if key == "to_Ez" else (self.Er + full * c)
            return [f"{where}: impossible target {target!r}: this {stage.kind} stage reaches full "
                    f"density (1) at {key[3:]} = {limit:.4g}; the target must be above that"]
        self.Er, self.Ez = self.Er + length * c, self.Ez + length * s
        self.density = density_at(self.Er, self.Ez)
        self.exact = True
        return []

    def _free(self, kind: str, key: str, target: float) -> None:
        """A stage whose end is known only through its target (or not at all)."""
        ends = {"to_Ez": "Ez", "to_Er": "Er"}
        for name in ("Er", "Ez"):
            setattr(self, name, target if ends.get(key) == name else None)
        if key == "to_density":
            self.density = target
        self.exact = key == "to_density"
