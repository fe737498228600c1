"""ContactWall: a rigid obstacle with one degree of freedom, its position.

Contact is enforced exactly: an active surface node is held on the wall (a Dirichlet condition
on its normal displacement), so contact size and pressure carry no penalty overclosure.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from powdercompact.registry import Registry


class ContactWall(ABC):
    """A rigid, frictionless, cohesionless wall acting on candidate surface nodes.

    Subclasses say which displacement component is constrained and how the gap is measured.
    """

    name: ClassVar[str]

    def __init__(self, label: str, candidates: np.ndarray, position: float):
        self.label = label
        self.candidates = np.asarray(candidates, dtype=np.int64)
        self.position = float(position)

    @property
    @abstractmethod
    def component(self) -> int:
        """Displacement component normal to the wall (0 = r/x, 1 = z/y)."""

    @abstractmethod
    def gap(self, x: np.ndarray) -> np.ndarray:
        """Signed gap (>= 0 open) of the candidates' current positions x (n_cand, 2)."""

    @abstractmethod
    def held_displacement(self, X: np.ndarray) -> np.ndarray:
        """Normal displacement that puts reference points X (n, 2) on the wall."""

    def dofs(self, nodes: np.ndarray) -> np.ndarray:
        return 2 * np.asarray(nodes, dtype=np.int64) + self.component

    def normal_forces(self, f_int: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """Force each node pushes onto the wall (> 0 compressive), from the internal forces."""
        return -self.outward * f_int[self.dofs(nodes)]

    outward: ClassVar[float] = 1.0


class FlatWall(ContactWall):
    """Flat wall x_n = position, normal along r (``normal='r'``) or z; the body lies below it."""

    name = "flat"

    def __init__(self, label, candidates, position, normal="z"):
        if normal not in ("r", "z"):
            raise ValueError(f"wall {label!r}: normal must be 'r' or 'z', got {normal!r}")
        super().__init__(label, candidates, position)
        self.normal = normal

    @property
    def component(self) -> int:
        return 0 if self.normal == "r" else 1

    def gap(self, x):
        return self.position - x[:, self.component]

    def held_displacement(self, X):
        return self.position - X[:, self.component]


WALLS = Registry("powdercompact.walls", ContactWall)
WALLS.register(FlatWall)
