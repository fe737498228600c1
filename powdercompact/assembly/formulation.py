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

from powdercompact.assembly import compiled
from powdercompact.assembly.gradient import contract, reduce2, reduce4
from powdercompact.elements import pressure_basis


def _material_tangent(mat_resp, section):
    """The material tangent on the section's components (c, c), reduced here unless the
    material already gave it so (Response.section)."""
    if mat_resp.section is not None:
        return mat_resp.tangent
    return reduce4(mat_resp.tangent, section)


@dataclass
class ElementResponse:
    """Element vectors and matrices plus the new material state and the point stresses."""

    fe: np.ndarray  # (e, l) internal force, l = 2 a + d
    ke: np.ndarray | None  # (e, l, m) tangent, None when not asked for
    state: dict
    P: np.ndarray  # (e, q, 3, 3) first Piola (Cauchy in small strain)
    pressure: np.ndarray  # (e, q) volumetric stress p_h (Cauchy pressure sign: tension > 0)


class _CompiledStiffness:
    """k_elm = sum_q B_eqlc A_eqcd B_eqmd dV_eq by the compiled loop, on B laid out (e, q, c, l)
    (made once per operator); for the 3D operator (nine components, three dofs a node) by
    compiled.stiffness_3d on the shape-function gradients read out of B once."""

    def __init__(self):
        self._B = self._BT = self._G = None

    def __call__(self, B, A, dV):
        if self._B is not B:
            self._B = B
            n_l, n_c = B.shape[2:]
            self._G = _gradients_3d(B) if n_c == 9 and n_l % 3 == 0 else None
            if self._G is None:
                self._BT, self._G = np.ascontiguousarray(B.transpose(0, 1, 3, 2)), None
        if self._G is not None:
            return compiled.stiffness_3d(self._G, np.ascontiguousarray(A), dV)
        return compiled.stiffness(B, self._BT, np.ascontiguousarray(A), dV)


def _gradients_3d(B):
    """G (e, q, a, j) = dN_a/dX_j if B is the 3D operator's layout, B[e, q, 3a + i, 3i + j] =
    G[e, q, a, j] and zero elsewhere (checked once per operator), else None."""
    n_e, n_q, n_l, _ = B.shape
    G = np.ascontiguousarray(B[:, :, 0::3, 0:3])
    expect = np.zeros((n_e, n_q, n_l // 3, 3, 3, 3))
    for i in range(3):
        expect[:, :, :, i, i, :] = G
    return G if np.array_equal(expect.reshape(B.shape), B) else None


class _MatmulStiffness:
    """The same sum as one batched matmul on B laid out (e, l, q c), made once per operator:
    bitwise the einsum's result (its path ends in the same matmul) without its parsing and the
    per-call copy of B."""

    def __init__(self):
        self._B = self._flat = None

    def __call__(self, B, A, dV):
        n_e, n_q, n_l, n_c = B.shape
        if self._B is not B:
            self._flat = np.ascontiguousarray(B.transpose(0, 2, 1, 3)).reshape(n_e, n_l,
                                                                               n_q * n_c)
            self._B = B
        BA = np.matmul(B * dV[..., None, None], A)  # (e, q, l, d)
        return np.matmul(BA.transpose(0, 2, 1, 3).reshape(n_e, n_l, n_q * n_c),
                         self._flat.transpose(0, 2, 1))


def _stiffness_of(fast):
    """The stiffness sum (section components, A (e, q, c, c)) for ``fast`` or the numpy path."""
    return _CompiledStiffness() if fast else _MatmulStiffness()


def _forces(B, P, dV, section, fast=False):
    """f_el = sum_q B_eqlc P_eqc dV_eq over the section's components c of P.

    Kept as the einsum (cached path): a matmul on B laid out (e, l, q c) is 4.5x cheaper but
    differs by round-off (2e-16), which moved one line-search decision of the level-3 uniaxial
    run (1285 evaluations instead of 1284). ``fast``: the compiled loop (assembly.compiled)."""
    if fast:
        return compiled.forces(B, np.ascontiguousarray(reduce2(P, section)), dV)
    return contract("eqlc,eqc,eq->el", B, reduce2(P, section), dV)


class DisplacementFormulation:
    """Standard displacement element: the volumetric energy at every quadrature point."""

    name = "none"

    def __init__(self, geom, fast=False):
        self.geom = geom
        self.fast = fast
        self._stiffness = _stiffness_of(fast)

    def response(self, B, H, mat_resp, material, kin, tangent=True):
        sec = self.geom.section
        theta, dth, d2th = kin.theta(H, sec)
        dU, d2U = material.volumetric(theta, kin.finite)
        P = mat_resp.stress + dU[..., None, None] * dth
        fe = _forces(B, P, self.geom.dV, sec, self.fast)
        ke = None
        if tangent:
            dthc = reduce2(dth, sec)
            A = _material_tangent(mat_resp, sec) + d2U[..., None, None] * (
                dthc[..., :, None] * dthc[..., None, :])
            if d2th is not None:
                A = A + dU[..., None, None] * d2th
            ke = self._stiffness(B, A, self.geom.dV)
        return ElementResponse(fe, ke, mat_resp.state, P, dU)


class MixedFormulation:
    """Mixed element with a discontinuous pressure space (P0 or P1), condensed per element."""

    def __init__(self, geom, points, kind, fast=False):
        self.name = kind
        self.geom = geom
        self.fast = fast
        self.psi = pressure_basis(kind, points)  # (q, k)
        # M_kl = int psi_k psi_l dV (e, k, l), inverted once: the reference volume is fixed.
        M = np.einsum("qk,ql,eq->ekl", self.psi, self.psi, geom.dV)
        self.Minv = np.linalg.inv(M)
        self._stiffness = _stiffness_of(fast)

    def project(self, f):
        """L2 projection of point values f (e, q) onto the pressure space, at the points."""
        coef = np.einsum("ekl,ql,eq,eq->ek", self.Minv, self.psi, f, self.geom.dV)
        return np.einsum("qk,ek->eq", self.psi, coef)

    def response(self, B, H, mat_resp, material, kin, tangent=True):
        dV, sec = self.geom.dV, self.geom.section
        theta, dth, d2th = kin.theta(H, sec)
        theta_h = self.project(theta)
        dU, d2U = material.volumetric(theta_h, kin.finite)
        p_h = self.project(dU)
        P = mat_resp.stress + p_h[..., None, None] * dth
        fe = _forces(B, P, dV, sec, self.fast)
        ke = None
        if tangent:
            A = _material_tangent(mat_resp, sec)
            if d2th is not None:
                A = A + p_h[..., None, None] * d2th
            ke = self._stiffness(B, A, dV)
            Hm = np.einsum("qk,ql,eq,eq->ekl", self.psi, self.psi, d2U, dV)
            C = self.Minv @ Hm @ self.Minv  # (e, k, k)
            if self.fast:
                dthc = np.ascontiguousarray(reduce2(dth, sec))
                return ElementResponse(fe, compiled.mixed_block(self.psi, dthc, B, dV, C, ke),
                                       mat_resp.state, P, p_h)
            # K_vol = G^T M^-1 Hm M^-1 G with G_k(bf) = int psi_k dtheta:B_bf dV and
            # Hm_kl = int psi_k psi_l U''(theta_h) dV: the condensed dilatation/pressure block.
            G = contract("qk,eqc,eqlc,eq->ekl", self.psi, reduce2(dth, sec), B, dV)
            ke = ke + contract("ekl,ekj,ejm->elm", G, C, G)
        return ElementResponse(fe, ke, mat_resp.state, P, p_h)


def make_formulation(kind, geom, points, fast=False):
    """'none' -> displacement-only; 'P0'/'P1' -> mixed with that pressure space. ``fast``: the
    element sums by the compiled loops of assembly.compiled (the einsum forms are the
    reference they are tested against)."""
    if kind == "none":
        return DisplacementFormulation(geom, fast)
    return MixedFormulation(geom, points, kind, fast)
