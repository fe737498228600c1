"""Reference geometry at quadrature points: shape functions, gradients, radius, volume weights."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SECTIONS = ("axisymmetric", "plane_strain")


@dataclass(frozen=True)
class QuadratureGeometry:
    """Everything the kernels need about the reference configuration, computed once.

    N (q, a); dNdX (e, q, a, 2); R (e, q) the radius r of each point (x in plane strain);
    dV (e, q) the reference volume weight: w det(J) 2 pi R in axisymmetry (full revolution),
    w det(J) per unit thickness in plane strain.
    """

    section: str
    N: np.ndarray
    dNdX: np.ndarray
    R: np.ndarray
    dV: np.ndarray

    @property
    def axisymmetric(self) -> bool:
        return self.section == "axisymmetric"

    @property
    def shape(self) -> tuple[int, int]:
        return self.R.shape


def quadrature_geometry(nodes, cells, family, section, points=None, weights=None):
    """Map the family's reference shape functions onto every cell (isoparametric map)."""
    if section not in SECTIONS:
        raise ValueError(f"section must be one of {SECTIONS}, got {section!r}")
    if points is None:
        points, weights = family.quadrature()
    N = family.shape(points)  # (q, a)
    dNdxi = family.dshape(points)  # (q, a, 2)
    Xe = nodes[cells]  # (e, a, 2)
    J = np.einsum("eai,qaj->eqij", Xe, dNdxi)  # (e, q, 2, 2): dX_i/dxi_j
    detJ = np.linalg.det(J)
    if np.any(detJ <= 0.0):
        bad = int(np.nonzero((detJ <= 0.0).any(axis=1))[0][0])
        raise ValueError(f"cell {bad} has a non-positive Jacobian at a quadrature point")
    dNdX = np.einsum("qaj,eqji->eqai", dNdxi, np.linalg.inv(J))
    R = np.einsum("qa,ea->eq", N, Xe[..., 0])
    dV = weights[None, :] * detJ
    if section == "axisymmetric":
        dV = dV * 2.0 * np.pi * R
    return QuadratureGeometry(section, N, dNdX, R, dV)
