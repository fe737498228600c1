"""Ranges of validity: interval bounds, their printing, and OutOfValidityError."""

from __future__ import annotations

from typing import Any


def _interval(bounds: tuple) -> tuple[Any, Any, str]:
    """(low, high) or (low, high, closure) with closure one of '[]', '[)', '(]', '()'."""
    low, high, *rest = bounds
    closure = rest[0] if rest else "[]"
    if closure not in ("[]", "[)", "(]", "()"):
        raise ValueError(f"interval closure {closure!r} is not one of [] [) (] ()")
    return low, high, closure


def format_interval(bounds: tuple) -> str:
    """``(0.0, 1.0, "(]")`` -> ``"(0, 1]"``; a bound naming a parameter is printed as its name."""
    low, high, closure = _interval(bounds)
    low, high = (b if isinstance(b, str) else f"{b:g}" for b in (low, high))
    return f"{closure[0]}{low}, {high}{closure[1]}"


class OutOfValidityError(ValueError):
    """A value lies outside a model's declared range of validity (pass extrapolate=True)."""

    def __init__(self, model: str, variable: str, value: float, interval: str):
        self.model, self.variable, self.value, self.interval = model, variable, value, interval
        super().__init__(
            f"model {model!r}: {variable} = {value:g} is outside its range of validity "
            f"{variable} in {interval}; pass extrapolate=True to evaluate it anyway"
        )
