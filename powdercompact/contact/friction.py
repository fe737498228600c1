"""The tangential law of a wall: none (the paper's frictionless contact), sticking, or Coulomb.

A wall's ``friction`` (every ContactWall has one, a plugin's as much as a built-in) says what
holds a node's tangential motion while the wall holds its normal one (docs/theory.md section
8, "Friction at the walls"): "none" leaves it free; "sticking" holds the node where it
touched; Coulomb with coefficient mu holds it while |t_T| <= mu t_N and lets it slip with the
tangential force mu t_N against the slip otherwise, the stick or slip of every held node decided
inside the Newton iteration (solver.friction; solver.friction_3d on the 3D cell's planes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

KINDS = ("none", "sticking", "coulomb")
MU_MAX = 1e6  # a larger coefficient is sticking: say so (the slip force would never be reached)
ALLOWED = '"none", "sticking" or {coulomb = mu} with 0 <= mu <= 1e6'


@dataclass(frozen=True)
class Friction:
    """The tangential law: ``kind`` one of KINDS, ``mu`` the Coulomb coefficient (0 otherwise)."""

    kind: str = "none"
    mu: float = 0.0

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"unknown friction {self.kind!r}; allowed: {ALLOWED}")
        if self.kind == "coulomb" and not (isinstance(self.mu, int | float)
                                           and math.isfinite(self.mu)
                                           and 0.0 <= self.mu <= MU_MAX):
            raise ValueError(f"coulomb = {self.mu!r}: the coefficient mu must be a number with "
                             "0 <= mu <= 1e6")

    @property
    def active(self) -> bool:
        """Whether the wall acts tangentially at all ("none": the frictionless path, unchanged)."""
        return self.kind != "none"

    @property
    def sticking(self) -> bool:
        return self.kind == "sticking"

    @classmethod
    def parse(cls, value) -> Friction:
        """A scene's ``friction = "none" | "sticking" | {coulomb = mu}``; ValueError saying what
        is wrong and what is allowed."""
        if isinstance(value, Friction):
            return value
        if value is None:
            return NONE
        if isinstance(value, str):
            if value == "coulomb":
                raise ValueError('"coulomb" needs its coefficient: write {coulomb = mu}; '
                                 f"allowed: {ALLOWED}")
            if value not in ("none", "sticking"):
                raise ValueError(f"unknown {value!r}; allowed: {ALLOWED}")
            return cls(value)
        if isinstance(value, dict):
            keys = sorted(value)
            if keys != ["coulomb"]:
                raise ValueError(f"a friction table takes the one key coulomb (got "
                                 f"{', '.join(map(str, keys)) or 'none'}); allowed: {ALLOWED}")
            mu = value["coulomb"]
            if isinstance(mu, bool) or not isinstance(mu, int | float):
                raise ValueError(f"coulomb must be a number (the coefficient mu), got {mu!r}; "
                                 f"allowed: {ALLOWED}")
            return cls("coulomb", float(mu))
        raise ValueError(f"must be a string or a table (got {value!r}); allowed: {ALLOWED}")

    def to_scene(self):
        """The scene's spelling of this law (parse(to_scene()) == self)."""
        return {"coulomb": self.mu} if self.kind == "coulomb" else self.kind

    def describe(self) -> str:
        return f"Coulomb mu = {self.mu:g}" if self.kind == "coulomb" else self.kind


NONE = Friction()
