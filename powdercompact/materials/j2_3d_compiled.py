"""The finite-strain J2 update in 3D (j2_finite.J2.update_finite) as one compiled loop over the
points.

The same four steps of Box 14.3 (de Souza Neto, Peric & Owen 2008) on full 3x3 tensors, term for
term: the spectral log strain and its Daleckii-Krein derivative, the radial return, the
exponential-map plastic update and the pull-back dP/dF, with every intermediate a 3x3 or 9x9
scratch matrix of its point. The numpy path makes some thirty (points, 3, 3, 3, 3) temporaries
per call and batches 3x3 eigen problems and inverses through LAPACK one matrix at a time; on
the 3D cell it was half the evaluation (docs/performance.md, "The 3D cell"). The numpy path
stays the reference; tests/test_materials_compiled_3d.py checks the two agree to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

PAIRS_A = np.array([0, 0, 0, 1, 1, 2])  # tensors._PAIRS: (a, b) with a <= b
PAIRS_B = np.array([0, 1, 2, 1, 2, 2])


@njit(cache=True, nogil=True)
def _inv3(F, out):
    """out = F^-1 by the adjugate; returns det F."""
    c00 = F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1]
    c01 = F[1, 2] * F[2, 0] - F[1, 0] * F[2, 2]
    c02 = F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]
    det = F[0, 0] * c00 + F[0, 1] * c01 + F[0, 2] * c02
    out[0, 0], out[1, 0], out[2, 0] = c00 / det, c01 / det, c02 / det
    out[0, 1] = (F[0, 2] * F[2, 1] - F[0, 1] * F[2, 2]) / det
    out[1, 1] = (F[0, 0] * F[2, 2] - F[0, 2] * F[2, 0]) / det
    out[2, 1] = (F[0, 1] * F[2, 0] - F[0, 0] * F[2, 1]) / det
    out[0, 2] = (F[0, 1] * F[1, 2] - F[0, 2] * F[1, 1]) / det
    out[1, 2] = (F[0, 2] * F[1, 0] - F[0, 0] * F[1, 2]) / det
    out[2, 2] = (F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]) / det
    return det


@njit(cache=True, nogil=True)
def _log_dd(la, lb):
    """(ln la - ln lb)/(la - lb) as tensors.log_divided_difference: 2/s atanh(r)/r."""
    s = la + lb
    r = (la - lb) / s
    if r == 0.0:
        return 2.0 / s
    return 2.0 / s * (math.atanh(r) / r)


@njit(cache=True, nogil=True)
def _dev_projector(out):
    """I_dev as a 9x9 matrix on [3i+j, 3k+l] (tensors.I4_DEV)."""
    for i in range(3):
        for j in range(3):
            for k in range(3):
                for m in range(3):
                    v = 0.5 * ((1.0 if (i == k and j == m) else 0.0)
                               + (1.0 if (i == m and j == k) else 0.0))
                    if i == j and k == m:
                        v -= 1.0 / 3.0
                    out[3 * i + j, 3 * k + m] = v


@njit(cache=True, nogil=True)
def j2_3d_update(F, Cp, alpha, G, H, sigma_y, tol):
    """(P_dev (n, 3, 3), dP/dF (n, 9, 9) on [3i+J, 3k+L], Cp^-1 (n, 3, 3), alpha (n)) from F and
    the state at n points, for the linear law sigma_y + H alpha."""
    n = F.shape[0]
    P = np.zeros((n, 3, 3))
    K = np.empty((n, 9, 9))
    Cn = Cp.copy()
    an = alpha.copy()
    Idev = np.empty((9, 9))
    _dev_projector(Idev)
    A = np.empty((3, 3))
    b = np.empty((3, 3))
    Fi = np.empty((3, 3))
    eps = np.empty((3, 3))
    st = np.empty((3, 3))
    S = np.empty((6, 9))
    Lg = np.empty((9, 9))
    D = np.empty((9, 9))
    C = np.empty((9, 9))
    dtau = np.empty((9, 9))
    be = np.empty((3, 3))
    M = np.empty((3, 3))
    for p in range(n):
        Fp = F[p]
        # 1. elastic predictor: A = F Cp^-1, b = A F^T, eigenpairs, eps = 1/2 ln b, L = dln b/db
        for i in range(3):
            for j in range(3):
                A[i, j] = Fp[i, 0] * Cp[p, 0, j] + Fp[i, 1] * Cp[p, 1, j] + Fp[i, 2] * Cp[p, 2, j]
        for i in range(3):
            for j in range(3):
                b[i, j] = A[i, 0] * Fp[j, 0] + A[i, 1] * Fp[j, 1] + A[i, 2] * Fp[j, 2]
        lam, v = np.linalg.eigh(b)  # v[:, a] is n_a
        for i in range(3):
            for j in range(3):
                acc = 0.0
                for a in range(3):
                    acc += math.log(lam[a]) * v[i, a] * v[j, a]
                eps[i, j] = 0.5 * acc
        for q in range(6):
            a, c = PAIRS_A[q], PAIRS_B[q]
            for i in range(3):
                for j in range(3):
                    S[q, 3 * i + j] = 0.5 * (v[i, a] * v[j, c] + v[j, a] * v[i, c])
        Lg[:] = 0.0
        for q in range(6):
            a, c = PAIRS_A[q], PAIRS_B[q]
            w = _log_dd(lam[a], lam[c]) * (1.0 if a == c else 2.0)
            for r in range(9):
                sw = S[q, r] * w
                for m in range(9):
                    Lg[r, m] += sw * S[q, m]
        # 2. radial return (j2_small.radial_return / scalar_return)
        tr = (eps[0, 0] + eps[1, 1] + eps[2, 2]) / 3.0
        ss = 0.0
        for i in range(3):
            for j in range(3):
                st[i, j] = 2.0 * G * (eps[i, j] - (tr if i == j else 0.0))
                ss += st[i, j] * st[i, j]
        q_tr = math.sqrt(1.5 * ss)
        ys = sigma_y + H * alpha[p]
        phi = q_tr - ys
        beta, bN, norm = 1.0, 0.0, 1.0
        plastic = phi > tol * ys
        if plastic:
            dg = phi / (3.0 * G + H)
            beta = 1.0 - 3.0 * G * dg / q_tr
            an[p] = alpha[p] + dg
            bN = 6.0 * G**2 * (dg / q_tr - 1.0 / (3.0 * G + H))
            norm = math.sqrt(2.0 / 3.0) * q_tr
        for r in range(9):
            nr = st[r // 3, r % 3] / norm
            for m in range(9):
                D[r, m] = bN * nr * (st[m // 3, m % 3] / norm) + 2.0 * G * beta * Idev[r, m]
        _inv3(Fp, Fi)
        # 3. plastic update: b_e = exp(2 eps_e) coaxial with b_trial, Cp^-1 = F^-1 b_e F^-T
        if plastic:
            e0, e1, e2 = 0.5 * math.log(lam[0]), 0.5 * math.log(lam[1]), 0.5 * math.log(lam[2])
            mean = (e0 + e1 + e2) / 3.0
            x0 = math.exp(2.0 * (mean + beta * (e0 - mean)))
            x1 = math.exp(2.0 * (mean + beta * (e1 - mean)))
            x2 = math.exp(2.0 * (mean + beta * (e2 - mean)))
            for i in range(3):
                for j in range(3):
                    be[i, j] = x0 * v[i, 0] * v[j, 0] + x1 * v[i, 1] * v[j, 1] + \
                        x2 * v[i, 2] * v[j, 2]
            for i in range(3):
                for j in range(3):
                    M[i, j] = Fi[i, 0] * be[0, j] + Fi[i, 1] * be[1, j] + Fi[i, 2] * be[2, j]
            for i in range(3):
                for j in range(3):
                    be[i, j] = M[i, 0] * Fi[j, 0] + M[i, 1] * Fi[j, 1] + M[i, 2] * Fi[j, 2]
            for i in range(3):
                for j in range(3):
                    M[i, j] = 0.5 * (be[i, j] + be[j, i])
            scale = np.cbrt(M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
                            - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
                            + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]))
            for i in range(3):
                for j in range(3):
                    Cn[p, i, j] = M[i, j] / scale
        # 4. P = tau F^-T (tau = beta s_trial); dtau = (D : L) A; dP = F^-1 dtau - P F^-1
        for i in range(3):
            for j in range(3):
                P[p, i, j] = beta * (st[i, 0] * Fi[j, 0] + st[i, 1] * Fi[j, 1]
                                     + st[i, 2] * Fi[j, 2])
        for r in range(9):
            for m in range(9):
                acc = 0.0
                for t in range(9):
                    acc += D[r, t] * Lg[t, m]
                C[r, m] = acc
        for r in range(9):  # dtau[ij, kL] = sum_n C[ij, kn] A[n, L]
            for k in range(3):
                for L_ in range(3):
                    dtau[r, 3 * k + L_] = (C[r, 3 * k] * A[0, L_] + C[r, 3 * k + 1] * A[1, L_]
                                           + C[r, 3 * k + 2] * A[2, L_])
        for i in range(3):
            for J in range(3):
                for m in range(9):
                    K[p, 3 * i + J, m] = (Fi[J, 0] * dtau[3 * i, m] + Fi[J, 1] * dtau[3 * i + 1, m]
                                          + Fi[J, 2] * dtau[3 * i + 2, m])
                for k in range(3):
                    for L_ in range(3):
                        K[p, 3 * i + J, 3 * k + L_] -= P[p, i, L_] * Fi[J, k]
    return P, K, Cn, an
