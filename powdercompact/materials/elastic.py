"""Isotropic linear elasticity: small strain, and Hencky (logarithmic) elasticity at finite strain.

Also the finite-strain kinematics shared with J2: the logarithmic strain of a left Cauchy-Green
tensor with its derivative, and the pull-back of a Kirchhoff stress to P with dP/dF
(de Souza Neto, Peric & Owen 2008, sections 14.2-14.5).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydantic import Field

from powdercompact.materials.base import MATERIALS, ElasticParameters, Material, Response
from powdercompact.materials.section import (
    block_trial,
    principal_stress_to_P,
    principal_tangent,
    section_tangent,
)
from powdercompact.materials.tensors import (
    I4_DEV,
    ddot44,
    dev,
    eig_derivative,
    from_eig,
    log_divided_difference,
    sym_eig,
    transpose,
)


class LogStrain(NamedTuple):
    """eps = 1/2 ln b (..., 3, 3), L = d ln b / d b (..., 3, 3, 3, 3), eigenpairs (lam, n) of b."""

    eps: np.ndarray
    L: np.ndarray
    lam: np.ndarray
    n: np.ndarray


def log_strain(b) -> LogStrain:
    """Eulerian logarithmic strain 1/2 ln b of a symmetric positive definite b, and d ln b/d b."""
    lam, n = sym_eig(b)
    return LogStrain(
        0.5 * from_eig(np.log(lam), n), eig_derivative(log_divided_difference(lam), n), lam, n
    )


def piola_response(Finv, A, tau, C):
    """P = tau F^-T and dP/dF [i, J, k, L] for tau = tau(eps), eps = 1/2 ln(b), b = A F^T.

    C = dtau/deps : L with L = d ln b / d b; A = F Cp^-1 (Cp^-1 = I for elasticity). Since
    db = dF A^T + A dF^T and C is minor-symmetric, dtau_ij/dF_kL = C_ijkn A_nL; with
    d(F^-T) = -F^-T dF^T F^-T the geometric part is -P_iL F^-1_Jk.
    """
    lead = Finv.shape[:-2]
    P = np.matmul(tau, transpose(Finv))
    dtau = np.matmul(C.reshape(lead + (27, 3)), A)  # (..., 27, 3): rows ijk, columns L
    dP = np.matmul(Finv[..., None, :, :], dtau.reshape(lead + (3, 3, 9)))  # (..., i, J, kL)
    dP = dP.reshape(lead + (3, 3, 3, 3))
    dP -= P[..., :, None, None, :] * Finv[..., None, :, :, None]
    return P, dP


class ElasticUnitParameters(ElasticParameters):
    """E, nu and an optional stress unit sigma_y for the *_sy columns (1 when not given)."""

    sigma_y: float | None = Field(None, ge=1e-12, le=1e15,
                                  description="the unit of the *_sy columns (no yield)")


@MATERIALS.register
class LinearElastic(Material):
    """s = 2G dev(eps) at small strain; tau_dev = 2G dev(1/2 ln b), b = F F^T at finite strain."""

    name = "elastic"
    Parameters = ElasticUnitParameters

    def __init__(self, E, nu, sigma_y=None):
        super().__init__(E, nu)
        if sigma_y is not None:  # only the unit of the normalised stresses
            self.sigma_y = float(sigma_y)

    def initial_state(self, shape):
        """Only "eps_p", always zero, so that every material exposes its plastic strain."""
        return {"eps_p": np.zeros(tuple(shape) + (3, 3))}

    def update_small(self, eps, state):
        tangent = np.broadcast_to(2.0 * self.G * I4_DEV, eps.shape + (3, 3)).copy()
        return Response(2.0 * self.G * dev(eps), tangent, dict(state))

    def update_finite(self, F, state):
        strain = log_strain(np.matmul(F, transpose(F)))
        tau = 2.0 * self.G * dev(strain.eps)
        P, dP = piola_response(np.linalg.inv(F), F, tau, ddot44(2.0 * self.G * I4_DEV, strain.L))
        return Response(P, dP, dict(state))

    def update_section(self, F, state, section):
        """update_finite on block tensors (materials.section), tangent on the section's
        components of F."""
        trial = block_trial(F, np.broadcast_to(np.eye(3), F.shape))
        tau = 2.0 * self.G * (trial.eps - trial.eps.mean(axis=-1, keepdims=True))
        P = principal_stress_to_P(tau, trial)
        shear = np.full(F.shape[:-2], 2.0 * self.G)
        D3 = shear[..., None, None] * (np.eye(3) - 1.0 / 3.0)
        K = section_tangent(principal_tangent(D3, shear, trial), P, trial, section)
        return Response(P, K, dict(state), section)
