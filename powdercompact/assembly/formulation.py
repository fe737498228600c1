"""Element residual and tangent: displacement-only, or mixed with element-wise dilatation/pressure.

Three-field (Hu-Washizu) form, Simo, Taylor & Pister (1985) for P0 and its projection
generalisation for discontinuous P1:  Pi = int W_dev(F) + U(theta_h) + p_h (theta(F) - theta_h) dV.
Stationarity gives, element by element (nothing couples elements, so both fields are condensed):
  theta_h = Pi[theta],  p_h = Pi[U'(theta_h)],  P = P_dev + p_h dtheta/dH,
with Pi the L2 projection onto the pressure space. The displacement-only element uses
theta_h = theta and p = U'(theta) pointwise; it locks when plastic flow is isochoric.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from powdercompact.elements import pressure_basis


@dataclass
class ElementResponse:
    """Element vectors and matrices plus the new material state and the point stresses."""

    fe: np.ndarray  # (e, a, d)  internal force
    ke: np.ndarray | None  # (e, a, d, b, f) tangent, None when not asked for
    state: dict
    P: np.ndarray  # (e, q, 3, 3) first Piola (Cauchy in small strain)
    pressure: np.ndarray  # (e, q) volumetric stress p_h (Cauchy pressure sign: tension > 0)


def _forces(B, P, dV):
    return np.einsum("eqadij,eqij,eq->ead", B, P, dV, optimize=True)


def _stiffness(B, A, dV):
    BA = np.einsum("eqadij,eqijkl->eqadkl", B, A, optimize=True)
    return np.einsum("eqadkl,eqbfkl,eq->eadbf", BA, B, dV, optimize=True)


class DisplacementFormulation:
    """Standard displacement element: the volumetric energy at every quadrature point."""

    name = "none"

    def __init__(self, geom, family_points=None):
        self.geom = geom

    def response(self, B, H, mat_resp, material, kin, tangent=True):
        theta, dth, d2th = kin.theta(H)
        dU, d2U = material.volumetric(theta, kin.finite)
        P = mat_resp.stress + dU[..., None, None] * dth
        fe = _forces(B, P, self.geom.dV)
        ke = None
        if tangent:
            A = mat_resp.tangent + d2U[..., None, None, None, None] * np.einsum(
                "eqij,eqkl->eqijkl", dth, dth
            )
            if d2th is not None:
                A = A + dU[..., None, None, None, None] * d2th
            ke = _stiffness(B, A, self.geom.dV)
        return ElementResponse(fe, ke, mat_resp.state, P, dU)


class MixedFormulation:
    """Mixed element with a discontinuous pressure space (P0 or P1), condensed per element."""

    def __init__(self, geom, points, kind):
        self.name = kind
        self.geom = geom
        self.psi = pressure_basis(kind, points)  # (q, k)
        # M_kl = int psi_k psi_l dV (e, k, l), inverted once: the reference volume is fixed.
        M = np.einsum("qk,ql,eq->ekl", self.psi, self.psi, geom.dV)
        self.Minv = np.linalg.inv(M)

    def project(self, f):
        """L2 projection of point values f (e, q) onto the pressure space, at the points."""
        coef = np.einsum("ekl,ql,eq,eq->ek", self.Minv, self.psi, f, self.geom.dV)
        return np.einsum("qk,ek->eq", self.psi, coef)

    def response(self, B, H, mat_resp, material, kin, tangent=True):
        dV = self.geom.dV
        theta, dth, d2th = kin.theta(H)
        theta_h = self.project(theta)
        dU, d2U = material.volumetric(theta_h, kin.finite)
        p_h = self.project(dU)
        P = mat_resp.stress + p_h[..., None, None] * dth
        fe = _forces(B, P, dV)
        ke = None
        if tangent:
            A = mat_resp.tangent
            if d2th is not None:
                A = A + p_h[..., None, None, None, None] * d2th
            ke = _stiffness(B, A, dV)
            # K_vol = G^T M^-1 Hm M^-1 G with G_k(bf) = int psi_k dtheta:B_bf dV and
            # Hm_kl = int psi_k psi_l U''(theta_h) dV: the condensed dilatation/pressure block.
            G = np.einsum("qk,eqij,eqbfij,eq->ekbf", self.psi, dth, B, dV, optimize=True)
            Hm = np.einsum("qk,ql,eq,eq->ekl", self.psi, self.psi, d2U, dV)
            C = self.Minv @ Hm @ self.Minv  # (e, k, l)
            ke = ke + np.einsum("ekad,ekl,elbf->eadbf", G, C, G, optimize=True)
        return ElementResponse(fe, ke, mat_resp.state, P, p_h)


def make_formulation(kind, geom, points):
    """'none' -> displacement-only; 'P0'/'P1' -> mixed with that pressure space."""
    if kind == "none":
        return DisplacementFormulation(geom)
    return MixedFormulation(geom, points, kind)
