"""Displacement-gradient operator B with H_iJ = sum_{a,d} B[e,q,a,d,i,J] u[e,a,d].

Axisymmetric (r, z, theta): H_rr = du_r/dR, H_rz = du_r/dZ, H_zr = du_z/dR, H_zz = du_z/dZ and the
hoop term H_tt = u_r / R; plane strain drops the hoop term. The entries come from the sympy
derivation in powdercompact.elements.derive (``gradient_entries``).
"""

from __future__ import annotations

import numpy as np

from powdercompact.elements.generated import gradient_entries


def gradient_operator(geom) -> np.ndarray:
    """B (e, q, a, d, 3, 3) for the geometry's section."""
    n_e, n_q, n_a, _ = geom.dNdX.shape
    B = np.zeros((n_e, n_q, n_a, 2, 3, 3))
    N = np.broadcast_to(geom.N[None], (n_e, n_q, n_a))
    R = geom.R[..., None]  # (e, q, 1)
    terms = {"N": N, "dNdR": geom.dNdX[..., 0], "dNdZ": geom.dNdX[..., 1], "N/R": N / R}
    for d, i, j, kind in gradient_entries(geom.section):
        B[:, :, :, d, i, j] = terms[kind]
    return B


def displacement_gradient(B: np.ndarray, ue: np.ndarray) -> np.ndarray:
    """H (e, q, 3, 3) from element displacements ue (e, a, 2)."""
    return np.einsum("eqadij,ead->eqij", B, ue, optimize=True)
