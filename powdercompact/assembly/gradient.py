"""Displacement-gradient operator in the components of H that can be non-zero.

Axisymmetric (r, z, theta): H_rr = du_r/dR, H_rz = du_r/dZ, H_zr = du_z/dR, H_zz = du_z/dZ and the
hoop term H_tt = u_r / R; plane strain drops the hoop term; in 3d all nine H_ij = du_i/dX_j. The
entries come from the sympy derivation in powdercompact.elements.derive (``gradient_entries``).
Working on these 5 (or 4) components instead of all 9 keeps the 2D element kernels about 3x
cheaper.
"""

from __future__ import annotations

import functools

import numpy as np

from powdercompact.elements.generated import GRADIENT_COORDINATES, gradient_entries


@functools.cache
def components(section) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices (i, j) of the components of H that the section can make non-zero
    (found once per section: every evaluation indexes with them; the arrays are read-only)."""
    pairs = sorted({(i, j) for _, i, j, _ in gradient_entries(section)})
    ci, cj = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    ci.flags.writeable = cj.flags.writeable = False
    return ci, cj


def gradient_operator(geom) -> np.ndarray:
    """B (e, q, a*d, c): H_c = sum_l B[e, q, l, c] u_l, with l = dim a + d and c a component."""
    n_e, n_q, n_a, dim = geom.dNdX.shape
    ci, cj = components(geom.section)
    col = {(i, j): c for c, (i, j) in enumerate(zip(ci, cj, strict=True))}
    B = np.zeros((n_e, n_q, n_a, dim, len(ci)))
    terms = {f"dNd{x}": geom.dNdX[..., k]
             for k, x in enumerate(GRADIENT_COORDINATES[geom.section])}
    if geom.axisymmetric:
        N = np.broadcast_to(geom.N[None], (n_e, n_q, n_a))
        terms |= {"N": N, "N/R": N / geom.R[..., None]}
    for d, i, j, kind in gradient_entries(geom.section):
        B[:, :, :, d, col[(i, j)]] = terms[kind]
    return B.reshape(n_e, n_q, dim * n_a, len(ci))


def to_full(Hc, section) -> np.ndarray:
    """Scatter components (..., c) into full 3x3 tensors (..., 3, 3)."""
    ci, cj = components(section)
    H = np.zeros(Hc.shape[:-1] + (3, 3))
    H[..., ci, cj] = Hc
    return H


def reduce2(T, section) -> np.ndarray:
    """The section's components of a 2nd-order tensor (..., 3, 3) -> (..., c)."""
    ci, cj = components(section)
    return T[..., ci, cj]


def reduce4(A, section) -> np.ndarray:
    """The section's components of a 4th-order tensor (..., 3, 3, 3, 3) -> (..., c, c)."""
    ci, cj = components(section)
    return A[..., ci[:, None], cj[:, None], ci[None, :], cj[None, :]]


_PATHS: dict = {}


def contract(subscripts: str, *operands) -> np.ndarray:
    """np.einsum with numpy's optimal contraction path, found once per (subscripts, shapes):
    ``optimize=True`` searches it again on every call (about 40 % of the einsum time at mesh
    level 0). The same path gives the same operations, so the result is bitwise unchanged."""
    key = (subscripts, *(op.shape for op in operands))
    path = _PATHS.get(key)
    if path is None:
        path = _PATHS[key] = np.einsum_path(subscripts, *operands, optimize=True)[0]
    return np.einsum(subscripts, *operands, optimize=path)


def displacement_gradient(B, ue, section) -> np.ndarray:
    """H (e, q, 3, 3) from element displacements ue (e, a*d)."""
    return to_full(contract("eqlc,el->eqc", B, ue), section)
