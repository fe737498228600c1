"""Closed-form comparator models: the base class every model subclasses, and its registry.

A comparator is a published closed-form prediction that the finite-element results are laid
beside (Ogbonna and Fleck 1995, eqs. 8-16). A new model is one subclass in one file: class
metadata plus one small method per predicted quantity, marked with ``@quantity("name")``.

Quantity names read ``OUT(X)`` or ``OUT(X; V1, V2)``: ``OUT`` is what is returned, ``X`` the
variable that ``x`` holds, and ``V1, V2`` further state variables the caller must pass by
keyword (model parameters with defaults, such as ``density_0``, are never part of the name).
All variables are dimensionless and named as in DESIGN's history columns: lengths over R0,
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
import re
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from powdercompact.registry import Registry

QUANTITIES: dict[str, str] = {
    "a_R0(H_R0)": "contact radius a/R0 against half particle height H/R0 (uniaxial)",
    "R_R0(H_R0)": "mid-section radius R/R0 against H/R0 (uniaxial, no lateral wall)",
    "Py_sy(density)": "hydrostatic yield pressure P_y/sigma_y (>0 in compression)",
    "Ac_R02(density)": "area of one interparticle contact A_c/R0^2",
    "Z(density)": "coordination number (contacts per particle)",
    "As(density)": "specific contact area: total contact area per particle / (4 pi R0^2)",
    "yield_S_sy(Sm_sy; density)": "|S|/sigma_y on the yield surface at Sm/sigma_y (NaN off it)",
    "yield_surface(density)": "curve (Sm_sy, S_sy): compressive half of the yield surface",
    "yield_surface_rz(density)": "curve (Sr_sy, Sz_sy): the same points as yield_surface",
    "a_R0(P_ER02)": "contact radius a/R0 against contact force P/(E R0^2) (elastic)",
    "pz_E(a_R0)": "mean contact pressure p/E against contact radius a/R0 (elastic)",
}

_NAME = re.compile(r"^(\w+)\((\w+)(?:;\s*(\w+(?:,\s*\w+)*))?\)$")


def parse_quantity(name: str) -> tuple[str, str, tuple[str, ...]]:
    """Split ``"OUT(X; V1, V2)"`` into ``("OUT", "X", ("V1", "V2"))``; ValueError if malformed."""
    match = _NAME.match(name)
    if match is None:
        raise ValueError(f"quantity name {name!r} does not read OUT(X) or OUT(X; V1, V2)")
    out, variable, rest = match.groups()
    return out, variable, tuple(v.strip() for v in rest.split(",")) if rest else ()


def quantity(name: str, *, curve: tuple[str, str] | None = None) -> Callable:
    """Mark a method as the hook computing ``name``; ``curve`` names the two returned axes.

    The hook takes ``x`` positionally and the state variables and model parameters by
    keyword; ``predict`` has already checked validity and filled in the defaults.
    """
    parse_quantity(name)

    def mark(method: Callable) -> Callable:
        method._pc_quantity = (name, curve)
        return method

    return mark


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


class YieldSurfaceModel(ComparatorModel, abstract=True):
    """A macroscopic yield surface phi(Sm, S; density) = 0 for axisymmetric stress states.

    A subclass fills three hooks, all in units of sigma_y with compression negative:
    ``yield_function`` (phi itself, < 0 inside), ``hydrostatic_sy`` (the magnitude P of the
    hydrostatic yield point (Sm, S) = (-P, 0)) and ``deviatoric_sy`` (|S| on the surface at
    Sm, NaN where the line Sm = const misses it). The base then predicts ``Py_sy(density)``,
    ``yield_S_sy(Sm_sy; density)`` and the curves ``yield_surface(density)`` in (Sm, S) and
    ``yield_surface_rz(density)`` in (Sr, Sz), with Sz = Sm + 2 S / 3 and Sr = Sm - S / 3
    (inverting Sm = (2 Sr + Sz) / 3, S = Sz - Sr; DESIGN "The unit cell").
    """

    @abstractmethod
    def yield_function(self, Sm_sy, S_sy, density, **params):
        """phi(Sm, S; density): negative inside the surface, zero on it."""

    @abstractmethod
    def hydrostatic_sy(self, density, **params):
        """P/sigma_y > 0 such that (Sm, S) = (-P, 0) is on the surface."""

    @abstractmethod
    def deviatoric_sy(self, Sm_sy, density, **params):
        """|S|/sigma_y on the surface at Sm/sigma_y; NaN where there is no such point."""

    @quantity("Py_sy(density)")
    def _py_sy(self, density, **params):
        return self.hydrostatic_sy(density, **params)

    @quantity("yield_S_sy(Sm_sy; density)")
    def _yield_s_sy(self, Sm_sy, *, density, **params):
        return self.deviatoric_sy(Sm_sy, np.asarray(density, float), **params)

    @quantity("yield_surface(density)", curve=("Sm_sy", "S_sy"))
    def _yield_surface(self, density, *, n: int = 201, **params):
        """The compressive half Sm <= 0, from (0, +S0) through the hydrostatic point (-P, 0)
        to (0, -S0). Points follow Sm = -P cos(theta), theta in [-pi/2, pi/2], so they gather
        near the hydrostatic point where a smooth surface turns fastest. S > 0 above the
        hydrostatic point means Sz less compressive than Sr. NaN where P is infinite.
        """
        density = np.asarray(density, float)[..., None]  # (..., 1) against theta (n,)
        pressure = self.hydrostatic_sy(density, **params)
        theta = np.linspace(-np.pi / 2, np.pi / 2, int(n))
        cos = np.cos(theta)
        cos[[0, -1]] = 0.0  # exact Sm = 0 at both ends
        with np.errstate(invalid="ignore"):
            sm = np.where(np.isfinite(pressure), -pressure * cos, np.nan)
            s = -np.sign(theta) * self.deviatoric_sy(sm, density, **params)
        return sm, s

    @quantity("yield_surface_rz(density)", curve=("Sr_sy", "Sz_sy"))
    def _yield_surface_rz(self, density, *, n: int = 201, **params):
        sm, s = self._yield_surface(density, n=n, **params)
        return sm - s / 3.0, sm + 2.0 * s / 3.0

    def sample(self, quantity: str) -> tuple[float, dict[str, float]]:
        """For ``yield_S_sy`` the default Sm = 0 is replaced by half the hydrostatic pressure."""
        x, keywords = super().sample(quantity)
        if quantity.startswith("yield_S_sy("):
            params = dict(self.parameters)
            x = -0.5 * float(self.hydrostatic_sy(keywords["density"], **params))
        return x, keywords


MODELS = Registry("powdercompact.models", ComparatorModel)
