"""Vectorised algebra of 3x3 tensors over any leading shape: A (..., 3, 3), C (..., 3, 3, 3, 3).

A fourth-order C acts on a second-order B as (C : B)_ij = C_ijkl B_kl. Isotropic functions of a
symmetric tensor and their derivatives use the spectral form and the Daleckii-Krein formula
(de Souza Neto, Peric & Owen 2008, appendix A; Miehe 1998 for the repeated-eigenvalue limit).
"""

from __future__ import annotations

import numpy as np

I2 = np.eye(3)
I4_SYM = 0.5 * (np.einsum("ik,jl->ijkl", I2, I2) + np.einsum("il,jk->ijkl", I2, I2))
I4_DEV = I4_SYM - np.einsum("ij,kl->ijkl", I2, I2) / 3.0
_PAIRS = np.triu_indices(3)  # (a, b) with a <= b
_PAIR_WEIGHT = np.where(_PAIRS[0] == _PAIRS[1], 1.0, 2.0)


def trace(A):
    return np.einsum("...ii->...", A)


def dev(A):
    """Deviatoric part A - tr(A) I / 3."""
    return A - trace(A)[..., None, None] / 3.0 * I2


def transpose(A):
    return np.swapaxes(A, -1, -2)


def ddot(A, B):
    """A : B = A_ij B_ij over the leading shape."""
    return np.einsum("...ij,...ij->...", A, B)


def dyad(A, B):
    """(A (x) B)_ijkl = A_ij B_kl."""
    return A[..., :, :, None, None] * B[..., None, None, :, :]


def ddot44(C, D):
    """(C : D)_ijkl = C_ijmn D_mnkl, as a batched 9x9 matrix product."""
    lead = np.broadcast_shapes(C.shape[:-4], D.shape[:-4])
    C9 = C.reshape(C.shape[:-4] + (9, 9))
    D9 = D.reshape(D.shape[:-4] + (9, 9))
    return np.matmul(C9, D9).reshape(lead + (3, 3, 3, 3))


def sym_eig(A):
    """Eigenvalues lam (..., 3), eigenvectors n (..., 3, 3) of symmetric A; n[..., :, a] is n_a."""
    return np.linalg.eigh(A)


def from_eig(f_lam, n):
    """sum_a f_lam[a] n_a n_a^T: the isotropic tensor function with principal values f_lam."""
    return np.matmul(n * f_lam[..., None, :], transpose(n))


def _ratio_at_zero_one(g, x):
    """g(x)/x with the limit 1 at x = 0 (g odd, g'(0) = 1, accurate near 0: atanh, sinh)."""
    zero = x == 0.0
    safe = np.where(zero, 0.5, x)
    return np.where(zero, 1.0, g(safe) / safe)


def log_divided_difference(lam):
    """f^[1]_ab = (ln lam_a - ln lam_b)/(lam_a - lam_b), f'(lam) = 1/lam when they coincide.

    Written as (2/(lam_a + lam_b)) atanh(r)/r with r = (lam_a - lam_b)/(lam_a + lam_b), since
    ln(lam_a/lam_b) = 2 atanh(r): no cancellation for near-equal eigenvalues, exactly symmetric.
    """
    s = lam[..., :, None] + lam[..., None, :]
    r = (lam[..., :, None] - lam[..., None, :]) / s
    return 2.0 / s * _ratio_at_zero_one(np.arctanh, r)


def exp_divided_difference(lam):
    """f^[1]_ab = (exp lam_a - exp lam_b)/(lam_a - lam_b) = exp(m) sinh(h)/h.

    m = (lam_a + lam_b)/2, h = (lam_a - lam_b)/2: no cancellation, exactly symmetric,
    exp(lam) at h = 0.
    """
    m = 0.5 * (lam[..., :, None] + lam[..., None, :])
    h = 0.5 * (lam[..., :, None] - lam[..., None, :])
    return np.exp(m) * _ratio_at_zero_one(np.sinh, h)


def eig_derivative(f1, n):
    """d f(A)/dA (..., 3, 3, 3, 3) for symmetric A = sum lam_a n_a n_a^T (Daleckii-Krein).

    df(A) = sum_ab f^[1]_ab (n_a n_a^T) dA (n_b n_b^T) on symmetric dA; with f^[1] symmetric this
    is D = sum_ab f1_ab S^ab (x) S^ab, S^ab = sym(n_a n_b^T): minor-symmetric by construction,
    summed over the 6 pairs a <= b (weight 2 off the diagonal). f1: divided differences (..., 3, 3).
    """
    a, b = _PAIRS
    nT = transpose(n)  # (..., a, i): row a is n_a
    S = nT[..., a, :, None] * nT[..., b, None, :]  # (..., 6, 3, 3)
    S = (0.5 * (S + transpose(S))).reshape(n.shape[:-2] + (6, 9))
    w = f1[..., a, b] * _PAIR_WEIGHT  # (..., 6)
    D = np.matmul(transpose(S) * w[..., None, :], S)  # (..., 9, 9)
    return D.reshape(n.shape[:-2] + (3, 3, 3, 3))


def sym_log(A):
    """ln A and d ln A / dA for symmetric positive definite A."""
    lam, n = sym_eig(A)
    return from_eig(np.log(lam), n), eig_derivative(log_divided_difference(lam), n)


def sym_exp(A):
    """exp A and d exp A / dA for symmetric A."""
    lam, n = sym_eig(A)
    return from_eig(np.exp(lam), n), eig_derivative(exp_divided_difference(lam), n)
