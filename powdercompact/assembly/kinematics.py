"""Small- and finite-strain kinematics: what the material sees and the volume measure theta.

The volumetric energy U(theta) is written on theta = tr(eps) (small strain) or theta = J
(finite strain); the element needs theta, dtheta/dH and d2theta/dH2 at each point.
"""

from __future__ import annotations

import numpy as np

from powdercompact.assembly import compiled
from powdercompact.assembly.gradient import components, reduce2
from powdercompact.materials.section import SECTION_COMPONENTS, block_inv_det

I3 = np.eye(3)


class SmallStrain:
    """Infinitesimal strain eps = sym(H); theta = tr H; no geometric stiffness."""

    name = "small"
    finite = False

    def __init__(self, section=None, reduced=True, fast=False):
        self.section = section  # reduced and fast: the finite-strain options, nothing here

    def update(self, material, H, state):
        eps = 0.5 * (H + np.swapaxes(H, -1, -2))
        return material.update_small(eps, state)

    def theta(self, H, section):
        """theta (e,q), dtheta/dH (e,q,3,3), d2theta/dH2 (None: it vanishes)."""
        return np.trace(H, axis1=-2, axis2=-1), np.broadcast_to(I3, H.shape), None


class FiniteStrain:
    """Total Lagrangian: F = I + H, theta = J = det F.

    In axisymmetry and plane strain F is a 2x2 block plus the hoop component: the material's
    ``update_section`` (when it has one) and the closed-form block inverse serve it
    (materials.section); ``reduced=False`` keeps the general 3x3 path (the reference).
    ``fast``: J and its derivatives on the blocks by a compiled loop (assembly.compiled); in 3D
    (no blocks) J and the material update by the compiled 3x3 loops (assembly.compiled,
    materials.j2_3d_compiled), the numpy forms staying the reference.
    """

    name = "finite"
    finite = True

    def __init__(self, section=None, reduced=True, fast=False):
        self.section = section
        self.reduced = reduced and section in SECTION_COMPONENTS
        self.fast = fast and (self.reduced or section == "3d")

    def update(self, material, H, state):
        if self.fast and getattr(material, "compiled_section_update", False):
            return material.update_section_compiled(I3 + H, state, self.section)
        if self.reduced and hasattr(material, "update_section"):
            return material.update_section(I3 + H, state, self.section)
        return material.update_finite(I3 + H, state)

    def theta(self, H, section):
        """J, dJ/dF = J F^-T (e,q,3,3) and d2J/dF2 in the section's components (e,q,c,c).

        d2J/dF_ij dF_kl = J (F^-T_ij F^-T_kl - F^-T_kj F^-T_il): the derivative of dJ/dF = J F^-T.
        """
        if self.fast and section == "3d":
            J, FinvT, d2J = compiled.jacobian_3d(np.ascontiguousarray(H))
            return J, J[..., None, None] * FinvT, d2J
        if self.fast:
            Hc = np.ascontiguousarray(reduce2(H, section))
            J, FinvT, d2J = compiled.block_jacobian(Hc, *components(section))
            return J, J[..., None, None] * FinvT, d2J
        F = I3 + H
        if self.reduced:
            Finv, J = block_inv_det(F)
        else:
            Finv, J = np.linalg.inv(F), np.linalg.det(F)
        FinvT = np.swapaxes(Finv, -1, -2)
        dJ = J[..., None, None] * FinvT
        ci, cj = components(section)
        n_c = len(ci)
        # Gathers on the flattened last axes (np.take is much faster than 2-d fancy indexing).
        flat = FinvT.reshape(FinvT.shape[:-2] + (9,))
        Fc = np.take(flat, 3 * ci + cj, axis=-1)  # (e, q, c)
        shape = flat.shape[:-1] + (n_c, n_c)
        rows = np.take(flat, (3 * ci[None, :] + cj[:, None]).ravel(), axis=-1)  # F^-T[ci_b, cj_a]
        cols = np.take(flat, (3 * ci[:, None] + cj[None, :]).ravel(), axis=-1)  # F^-T[ci_a, cj_b]
        cross = rows.reshape(shape) * cols.reshape(shape)
        d2J = J[..., None, None] * (Fc[..., :, None] * Fc[..., None, :] - cross)
        return J, dJ, d2J


KINEMATICS = {"small": SmallStrain, "finite": FiniteStrain}
