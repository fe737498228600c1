"""Closed-form comparator models: the base class every model subclasses, and its registry.

A comparator is a published closed-form prediction that the finite-element results are laid
beside (Ogbonna and Fleck 1995, eqs. 8-16). A new model is one subclass in one file: class
metadata plus one small method per predicted quantity, marked with ``@quantity("name")``.

Quantity names read ``OUT(X)`` or ``OUT(X; V1, V2)``: ``OUT`` is what is returned, ``X`` the
variable that ``x`` holds, and ``V1, V2`` further state variables the caller must pass by
keyword (model parameters with defaults, such as ``density_0``, are never part of the name).
All variables are dimensionless and named as in history.csv (docs/scene.md): lengths over R0,
stresses over sigma_y (``_sy``), areas over R0^2 (``_R02``) or A0 = 4 pi R0^2 (``As``), forces
over E R0^2 (``_ER02``), pressures over E (``_E``). The documented vocabulary is ``QUANTITIES``;
a plugin may add names that follow the same grammar.

Sign convention: stresses in the yield-surface quantities are signed, compression negative,
as in the history and the paper's figures (Sm_sy <= 0 on a compressive branch; S = Sz - Sr).
Scalar pressures that are only ever compressive (``Py_sy``, Hertz's load ``P_ER02``) are
positive magnitudes: the hydrostatic yield point is (Sm_sy, S_sy) = (-Py_sy, 0).

Pointwise quantities return an array of ``x``'s shape. Curve quantities (``yield_surface``...)
return a tuple of two arrays, each of shape ``x.shape + (n,)``, one curve per value of ``x``.
"""

from __future__ import annotations

import inspect
import math
from abc import ABC
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from powdercompact.comparators.quantities import QUANTITIES as QUANTITIES
from powdercompact.comparators.quantities import parse_quantity
from powdercompact.comparators.quantities import quantity as quantity
from powdercompact.comparators.validity import OutOfValidityError, _interval, format_interval
from powdercompact.registry import Registry


@dataclass(frozen=True)
class _Hook:
    method: str
    variable: str
    required: tuple[str, ...]
    curve: tuple[str, str] | None


class ComparatorModel(ABC):
    """A closed-form model predicting named quantities inside a declared range of validity.

    Class metadata (checked when a concrete subclass is defined, so that a plugin with
    incomplete metadata fails at import and the registry skips it with a warning):

    - ``name``: registry key; ``title``: one line saying what the model is.
    - ``reference``: (authors, journal with volume and first page, year).
    - ``doi``: the reference's DOI, or ``"n/a"`` when it has none (or none we could verify).
    - ``validity``: variable -> (low, high[, closure]). Every variable is dimensionless (see
      the module docstring for the normalisations); intervals are closed unless ``closure``
      says otherwise ('(]' excludes low); a bound may be the name of a parameter, as in
      ``("density_0", 0.9)`` for eq. 9's density_0 <= density <= 0.9.
    - ``parameters``: model parameter -> default (e.g. density_0 = 0.64).
    - ``predicts``: tuple of quantity names, collected from the ``@quantity`` hooks.
    """

    name: ClassVar[str]
    title: ClassVar[str]
    reference: ClassVar[tuple[str, str, int]]
    doi: ClassVar[str]
    validity: ClassVar[dict[str, tuple]] = {}
    parameters: ClassVar[dict[str, float]] = {}
    predicts: ClassVar[tuple[str, ...]] = ()
    _hooks: ClassVar[dict[str, _Hook]] = {}

    def __init_subclass__(cls, abstract: bool = False, **kwargs: Any):
        super().__init_subclass__(**kwargs)
        cls._hooks = {}
        for attr in dir(cls):
            mark = getattr(getattr(cls, attr, None), "_pc_quantity", None)
            if mark is not None:
                _, variable, required = parse_quantity(mark[0])
                cls._hooks[mark[0]] = _Hook(attr, variable, required, mark[1])
        cls.predicts = tuple(sorted(cls._hooks))
        if not abstract:
            cls._check_metadata()

    @classmethod
    def _check_metadata(cls) -> None:
        problems = [a for a in ("name", "title", "doi") if not isinstance(
            getattr(cls, a, None), str) or not getattr(cls, a)]
        ref = getattr(cls, "reference", None)
        if not (isinstance(ref, tuple) and len(ref) == 3 and isinstance(ref[2], int)):
            problems.append("reference (authors, journal, year)")
        if not cls.predicts:
            problems.append("predicts (no @quantity hook)")
        for bounds in cls.validity.values():
            _interval(bounds)
        if problems:
            raise TypeError(f"comparator model {cls.__qualname__} lacks: {', '.join(problems)}")

    # -- evaluation -------------------------------------------------------------------------

    def predict(self, quantity: str, x, *, extrapolate: bool = False, **params):
        """Evaluate ``quantity`` at ``x`` (see the module docstring for names and shapes).

        Raises OutOfValidityError, naming the variable, the value and the allowed range,
        when ``x``, a state variable or a parameter is outside ``validity`` and
        ``extrapolate`` is False; KeyError for a quantity the model does not predict;
        TypeError for a missing state variable or an unknown parameter.
        """
        hook = self._hook(quantity)
        x = np.asarray(x, dtype=float)
        values = self._arguments(quantity, params)
        if not extrapolate:
            self.check_validity({hook.variable: x, **values})
        method = getattr(self, hook.method)
        accepted = inspect.signature(method).parameters
        if not any(p.kind is p.VAR_KEYWORD for p in accepted.values()):
            values = {k: v for k, v in values.items() if k in accepted}
        return method(x, **values)

    def is_curve(self, quantity: str) -> bool:
        return self._hook(quantity).curve is not None

    def axes(self, quantity: str) -> tuple[str, str]:
        """Names of the plotted axes: (X, OUT) for pointwise quantities, the curve's pair else."""
        hook = self._hook(quantity)
        return hook.curve or (hook.variable, parse_quantity(quantity)[0])

    def accepts(self, quantity: str) -> set[str]:
        """Keyword names ``predict`` takes for ``quantity``: state variables and parameters."""
        hook = self._hook(quantity)
        sig = inspect.signature(getattr(self, hook.method)).parameters
        named = {k for k, p in sig.items() if p.kind is p.KEYWORD_ONLY}
        return named | set(hook.required) | set(self.parameters)

    def in_validity(self, quantity: str, x, **params) -> np.ndarray:
        """Boolean mask of ``x``'s shape: True where ``predict`` would not raise."""
        hook = self._hook(quantity)
        x = np.asarray(x, dtype=float)
        values = {hook.variable: x, **self._arguments(quantity, params)}
        mask = np.ones(x.shape, dtype=bool)
        for variable in self.validity:
            if variable in values:
                mask &= np.broadcast_to(self._inside(variable, values), x.shape)
        return mask

    def check_validity(self, values: dict[str, Any]) -> None:
        """Raise OutOfValidityError for the first variable with a value outside its range.

        Model parameters are checked first: a bound like ("density_0", 0.9) means nothing
        until density_0 itself is valid.
        """
        order = sorted(self.validity, key=lambda v: v not in self.parameters)
        for variable in order:
            bounds = self.validity[variable]
            if variable not in values:
                continue
            bad = ~self._inside(variable, values)
            if bad.any():
                value = np.broadcast_to(np.asarray(values[variable], float), bad.shape)[bad]
                interval = format_interval(bounds)
                low, high, closure = self._bounds(variable, values)
                if any(isinstance(b, str) for b in bounds[:2]) and low.size == high.size == 1:
                    interval += f" = {closure[0]}{float(low):g}, {float(high):g}{closure[1]}"
                raise OutOfValidityError(self.name, variable, float(value.flat[0]), interval)

    def sample(self, quantity: str) -> tuple[float, dict[str, float]]:
        """A point inside validity, (x, keywords), for contract tests and examples.

        The midpoint of each bounded variable's range (0 for an unbounded one); override for
        quantities whose useful range depends on other variables.
        """
        hook = self._hook(quantity)
        values: dict[str, float] = dict(self.parameters)
        for variable in (*hook.required, hook.variable):
            values[variable] = self._midpoint(variable, values)
        x = values.pop(hook.variable)
        return x, {k: v for k, v in values.items() if k in hook.required}

    # -- helpers ----------------------------------------------------------------------------

    def _hook(self, quantity: str) -> _Hook:
        try:
            return self._hooks[quantity]
        except KeyError:
            raise KeyError(f"model {self.name!r} does not predict {quantity!r}; "
                           f"it predicts: {', '.join(self.predicts)}") from None

    def _arguments(self, quantity: str, params: dict[str, Any]) -> dict[str, Any]:
        hook = self._hook(quantity)
        method = inspect.signature(getattr(self, hook.method)).parameters
        defaults = {k: p.default for k, p in method.items()
                    if p.kind is p.KEYWORD_ONLY and p.default is not p.empty}
        allowed = self.accepts(quantity)
        unknown = sorted(set(params) - allowed)
        if unknown:
            raise TypeError(f"model {self.name!r}, {quantity}: unknown keyword(s) {unknown}; "
                            f"allowed: {sorted(allowed)}")
        values = {**self.parameters, **defaults, **params}
        required = set(hook.required) | {k for k, p in method.items()
                                         if p.kind is p.KEYWORD_ONLY and p.default is p.empty}
        missing = sorted(required - set(values))
        if missing:
            raise TypeError(f"model {self.name!r}, {quantity}: needs keyword(s) {missing}")
        return values

    def _bounds(self, variable: str, values: dict[str, Any]) -> tuple[Any, Any, str]:
        low, high, closure = _interval(self.validity[variable])
        low = values.get(low, -math.inf) if isinstance(low, str) else low
        high = values.get(high, math.inf) if isinstance(high, str) else high
        return np.asarray(low, float), np.asarray(high, float), closure

    def _inside(self, variable: str, values: dict[str, Any]) -> np.ndarray:
        low, high, closure = self._bounds(variable, values)
        v = np.asarray(values[variable], float)
        above = v >= low if closure[0] == "[" else v > low
        below = v <= high if closure[1] == "]" else v < high
        return (above & below) | np.isnan(v)

    def _midpoint(self, variable: str, values: dict[str, Any]) -> float:
        if variable not in self.validity:
            return 0.0
        low, high, _ = self._bounds(variable, values)
        if not (np.isfinite(low) and np.isfinite(high)):
            return 0.0
        return float((low + high) / 2)

MODELS = Registry("powdercompact.comparators", ComparatorModel)
