"""Reference geometry at quadrature points: shape functions, gradients, radius, volume weights."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SECTIONS = ("axisymmetric", "plane_strain", "3d")
DIMENSION = {"axisymmetric": 2, "plane_strain": 2, "3d": 3}


@dataclass(frozen=True)
class QuadratureGeometry:
    """Everything the kernels need about the reference configuration, computed once.

    N (q, a); dNdX (e, q, a, dim); R (e, q) the radius r of each point (x in plane strain and
    in 3d); dV (e, q) the reference volume weight: w det(J) 2 pi R in axisymmetry (full
    revolution), w det(J) per unit thickness in plane strain, w det(J) in 3d.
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
    def dim(self) -> int:
        """Number of reference coordinates (and displacement components): 2 or 3."""
        return self.dNdX.shape[-1]

    @property
    def shape(self) -> tuple[int, int]:
        return self.R.shape


def quadrature_geometry(nodes, cells, family, section, points=None, weights=None):
    """Map the family's reference shape functions onto every cell (isoparametric map)."""
    if section not in SECTIONS:
        raise ValueError(f"section must be one of {SECTIONS}, got {section!r}")
    if family.dim != DIMENSION[section]:
        raise ValueError(f"element family {family.name} is {family.dim}D but section "
                         f"{section!r} is {DIMENSION[section]}D; hexahedra go with section "
                         f"'3d', quadrilaterals and triangles with axisymmetric or plane_strain")
    if points is None:
        points, weights = family.quadrature()
    N = family.shape(points)  # (q, a)
    dNdxi = family.dshape(points)  # (q, a, 2)
    Xe = nodes[cells]  # (e, a, dim)
    J = np.einsum("eai,qaj->eqij", Xe, dNdxi)  # (e, q, dim, dim): dX_i/dxi_j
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
