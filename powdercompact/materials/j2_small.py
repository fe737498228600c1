"""J2 (von Mises) plasticity with linear isotropic hardening: radial return and consistent tangent.

sigma_y(alpha) = sigma_y + H alpha (H = 0: elastic-perfectly-plastic). The return works on an
elastic trial strain, so the same kernel serves small strain (eps - eps_p) and finite strain
(1/2 ln b_e_trial, j2_finite). de Souza Neto, Peric & Owen 2008, Box 7.3 and eq. (7.120).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from powdercompact.materials.base import Material, Response, check_parameter
from powdercompact.materials.tensors import I4_DEV, ddot, dev, dyad


class ReturnMap(NamedTuple):
    s: np.ndarray  # (..., 3, 3) deviatoric stress
    alpha: np.ndarray  # (...) accumulated equivalent plastic strain
    beta: np.ndarray  # (...) s = beta s_trial; 1 at elastic points
    tangent: np.ndarray  # (..., 3, 3, 3, 3) ds/deps_e_trial
    plastic: np.ndarray  # (...) bool mask of the points that yielded


YIELD_TOL = 1e-10  # relative; the return leaves |q - sigma_y(alpha)| below this


class ScalarReturn(NamedTuple):
    """Steps 2-4 of Box 7.3 on q_trial alone: what the tensor and principal forms share."""

    plastic: np.ndarray  # (...) bool mask of the points that yielded
    dgamma: np.ndarray  # (n_plastic,) plastic multiplier at the plastic points
    beta: np.ndarray  # (...) s = beta s_trial; 1 at elastic points
    alpha: np.ndarray  # (...) accumulated equivalent plastic strain after the step
    b: np.ndarray  # (...) coefficient of N (x) N in the tangent; 0 at elastic points
    norm: np.ndarray  # (...) |s_trial| at plastic points, 1 elsewhere (N = s_trial / norm)


def scalar_return(q_trial, alpha, G, H, sigma_y) -> ScalarReturn:
    """Box 7.3, steps 2-4, for the von Mises trial stress q_trial.

    2. yield_check: phi_trial = q_trial - (sigma_y + H alpha); plastic where phi_trial exceeds
       YIELD_TOL sigma_y(alpha), so a converged point re-evaluated on its own yield surface is
       not flagged plastic or elastic at random by round-off
    3. return_mapping: dgamma = phi_trial / (3G + H) (closed form, linear hardening),
       beta = 1 - 3G dgamma / q_trial, alpha = alpha + dgamma
    4. consistent_tangent, eq. (7.120) without its volumetric term, N = s_trial / |s_trial|:
       D = 2G beta I_dev + b N (x) N, b = 6G^2 (dgamma / q_trial - 1 / (3G + H)) (0 if elastic)
    """
    # 2. yield_check
    phi_trial = q_trial - (sigma_y + H * alpha)
    plastic = phi_trial > YIELD_TOL * (sigma_y + H * alpha)
    # 3. return_mapping
    dgamma = phi_trial[plastic] / (3.0 * G + H)
    beta = np.ones_like(q_trial)
    beta[plastic] = 1.0 - 3.0 * G * dgamma / q_trial[plastic]
    alpha_new = np.array(alpha, dtype=float, copy=True)
    alpha_new[plastic] += dgamma
    # 4. consistent_tangent
    b = np.zeros_like(q_trial)
    b[plastic] = 6.0 * G**2 * (dgamma / q_trial[plastic] - 1.0 / (3.0 * G + H))
    norm = np.where(plastic, np.sqrt(2.0 / 3.0) * q_trial, 1.0)
    return ScalarReturn(plastic, dgamma, beta, alpha_new, b, norm)


def radial_return(eps_e_trial, alpha, G, H, sigma_y) -> ReturnMap:
    """Box 7.3 over all points on the trial strain tensor (..., 3, 3).

    1. elastic_predictor: s_trial = 2G dev(eps_e_trial), q_trial = sqrt(3/2 s_trial : s_trial);
    steps 2-4 in :func:`scalar_return`; s = beta s_trial, ds/deps = 2G beta I_dev + b N (x) N.
    """
    s_trial = 2.0 * G * dev(eps_e_trial)
    q_trial = np.sqrt(1.5 * ddot(s_trial, s_trial))
    r = scalar_return(q_trial, alpha, G, H, sigma_y)
    N = s_trial / r.norm[..., None, None]
    tangent = dyad(N, N)
    tangent *= r.b[..., None, None, None, None]
    tangent += (2.0 * G * r.beta)[..., None, None, None, None] * I4_DEV
    return ReturnMap(r.beta[..., None, None] * s_trial, r.alpha, r.beta, tangent, r.plastic)


class PrincipalReturn(NamedTuple):
    """Box 7.3 on principal values (trial strain, stress and tangent coaxial)."""

    s: np.ndarray  # (..., 3) principal deviatoric stresses
    alpha: np.ndarray  # (...)
    beta: np.ndarray  # (...)
    D3: np.ndarray  # (..., 3, 3) ds_a/deps_b on the principal values
    shear: np.ndarray  # (...) 2G beta: the in-plane shear modulus of the tangent
    plastic: np.ndarray  # (...) bool


def radial_return_principal(eps_e_trial, alpha, G, H, sigma_y) -> PrincipalReturn:
    """radial_return on the principal values eps_e_trial (..., 3): the same steps and mask.

    D = 2G beta I_dev + b N (x) N is, in the principal frame, the 3x3 block D3 on the normal
    components and 2G beta on the shear ones.
    """
    s_trial = 2.0 * G * (eps_e_trial - eps_e_trial.mean(axis=-1, keepdims=True))
    q_trial = np.sqrt(1.5 * np.einsum("...a,...a->...", s_trial, s_trial))
    r = scalar_return(q_trial, alpha, G, H, sigma_y)
    N = s_trial / r.norm[..., None]
    shear = 2.0 * G * r.beta
    D3 = r.b[..., None, None] * N[..., :, None] * N[..., None, :]
    D3 += shear[..., None, None] * (np.eye(3) - 1.0 / 3.0)
    return PrincipalReturn(r.beta[..., None] * s_trial, r.alpha, r.beta, D3, shear, r.plastic)


class J2SmallStrain(Material):
    """J2 parameters, state and the small-strain update; J2 (j2_finite) adds the finite-strain one.

    Parameters E, nu, sigma_y and hardening = H (the same names as the scene's [material]).
    State: "eps_p" (..., 3, 3) plastic strain, "alpha" (...) accumulated equivalent plastic strain.
    """

    def __init__(self, E, nu, sigma_y, hardening=0.0):
        super().__init__(E, nu)
        self.sigma_y = check_parameter("sigma_y", sigma_y, lambda v: v > 0, "sigma_y > 0")
        self.hardening = check_parameter("hardening", hardening, lambda v: v >= 0, "hardening >= 0")
        self.H = self.hardening  # the H of sigma_y(alpha) = sigma_y + H alpha

    def yield_stress(self, alpha):
        """sigma_y(alpha) = sigma_y + H alpha."""
        return self.sigma_y + self.H * np.asarray(alpha)

    def initial_state(self, shape):
        shape = tuple(shape)
        return {"eps_p": np.zeros(shape + (3, 3)), "alpha": np.zeros(shape)}

    def update_small(self, eps, state):
        """Radial return on eps_e_trial = eps - eps_p; eps_p += (1 - beta) dev(eps_e_trial)."""
        eps_e_trial = eps - state["eps_p"]
        ret = radial_return(eps_e_trial, state["alpha"], self.G, self.H, self.sigma_y)
        p = ret.plastic
        eps_p = state["eps_p"].copy()
        eps_p[p] += (1.0 - ret.beta[p])[..., None, None] * dev(eps_e_trial[p])
        return Response(ret.s, ret.tangent, {**state, "eps_p": eps_p, "alpha": ret.alpha})

    def __repr__(self) -> str:
        params = f"E={self.E!r}, nu={self.nu!r}, sigma_y={self.sigma_y!r}, hardening={self.H!r}"
        return f"{type(self).__name__}({params})"
