"""The discrete mechanical system: mesh + material + kinematics + element formulation.

Assembles only what the scene asked for: small strain has no geometric terms, an elastic
material has no plastic state to update, a displacement-only element has no condensed block.
A hexahedral mesh (H8, H27) goes with section "3d": three displacement components a node, the
nine-component gradient and the material's general 3x3 path.
"""

from __future__ import annotations

import numpy as np

from powdercompact.assembly import compiled
from powdercompact.assembly.formulation import make_formulation
from powdercompact.assembly.geometry import quadrature_geometry
from powdercompact.assembly.gradient import displacement_gradient, gradient_operator, to_full
from powdercompact.assembly.kinematics import KINEMATICS
from powdercompact.assembly.sparse import SparsePattern, element_dofs
from powdercompact.elements import get_family


class MechanicalSystem:
    """Residual f_int(u) and consistent tangent K(u) for one mesh, from a converged state."""

    def __init__(self, mesh, material, *, section="axisymmetric", strain="finite",
                 pressure="none", reduced=True, fast=True):
        self.mesh = mesh
        self.material = material
        self.family = get_family(mesh.element)
        points, weights = self.family.quadrature()
        self.geom = quadrature_geometry(mesh.nodes, mesh.cells, self.family, section,
                                        points, weights)
        self.B = gradient_operator(self.geom)
        # reduced: the section's block algebra for the material (materials.section); False
        # keeps the general 3x3 path, the reference it is tested against.
        # fast: the element sums, J and (for the built-in J2) the material update by compiled
        # loops (assembly.compiled, materials.j2_section_compiled); False: the numpy forms.
        self.fast = fast
        self.kinematics = KINEMATICS[strain](section, reduced, fast)
        self.formulation = make_formulation(pressure, self.geom, points, fast)
        self.dim = self.geom.dim
        self.edofs = element_dofs(mesh.cells, self.dim)
        self.n_dofs = self.dim * len(mesh.nodes)
        self.pattern = SparsePattern(self.edofs, self.n_dofs)

    def initial_state(self) -> dict:
        return self.material.initial_state(self.geom.shape)

    def gradient(self, u: np.ndarray) -> np.ndarray:
        """H (e, q, 3, 3) for a global displacement vector u (n_dofs,)."""
        if self.fast:
            return to_full(compiled.gradient_components(self.B, u[self.edofs]), self.geom.section)
        return displacement_gradient(self.B, u[self.edofs], self.geom.section)

    def evaluate(self, u, state, tangent=True):
        """Return (f_int (n_dofs,), K csr or None, ElementResponse) at u from ``state``;
        dof dim n + d is component d of node n."""
        H = self.gradient(u)
        mat = self.kinematics.update(self.material, H, state)
        resp = self.formulation.response(self.B, H, mat, self.material, self.kinematics,
                                         tangent=tangent)
        f = self.pattern.vector(resp.fe)
        K = self.pattern.matrix(resp.ke) if tangent else None
        return f, K, resp
