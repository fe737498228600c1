"""The [material], [kinematics] and [walls] tables."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from powdercompact.scene.base import _Table


def _material_names() -> tuple[str, ...]:
    """Names in the material registry, or the built-ins while the registry is not there."""
    try:
        from powdercompact.materials import MATERIALS

        names = tuple(MATERIALS.names())
    except (ImportError, AttributeError):
        names = ()
    return names or ("elastic", "j2")


class MaterialSpec(_Table):
    model: str = "j2"
    E: float = Field(1000.0, gt=0)
    nu: float = Field(0.3, gt=-1, lt=0.5)
    sigma_y: float = Field(1.0, gt=0)
    hardening: float = Field(0.0, ge=0)

    @field_validator("model")
    @classmethod
    def _known(cls, name: str) -> str:
        names = _material_names()
        if name not in names:
            raise ValueError(f"unknown {name!r}; allowed: {', '.join(names)}")
        return name

    @model_validator(mode="after")
    def _no_idle_keys(self) -> MaterialSpec:
        if self.model == "elastic" and self.hardening > 0:
            raise ValueError('hardening: an "elastic" material does not yield')
        return self


class Kinematics(_Table):
    strain: Literal["finite", "small"] = "finite"


class Walls(_Table):
    top: bool | None = None
    lateral: bool | None = None

