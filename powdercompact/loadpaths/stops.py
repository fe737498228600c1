"""Stop rules: a target strain, density or load, or a user callback on the unit-cell measures."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from powdercompact.unitcell import density_at


@dataclass
class StopRule:
    """Stop when ``quantity`` (a measures key) reaches ``target``, or when callback(m) is True.

    t_end(path, start) gives the control value at which the target is met exactly when that
    follows from the path alone (strain and, for two driven walls, density targets).
    """

    quantity: str | None = None
    target: float | None = None
    callback: Callable[[dict], bool] | None = None

    def reached(self, m: dict) -> bool:
        if self.callback is not None and self.callback(m):
            return True
        if self.quantity is None:
            return False
        value = m[self.quantity]
        # Compaction drives Ez, Er down and density, Sz up: the target is crossed from one side.
        if self.quantity in ("Ez", "Er"):
            return value <= self.target + 1e-12
        return value >= self.target - 1e-12

    def t_end(self, path, start, t_max=3.0):
        dEr, dEz = path.direction()
        if self.quantity == "Ez" and dEz != 0:
            return (self.target - start[1]) / dEz
        if self.quantity == "Er" and dEr != 0:
            return (self.target - start[0]) / dEr
        if self.quantity == "density" and set(path.walls) == {"top", "lateral"}:
            # ln(density) falls by (2 dEr + dEz) per unit t along the path
            return np.log(self.target / density_at(*start)) / -(2 * dEr + dEz)
        return t_max


def stop_rule(to_Ez=None, to_Er=None, to_density=None, to_Sz_sy=None, callback=None):
    """Build a StopRule from one of the scene's stop keys."""
    for key, q in (("to_Ez", "Ez"), ("to_Er", "Er"), ("to_density", "density"),
                   ("to_Sz_sy", "Sz_sy")):
        value = locals()[key]
        if value is not None:
            target = -value if q == "Sz_sy" else value  # scenes give Sz with compression < 0
            return StopRule(q, float(target), callback)
    return StopRule(callback=callback)
