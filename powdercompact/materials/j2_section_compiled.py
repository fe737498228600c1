"""The J2 section update (j2_finite.J2.update_section) as one compiled loop over the points.

The same four steps of Box 14.3 (de Souza Neto, Peric & Owen 2008) on the blocks of
materials.section, for the linear law sigma_y + H alpha, with every intermediate a scalar or a
4x4/5x5 scratch matrix of its point: the numpy path makes about forty (points, ...) temporaries
per call, which at mesh level 3 cost more than the arithmetic. The numpy path stays the
reference; tests/test_materials_compiled.py checks the two agree to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from powdercompact.materials.small_compiled import log_dd

SQ2 = math.sqrt(2.0)


@njit(cache=True, nogil=True)
def _matmul(A, B, out):
    """out = A B for small matrices (BLAS calls cost more than the product at this size); the
    exact zeros of A (about half of T, R and C) are skipped, which leaves every sum the same."""
    out[:] = 0.0
    for i in range(A.shape[0]):
        for k in range(A.shape[1]):
            a = A[i, k]
            if a != 0.0:
                for j in range(B.shape[1]):
                    out[i, j] += a * B[k, j]


@njit(cache=True, nogil=True)
def j2_section_update(F, Cp, alpha, G, H, sigma_y, tol, n_c):
    """(P_dev (n, 3, 3), dP/dF (n, n_c, n_c), Cp^-1 (n, 3, 3), alpha (n)) from F and the state
    at n points; n_c = 5 (axisymmetric) or 4 (plane strain) components of F."""
    n = F.shape[0]
    P = np.zeros((n, 3, 3))
    K = np.empty((n, n_c, n_c))
    Cn = Cp.copy()
    an = alpha.copy()
    C = np.zeros((4, 4))
    R = np.zeros((4, 4))
    T = np.zeros((5, 4))
    M = np.zeros((4, 5))
    L = np.zeros((5, 4))
    W = np.zeros((4, 5))
    V = np.zeros((4, 5))
    Kp = np.zeros((5, 5))
    Fi = np.zeros((2, 2))
    D3 = np.zeros((3, 3))
    lam = np.zeros(3)
    s = np.zeros(3)
    for p in range(n):
        f00, f01, f10, f11, f3 = F[p, 0, 0], F[p, 0, 1], F[p, 1, 0], F[p, 1, 1], F[p, 2, 2]
        c00, c01, c10, c11, c3 = Cp[p, 0, 0], Cp[p, 0, 1], Cp[p, 1, 0], Cp[p, 1, 1], Cp[p, 2, 2]
        # 1. elastic predictor: A = F Cp^-1, b = A F^T, its eigenpairs and log strains
        a00, a01 = f00 * c00 + f01 * c10, f00 * c01 + f01 * c11
        a10, a11 = f10 * c00 + f11 * c10, f10 * c01 + f11 * c11
        a3 = f3 * c3
        b00, b01 = a00 * f00 + a01 * f01, a00 * f10 + a01 * f11
        b10, b11 = a10 * f00 + a11 * f01, a10 * f10 + a11 * f11
        m, d, o = 0.5 * (b00 + b11), 0.5 * (b00 - b11), 0.5 * (b01 + b10)
        r = math.hypot(d, o)
        c2, s2 = (1.0, 0.0) if r == 0.0 else (d / r, o / r)
        lam[0], lam[1], lam[2] = m + r, m - r, a3 * f3
        e0, e1, e2 = 0.5 * math.log(lam[0]), 0.5 * math.log(lam[1]), 0.5 * math.log(lam[2])
        det = f00 * f11 - f01 * f10
        i00, i01, i10, i11, i3 = f11 / det, -f01 / det, -f10 / det, f00 / det, 1.0 / f3
        # 2. radial return on the principal values (j2_small.scalar_return)
        mean = (e0 + e1 + e2) / 3.0
        s[0], s[1], s[2] = 2.0 * G * (e0 - mean), 2.0 * G * (e1 - mean), 2.0 * G * (e2 - mean)
        q = math.sqrt(1.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]))
        ys = sigma_y + H * alpha[p]
        phi = q - ys
        beta, bN, norm = 1.0, 0.0, 1.0
        if phi > tol * ys:
            dg = phi / (3.0 * G + H)
            beta = 1.0 - 3.0 * G * dg / q
            an[p] = alpha[p] + dg
            bN = 6.0 * G**2 * (dg / q - 1.0 / (3.0 * G + H))
            norm = math.sqrt(2.0 / 3.0) * q
            # 3. plastic update: b_e = exp(2 eps_e) coaxial with b_trial, Cp^-1 = F^-1 b_e F^-T
            be0 = math.exp(2.0 * (mean + beta * (e0 - mean)))
            be1 = math.exp(2.0 * (mean + beta * (e1 - mean)))
            be2 = math.exp(2.0 * (mean + beta * (e2 - mean)))
            mb, hb = 0.5 * (be0 + be1), 0.5 * (be0 - be1)
            m00, m11, m01 = mb + hb * c2, mb - hb * c2, hb * s2
            t00, t01 = i00 * m00 + i01 * m01, i00 * m01 + i01 * m11
            t10, t11 = i10 * m00 + i11 * m01, i10 * m01 + i11 * m11
            q00, q01 = t00 * i00 + t01 * i01, t00 * i10 + t01 * i11
            q10, q11 = t10 * i00 + t11 * i01, t10 * i10 + t11 * i11
            q01 = q10 = 0.5 * (q01 + q10)
            q3 = be2 * i3**2
            scale = np.cbrt((q00 * q11 - q01 * q10) * q3)
            Cn[p, 0, 0], Cn[p, 0, 1], Cn[p, 1, 0] = q00 / scale, q01 / scale, q10 / scale
            Cn[p, 1, 1], Cn[p, 2, 2] = q11 / scale, q3 / scale
        shear = 2.0 * G * beta
        for a in range(3):
            for b in range(3):
                D3[a, b] = bN * (s[a] / norm) * (s[b] / norm) + shear * (
                    (1.0 if a == b else 0.0) - 1.0 / 3.0)
        # 4. stress P = tau F^-T and tangent T R C R^T M minus the geometric part
        tau0, tau1, tau2 = beta * s[0], beta * s[1], beta * s[2]
        mt, ht = 0.5 * (tau0 + tau1), 0.5 * (tau0 - tau1)
        x00, x11, x01 = mt + ht * c2, mt - ht * c2, ht * s2
        P[p, 0, 0], P[p, 0, 1] = x00 * i00 + x01 * i01, x00 * i10 + x01 * i11
        P[p, 1, 0], P[p, 1, 1] = x01 * i00 + x11 * i01, x01 * i10 + x11 * i11
        P[p, 2, 2] = tau2 * i3
        for a in range(2):
            for b in range(2):
                C[a, b] = D3[a, b] / lam[b]
            C[a, 3] = D3[a, 2] / lam[2]
            C[3, a] = D3[2, a] / lam[a]
        C[3, 3] = D3[2, 2] / lam[2]
        C[2, 2] = shear * log_dd(lam[0], lam[1])
        cc, ss, cs = 0.5 * (1.0 + c2), 0.5 * (1.0 - c2), s2 / SQ2
        R[0, 0], R[1, 0], R[2, 0] = cc, ss, cs
        R[0, 1], R[1, 1], R[2, 1] = ss, cc, -cs
        R[0, 2], R[1, 2], R[2, 2] = -cs, cs, c2
        R[3, 3] = 1.0
        h = 1.0 / SQ2
        T[0, 0], T[0, 2], T[1, 0], T[1, 2] = i00, h * i01, i10, h * i11
        T[2, 1], T[2, 2], T[3, 1], T[3, 2] = i01, h * i00, i11, h * i10
        T[4, 3] = i3
        hh = 0.5 * SQ2
        M[0, 0], M[0, 1], M[1, 2], M[1, 3] = a00, a01, a10, a11
        M[2, 0], M[2, 1], M[2, 2], M[2, 3] = hh * a10, hh * a11, hh * a00, hh * a01
        M[3, 4] = a3
        _matmul(T, R, L)
        _matmul(R.T, M, V)
        _matmul(C, V, W)
        _matmul(L, W, Kp)
        Fi[0, 0], Fi[0, 1], Fi[1, 0], Fi[1, 1] = i00, i01, i10, i11
        for i in range(2):
            for J in range(2):
                for k in range(2):
                    for L_ in range(2):
                        Kp[2 * i + J, 2 * k + L_] -= P[p, i, L_] * Fi[J, k]
        Kp[4, 4] -= P[p, 2, 2] * i3
        K[p] = Kp[:n_c, :n_c]
    return P, K, Cn, an
