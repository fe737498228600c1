"""The Material contract (docs/architecture.md, "Material contract"), parameters and the registry.

A material returns the *deviatoric* response only; the volumetric energy U(theta) with bulk
modulus K is the base class's and the element adds it (small strain U = K theta^2 / 2 on
theta = tr eps, finite strain Hencky U = K (ln J)^2 / 2 on theta = J).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np
from pydantic import Field

from powdercompact.errors import PowderCompactError
from powdercompact.materials.tensors import ddot, from_eig, sym_eig
from powdercompact.registry import Declares, Parameters, Registry


class MaterialParameterError(PowderCompactError, ValueError):
    """A material parameter outside its allowed range; the message names both."""


class Response(NamedTuple):
    """Deviatoric stress, its consistent tangent and the new state of one update.

    small strain: stress = s (..., 3, 3), tangent = ds/deps (..., 3, 3, 3, 3);
    finite strain: stress = P_dev = tau_dev F^-T, tangent = dP_dev/dF with index order [i, J, k, L].
    state is a new dict with the same keys; arrays the step leaves unchanged may be shared with
    the input state (no array is ever mutated). section: None for the full tangent above; a
    section name ("axisymmetric", "plane_strain") when ``update_section`` gave the tangent on
    that section's components of F only, (..., c, c) (materials.section).
    """

    stress: np.ndarray
    tangent: np.ndarray
    state: dict[str, np.ndarray]
    section: str | None = None


class ElasticConstants(NamedTuple):
    G: float  # shear modulus
    K: float  # bulk modulus
    lam: float  # first Lame constant


def check_parameter(name: str, value, ok, allowed: str) -> float:
    """``float(value)`` if finite and ``ok(value)``, else an error naming ``name``, ``allowed``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise MaterialParameterError(
            f"material parameter {name} = {value!r} is not a number"
        ) from None
    if not (np.isfinite(v) and ok(v)):
        raise MaterialParameterError(
            f"material parameter {name} = {v!r} out of range; allowed: {allowed}"
        )
    return v


def elastic_constants(E, nu) -> ElasticConstants:
    """G = E / (2 (1 + nu)), K = E / (3 (1 - 2 nu)), lambda = E nu / ((1 + nu)(1 - 2 nu))."""
    E = check_parameter("E", E, lambda v: v > 0, "E > 0")
    nu = check_parameter("nu", nu, lambda v: -1 < v < 0.5, "-1 < nu < 0.5")
    return ElasticConstants(
        E / (2 * (1 + nu)), E / (3 * (1 - 2 * nu)), E * nu / ((1 + nu) * (1 - 2 * nu))
    )


def plastic_strain(state) -> np.ndarray:
    """Tensor plastic strain (..., 3, 3): state["eps_p"] (small strain) - 1/2 ln(state["Cp_inv"]).

    Contract: a material keeps its small-strain plastic strain under "eps_p" and, if it has a
    finite-strain update, the inverse plastic right Cauchy-Green tensor under "Cp_inv"; each
    kinematics leaves the other's key at its initial value (0, I), so the sum is the active one.
    -1/2 ln Cp^-1 = ln U_p is the material logarithmic plastic strain.
    """
    eps_p = state["eps_p"]
    if "Cp_inv" in state:
        lam, n = sym_eig(state["Cp_inv"])
        eps_p = eps_p - 0.5 * from_eig(np.log(lam), n)
    return eps_p


def equivalent_plastic_strain(state) -> np.ndarray:
    """The paper's effective plastic strain sqrt(2/3 eps_p : eps_p) (...) of ``plastic_strain``."""
    eps_p = plastic_strain(state)
    return np.sqrt(2.0 / 3.0 * ddot(eps_p, eps_p))


class ElasticParameters(Parameters):
    """The [material] keys of every isotropic material: E and nu."""

    E: float = Field(1000.0, ge=1e-6, le=1e15, description="Young's modulus")
    nu: float = Field(0.3, ge=-0.99, le=0.4999, description="Poisson's ratio")


class Material(Declares, ABC):
    """Isotropic material with elastic constants E, nu; subclasses give the deviatoric update.

    ``Parameters`` declares the [material] keys the class takes (besides ``model``, its
    registered name); the scene validates them and builds it with ``from_parameters``.
    """

    name: ClassVar[str]
    Parameters: ClassVar[type[Parameters]] = ElasticParameters

    @classmethod
    def perfectly_plastic(cls, params: Parameters) -> bool:
        """Whether the limit-analysis bounds of a rigid-perfectly-plastic solid hold."""
        return False

    def __init__(self, E, nu):
        self.G, self.K, self.lam = elastic_constants(E, nu)
        self.E, self.nu = float(E), float(nu)

    @abstractmethod
    def initial_state(self, shape) -> dict[str, np.ndarray]:
        """State arrays with leading shape ``shape`` (e.g. (e, q)) before any deformation."""

    @abstractmethod
    def update_small(self, eps, state) -> Response:
        """Deviatoric response to the symmetric small strain eps (..., 3, 3)."""

    @abstractmethod
    def update_finite(self, F, state) -> Response:
        """Deviatoric response to the deformation gradient F (..., 3, 3)."""

    def volumetric(self, theta, finite: bool):
        """U'(theta), U''(theta): K theta, K (small); K ln J / J, K (1 - ln J) / J^2 (Hencky)."""
        theta = np.asarray(theta, dtype=float)
        if not finite:
            return self.K * theta, np.full_like(theta, self.K)
        ln = np.log(theta)
        return self.K * ln / theta, self.K * (1.0 - ln) / theta**2

    def plastic_strain_measure(self, state) -> np.ndarray:
        """Effective plastic strain sqrt(2/3 eps_p : eps_p) (...); override for another measure."""
        return equivalent_plastic_strain(state)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(E={self.E!r}, nu={self.nu!r})"


MATERIALS = Registry("powdercompact.materials", Material)
