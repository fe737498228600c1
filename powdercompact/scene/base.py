"""What every scene table shares: the strict pydantic base and the initial density."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

INITIAL_DENSITY = 2.0 / 3.0


class _Table(BaseModel):
    """Base of every scene table: unknown keys refused, no type coercion, finite numbers."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


def _given(model: BaseModel, key: str) -> bool:
    return key in model.model_fields_set

