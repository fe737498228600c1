"""Small- and finite-strain kinematics: what the material sees and the volume measure theta.

The volumetric energy U(theta) is written on theta = tr(eps) (small strain) or theta = J
(finite strain); the element needs theta, dtheta/dH and d2theta/dH2 at each point.
"""

from __future__ import annotations

import numpy as np

from powdercompact.assembly.gradient import components

I3 = np.eye(3)


class SmallStrain:
    """Infinitesimal strain eps = sym(H); theta = tr H; no geometric stiffness."""

    name = "small"
    finite = False

    def update(self, material, H, state):
        eps = 0.5 * (H + np.swapaxes(H, -1, -2))
        return material.update_small(eps, state)

    def theta(self, H, section):
        """theta (e,q), dtheta/dH (e,q,3,3), d2theta/dH2 (None: it vanishes)."""
        return np.trace(H, axis1=-2, axis2=-1), np.broadcast_to(I3, H.shape), None


class FiniteStrain:
    """Total Lagrangian: F = I + H, theta = J = det F."""

    name = "finite"
    finite = True

    def update(self, material, H, state):
        return material.update_finite(I3 + H, state)

    def theta(self, H, section):
        """J, dJ/dF = J F^-T (e,q,3,3) and d2J/dF2 in the section's components (e,q,c,c).

        d2J/dF_ij dF_kl = J (F^-T_ij F^-T_kl - F^-T_kj F^-T_il): the derivative of dJ/dF = J F^-T.
        """
        F = I3 + H
        J = np.linalg.det(F)
        FinvT = np.swapaxes(np.linalg.inv(F), -1, -2)
        dJ = J[..., None, None] * FinvT
        ci, cj = components(section)
        Fc = FinvT[..., ci, cj]  # (e, q, c)
        cross = FinvT[..., ci[None, :], cj[:, None]] * FinvT[..., ci[:, None], cj[None, :]]
        d2J = J[..., None, None] * (Fc[..., :, None] * Fc[..., None, :] - cross)
        return J, dJ, d2J


KINEMATICS = {"small": SmallStrain, "finite": FiniteStrain}
