"""The [walls] table: which unit-cell walls a scene has, and the shape of each.

``[walls] top = true`` (or false) says whether the top wall is there, as the load path implies;
``[walls.top] shape = "sphere"`` puts a registered wall shape (``WALLS``, a plugin's as much as
a built-in) where the unit cell's plane would be, its other keys the ones the shape declares;
``friction`` (any shape: "none", "sticking" or {coulomb = mu}) is the wall's tangential law.
"""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from pydantic import Discriminator, Field, Tag, field_validator

from powdercompact.cells.measures_2d import INWARD
from powdercompact.cells.measures_3d import FROM_PATH
from powdercompact.cells.measures_3d import INWARD as INWARD_3D
from powdercompact.contact import WALLS, ContactWall, Friction
from powdercompact.scene.base import _Table
from powdercompact.scene.plugins import DeclaredTable, declared_keys

SECTION_WORDS = {"axisymmetric": "axisymmetric", "plane_strain": "plane strain", "3d": "3D"}


class WallShape(DeclaredTable):
    """[walls.top] / [walls.lateral]: ``shape`` names a registered wall (default the plane);
    its other keys are the ones that shape declares (a sphere's ``radius``); ``friction``
    belongs to every shape (contact.friction), kept as the scene spells it, None for "none"
    (so that a frictionless scene's run.json is the one it wrote before the key existed)."""

    registry = WALLS
    selector = "shape"
    shape: str = Field("plane", min_length=1, max_length=200)
    friction: Any = None

    @field_validator("friction", mode="before")
    @classmethod
    def _friction(cls, value):
        law = Friction.parse(value)
        return law.to_scene() if law.active else None

    @property
    def law(self) -> Friction:
        """The wall's tangential law."""
        return Friction.parse(self.friction)

    def fixed_keys(self, cls: type) -> list[str]:
        return [self.selector, "friction"]

    @property
    def wall_class(self) -> type[ContactWall]:
        return self.registered_class

    def key_owners(self) -> dict[str, str]:
        """Declared key -> every shape that takes it, with the sections it exists in: a
        sphere's ``radius`` is also a cylinder's, and only one of them fits a given scene."""
        shapes: dict[str, list[str]] = {}
        for name, cls in WALLS.items():
            where = " or ".join(SECTION_WORDS.get(s, s) for s in cls.sections)
            for key in declared_keys(cls):
                shapes.setdefault(key, []).append(f'"{name}" ({where})')
        return {key: "shape = " + " or ".join(found) for key, found in shapes.items()}

    def placed(self, label: str, position: float, solid: bool = False) -> ContactWall:
        """The wall placed as the unit cell places it (ContactWall.facing), on no nodes: how
        the scene checks a shape fits the wall and section before any mesh exists. ``solid``:
        as the 3D cell places it (the top wall normal to z, a lateral one normal to x)."""
        normal = INWARD_3D[FROM_PATH[label][0]] if solid else INWARD[label]
        return self.wall_class.facing(label, np.empty(0, dtype=np.int64), position,
                                      normal, **self.parameters.model_dump())

    def with_friction(self, wall: ContactWall) -> ContactWall:
        """``wall`` with this table's friction (ValueError where its shape cannot take it)."""
        if self.law.active:
            wall.friction = self.law
        return wall


def _which(value: Any) -> str:
    if value is None:
        return "none"
    return "table" if isinstance(value, dict | WallShape) else "bool"


# a wall is true / false, or a table naming its shape; the tags name the branch in errors
WallEntry = Annotated[
    Annotated[None, Tag("none")] | Annotated[bool, Tag("bool")]
    | Annotated[WallShape, Tag("table")],
    Discriminator(_which),
]


class Walls(_Table):
    """`[walls]`: the shapes of the top and lateral walls, plane unless said (docs/scene.md,
    "[walls]")."""

    top: WallEntry = None
    lateral: WallEntry = None

    def shape(self, label: str) -> WallShape | None:
        """The [walls.<label>] table, if the scene gives one."""
        value = getattr(self, label)
        return value if isinstance(value, WallShape) else None
