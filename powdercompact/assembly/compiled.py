"""Compiled element kernels: the sums of assembly.formulation as loops over elements and points.

Each is the einsum or batched matmul it replaces, term for term (formulation.py names them),
without the (elements, points, dofs, components) temporaries that dominate the numpy path at
these small sizes. tests/test_compiled_kernels.py checks them against the numpy path to 1e-12.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from powdercompact.materials.small_compiled import inv3


@njit(cache=True, nogil=True)
def gradient_components(B, ue):
    """H_c (e, q, c) = sum_i B[e, q, i, c] ue[e, i]."""
    n_e, n_q, n_l, n_c = B.shape
    out = np.zeros((n_e, n_q, n_c))
    for e in range(n_e):
        for q in range(n_q):
            for i in range(n_l):
                u = ue[e, i]
                for c in range(n_c):
                    out[e, q, c] += B[e, q, i, c] * u
    return out


@njit(cache=True, nogil=True)
def forces(B, Pc, dV):
    """f_el = sum_q sum_c B_eqlc P_eqc dV_eq."""
    n_e, n_q, n_l, n_c = B.shape
    out = np.zeros((n_e, n_l))
    for e in range(n_e):
        for q in range(n_q):
            for i in range(n_l):
                acc = 0.0
                for c in range(n_c):
                    acc += B[e, q, i, c] * Pc[e, q, c]
                out[e, i] += acc * dV[e, q]
    return out


@njit(cache=True, nogil=True)
def stiffness(B, BT, A, dV):
    """k_elm = sum_q B_eqlc A_eqcd B_eqmd dV_eq (A in the section's components); BT is B laid
    out (e, q, c, l), so the innermost loop runs over contiguous dofs; the components a dof
    does not reach (an axisymmetric u_z has no hoop term) are skipped, adding exact zeros."""
    n_e, n_q, n_l, n_c = B.shape
    out = np.zeros((n_e, n_l, n_l))
    BA = np.empty((n_l, n_c))
    for e in range(n_e):
        for q in range(n_q):
            w = dV[e, q]
            BA[:] = 0.0
            for i in range(n_l):
                for c in range(n_c):
                    b = B[e, q, i, c] * w
                    if b != 0.0:
                        for d in range(n_c):
                            BA[i, d] += b * A[e, q, c, d]
            for i in range(n_l):
                for d in range(n_c):
                    ba = BA[i, d]
                    for m in range(n_l):
                        out[e, i, m] += ba * BT[e, q, d, m]
    return out


@njit(cache=True, nogil=True)
def mixed_block(psi, dthc, B, dV, C, ke):
    """ke += G^T C G with G_ekl = sum_q psi_qk dtheta_eqc B_eqlc dV_eq: the condensed
    dilatation/pressure block of the mixed element (formulation.MixedFormulation)."""
    n_e, n_q, n_l, n_c = B.shape
    n_k = psi.shape[1]
    G = np.empty((n_k, n_l))
    CG = np.empty((n_k, n_l))
    for e in range(n_e):
        G[:] = 0.0
        for q in range(n_q):
            for i in range(n_l):
                acc = 0.0
                for c in range(n_c):
                    acc += dthc[e, q, c] * B[e, q, i, c]
                acc *= dV[e, q]
                for k in range(n_k):
                    G[k, i] += psi[q, k] * acc
        for k in range(n_k):
            for m in range(n_l):
                acc = 0.0
                for j in range(n_k):
                    acc += C[e, k, j] * G[j, m]
                CG[k, m] = acc
        for i in range(n_l):
            for m in range(n_l):
                acc = 0.0
                for k in range(n_k):
                    acc += G[k, i] * CG[k, m]
                ke[e, i, m] += acc
    return ke


@njit(cache=True, nogil=True)
def block_jacobian(Hc, ci, cj):
    """J = det F, F^-T (e, q, 3, 3) and d2J/dF2 on the section's components (e, q, c, c) of a
    block F = I + H, its components (ci, cj) those of assembly.gradient.components (00, 01, 10,
    11 and, in axisymmetry, the hoop 22).

    d2J/dF_ij dF_kl = J (F^-T_ij F^-T_kl - F^-T_kj F^-T_il) (kinematics.FiniteStrain.theta)."""
    n_e, n_q, n_c = Hc.shape
    J = np.empty((n_e, n_q))
    FinvT = np.zeros((n_e, n_q, 3, 3))
    d2J = np.empty((n_e, n_q, n_c, n_c))
    Fi = np.zeros((3, 3))
    for e in range(n_e):
        for q in range(n_q):
            f00, f01 = 1.0 + Hc[e, q, 0], Hc[e, q, 1]
            f10, f11 = Hc[e, q, 2], 1.0 + Hc[e, q, 3]
            f3 = 1.0 + Hc[e, q, 4] if n_c == 5 else 1.0
            d2 = f00 * f11 - f01 * f10
            j = d2 * f3
            # F^-T: the transpose of the adjugate inverse of the 2x2 block, and 1 / f3
            Fi[0, 0], Fi[1, 0], Fi[0, 1], Fi[1, 1] = f11 / d2, -f01 / d2, -f10 / d2, f00 / d2
            Fi[2, 2] = 1.0 / f3
            J[e, q] = j
            FinvT[e, q] = Fi
            for a in range(n_c):
                for b in range(n_c):
                    d2J[e, q, a, b] = j * (Fi[ci[a], cj[a]] * Fi[ci[b], cj[b]]
                                           - Fi[ci[b], cj[a]] * Fi[ci[a], cj[b]])
    return J, FinvT, d2J


@njit(cache=True, nogil=True)
def jacobian_3d(H):
    """J = det F, F^-T (e, q, 3, 3) and d2J/dF2 (e, q, 9, 9) on [3i+j, 3k+l] for F = I + H in 3D
    (kinematics.FiniteStrain.theta): d2J/dF_ij dF_kl = J (F^-T_ij F^-T_kl - F^-T_kj F^-T_il)."""
    n_e, n_q = H.shape[:2]
    J = np.empty((n_e, n_q))
    FinvT = np.empty((n_e, n_q, 3, 3))
    d2J = np.empty((n_e, n_q, 9, 9))
    F = np.empty((3, 3))
    Fi = np.empty((3, 3))
    for e in range(n_e):
        for q in range(n_q):
            for i in range(3):
                for j in range(3):
                    F[i, j] = H[e, q, i, j] + (1.0 if i == j else 0.0)
            det = inv3(F, Fi)
            G = FinvT[e, q]
            for i in range(3):
                for j in range(3):
                    G[i, j] = Fi[j, i]
            J[e, q] = det
            for a in range(9):
                i, j = a // 3, a % 3
                for b in range(9):
                    k, m = b // 3, b % 3
                    d2J[e, q, a, b] = det * (G[i, j] * G[k, m] - G[k, j] * G[i, m])
    return J, FinvT, d2J


@njit(cache=True, nogil=True)
def stiffness_3d(G, A, dV):
    """k_(a i),(b k) = sum_q sum_jl G_eqaj A_eq(ij)(kl) G_eqbl dV_eq: the sum of ``stiffness``
    for the 3D operator, whose B has one non-zero block per dof (H_ij = sum_a G_aj u_ai, G the
    shape-function gradients), so the zeros are never visited: about a third of the
    multiplications of the general loop for H8, a sixth for H27."""
    n_e, n_q, n_a, _ = G.shape
    out = np.zeros((n_e, 3 * n_a, 3 * n_a))
    T = np.empty((n_a, 3, 3, 3))
    for e in range(n_e):
        for q in range(n_q):
            w = dV[e, q]
            for a in range(n_a):
                for i in range(3):
                    for k in range(3):
                        for m in range(3):
                            acc = 0.0
                            for j in range(3):
                                acc += G[e, q, a, j] * A[e, q, 3 * i + j, 3 * k + m]
                            T[a, i, k, m] = acc * w
            for a in range(n_a):
                for i in range(3):
                    r = 3 * a + i
                    for b in range(n_a):
                        g0, g1, g2 = G[e, q, b, 0], G[e, q, b, 1], G[e, q, b, 2]
                        for k in range(3):
                            out[e, r, 3 * b + k] += (T[a, i, k, 0] * g0 + T[a, i, k, 1] * g1
                                                     + T[a, i, k, 2] * g2)
    return out
