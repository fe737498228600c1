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

from powdercompact.materials.small_compiled import inv3, log_dd
from powdercompact.materials.tensors import _PAIRS

PAIRS_A, PAIRS_B = _PAIRS  # (a, b) with a <= b


@njit(cache=True, nogil=True)
def _eigh3(A, lam, v):
    """Eigenvalues lam and eigenvectors v[:, a] of the symmetric 3x3 A by cyclic Jacobi
    rotations (Golub & Van Loan 2013, section 8.5) until the off-diagonal part is below round-off
    of the diagonal: LAPACK's call per point costs more than the whole update at this size.
    The order of the pairs is not sorted; nothing downstream depends on it."""
    a = A.copy()
    v[:] = 0.0
    for i in range(3):
        v[i, i] = 1.0
    for _ in range(50):
        off = a[0, 1] * a[0, 1] + a[0, 2] * a[0, 2] + a[1, 2] * a[1, 2]
        diag = a[0, 0] * a[0, 0] + a[1, 1] * a[1, 1] + a[2, 2] * a[2, 2]
        if off <= 1e-36 * diag or off == 0.0:
            break
        for p, q in ((0, 1), (0, 2), (1, 2)):
            apq = a[p, q]
            if apq == 0.0:
                continue
            theta = (a[q, q] - a[p, p]) / (2.0 * apq)
            t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
            c = 1.0 / math.sqrt(t * t + 1.0)
            s = t * c
            for k in range(3):  # a <- a J (columns p, q)
                akp, akq = a[k, p], a[k, q]
                a[k, p], a[k, q] = c * akp - s * akq, s * akp + c * akq
            for k in range(3):  # a <- J^T a (rows p, q)
                apk, aqk = a[p, k], a[q, k]
                a[p, k], a[q, k] = c * apk - s * aqk, s * apk + c * aqk
            a[p, q] = a[q, p] = 0.0
            for k in range(3):
                vkp, vkq = v[k, p], v[k, q]
                v[k, p], v[k, q] = c * vkp - s * vkq, s * vkp + c * vkq
    for i in range(3):
        lam[i] = a[i, i]


@njit(cache=True, nogil=True)
def j2_3d_update(F, Cp, alpha, G, H, sigma_y, tol):
    """(P_dev (n, 3, 3), dP/dF (n, 9, 9) on [3i+J, 3k+L], Cp^-1 (n, 3, 3), alpha (n)) from F and
    the state at n points, for the linear law sigma_y + H alpha."""
    n = F.shape[0]
    P = np.zeros((n, 3, 3))
    K = np.empty((n, 9, 9))
    Cn = Cp.copy()
    an = alpha.copy()
    A = np.empty((3, 3))
    b = np.empty((3, 3))
    Fi = np.empty((3, 3))
    eps = np.empty((3, 3))
    st = np.empty((3, 3))
    S = np.empty((6, 9))
    Lg = np.empty((9, 9))
    trL = np.empty(9)
    NL = np.empty(9)
    C = np.empty((9, 9))
    dtau = np.empty((9, 9))
    be = np.empty((3, 3))
    M = np.empty((3, 3))
    lam = np.empty(3)
    v = np.empty((3, 3))
    for p in range(n):
        Fp = F[p]
        # 1. elastic predictor: A = F Cp^-1, b = A F^T, eigenpairs, eps = 1/2 ln b, L = dln b/db
        for i in range(3):
            for j in range(3):
                A[i, j] = Fp[i, 0] * Cp[p, 0, j] + Fp[i, 1] * Cp[p, 1, j] + Fp[i, 2] * Cp[p, 2, j]
        for i in range(3):
            for j in range(3):
                b[i, j] = A[i, 0] * Fp[j, 0] + A[i, 1] * Fp[j, 1] + A[i, 2] * Fp[j, 2]
        _eigh3(b, lam, v)  # v[:, a] is n_a
        ln0, ln1, ln2 = math.log(lam[0]), math.log(lam[1]), math.log(lam[2])
        for i in range(3):
            for j in range(3):
                acc = 0.0
                acc += ln0 * v[i, 0] * v[j, 0]
                acc += ln1 * v[i, 1] * v[j, 1]
                acc += ln2 * v[i, 2] * v[j, 2]
                eps[i, j] = 0.5 * acc
        for q in range(6):
            a, c = PAIRS_A[q], PAIRS_B[q]
            for i in range(3):
                for j in range(3):
                    S[q, 3 * i + j] = 0.5 * (v[i, a] * v[j, c] + v[j, a] * v[i, c])
        Lg[:] = 0.0
        for q in range(6):
            a, c = PAIRS_A[q], PAIRS_B[q]
            w = log_dd(lam[a], lam[c]) * (1.0 if a == c else 2.0)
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
        inv3(Fp, Fi)
        # 3. plastic update: b_e = exp(2 eps_e) coaxial with b_trial, Cp^-1 = F^-1 b_e F^-T
        if plastic:
            e0, e1, e2 = 0.5 * ln0, 0.5 * ln1, 0.5 * ln2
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
        # C = D : L with D = 2G beta I_dev + bN N (x) N (j2_small.radial_return): since L is
        # minor-symmetric, I_dev : L = L - 1/3 I (x) (I : L), so no 9x9 product is needed
        for m in range(9):
            trL[m] = Lg[0, m] + Lg[4, m] + Lg[8, m]
            acc = 0.0
            for t in range(9):
                acc += st[t // 3, t % 3] * Lg[t, m]
            NL[m] = acc / norm
        for r in range(9):
            nr = bN * st[r // 3, r % 3] / norm
            dr = 1.0 / 3.0 if r % 4 == 0 else 0.0  # r = 0, 4, 8: the diagonal of I
            for m in range(9):
                C[r, m] = 2.0 * G * beta * (Lg[r, m] - dr * trL[m]) + nr * NL[m]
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
