"""J2 plasticity with power-law isotropic hardening, sigma_y(alpha) = sigma_y (1 + alpha/eps0)^n.

A registered material declares its [material] keys as a pydantic model (``Parameters``); the
scene validates them with the same field-named errors as the built-ins' and the material is
built from them. The update is powdercompact's J2 (small and finite strain, the section-reduced
one included); only the hardening line the radial return uses changes: at each plastic point
the increment dgamma solves q_trial - 3 G dgamma = sigma_y(alpha + dgamma) by Newton's method,
and the return gets the tangent line of the law at alpha + dgamma, which makes it land on the
law with the consistent tangent (de Souza Neto, Peric & Owen 2008, Box 7.4).
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from powdercompact.materials import J2
from powdercompact.materials.base import ElasticParameters

NEWTON_TOL = 1e-14  # relative to sigma_y: the residual of the scalar return equation
MAX_NEWTON = 60


class PowerLawParameters(ElasticParameters):
    """E, nu (from ElasticParameters) and the three constants of the hardening law."""

    sigma_y: float = Field(1.0, ge=1e-12, le=1e15, description="initial yield stress")
    eps0: float = Field(0.01, gt=0, le=10, description="reference plastic strain")
    n: float = Field(0.2, ge=0, le=1, description="hardening exponent (0: perfectly plastic)")


class PowerLawJ2(J2):
    """J2 with power-law hardening sigma_y (1 + alpha/eps0)^n (parameters sigma_y, eps0, n)."""

    name = "powerlaw"
    Parameters = PowerLawParameters

    def __init__(self, E, nu, sigma_y=1.0, eps0=0.01, n=0.2):
        super().__init__(E, nu, sigma_y, 0.0)
        self.eps0, self.n = float(eps0), float(n)

    @classmethod
    def perfectly_plastic(cls, params) -> bool:
        return params.n == 0

    def yield_stress(self, alpha):
        return self.sigma_y * (1.0 + np.asarray(alpha) / self.eps0) ** self.n

    def slope(self, alpha):
        """d sigma_y / d alpha = sigma_y n / eps0 (1 + alpha/eps0)^(n - 1)."""
        return self.sigma_y * self.n / self.eps0 * (1.0 + np.asarray(alpha) / self.eps0) ** (
            self.n - 1.0)

    def linearised_law(self, eps_e_trial, alpha):
        """(H, sigma_y0) per point: the law's tangent line at the end of the step."""
        alpha = np.asarray(alpha, dtype=float)
        q_trial = self._q_trial(eps_e_trial, alpha.ndim)
        G3 = 3.0 * self.G
        dgamma = np.zeros_like(alpha)
        for _ in range(MAX_NEWTON):  # r(dgamma) is convex: Newton from 0 rises to the root
            a1 = alpha + dgamma
            r = q_trial - G3 * dgamma - self.yield_stress(a1)
            if not (r > NEWTON_TOL * self.sigma_y).any():
                break
            dgamma = np.where(r > 0, dgamma + r / (G3 + self.slope(a1)), dgamma)
        a1 = alpha + dgamma
        H = self.slope(a1)
        return H, self.yield_stress(a1) - H * a1

    def _q_trial(self, eps, lead: int):
        """von Mises stress of the elastic trial 2 G dev(eps); eps is a tensor (..., 3, 3) or
        its principal values (..., 3)."""
        if eps.ndim == lead + 2:
            e = eps - np.trace(eps, axis1=-2, axis2=-1)[..., None, None] * np.eye(3) / 3.0
            norm2 = np.einsum("...ij,...ij->...", e, e)
        else:
            e = eps - eps.mean(axis=-1, keepdims=True)
            norm2 = np.einsum("...a,...a->...", e, e)
        return 2.0 * self.G * np.sqrt(1.5 * norm2)

    def __repr__(self) -> str:
        return (f"PowerLawJ2(E={self.E!r}, nu={self.nu!r}, sigma_y={self.sigma_y!r}, "
                f"eps0={self.eps0!r}, n={self.n!r})")
