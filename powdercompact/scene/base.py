"""What every scene table shares: the strict pydantic base and the initial density."""

from __future__ import annotations

from pydantic import BaseModel

from powdercompact.registry import Parameters

INITIAL_DENSITY = 2.0 / 3.0


class _Table(Parameters):
    """Base of every scene table: unknown keys refused, no type coercion, finite numbers (the
    rules of every declared parameter set)."""


def _given(model: BaseModel, key: str) -> bool:
    return key in model.model_fields_set

