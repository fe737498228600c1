"""Small- and finite-strain kinematics: what the material sees and the volume measure theta.

The volumetric energy U(theta) is written on theta = tr(eps) (small strain) or theta = J
(finite strain); the element needs theta, dtheta/dH and d2theta/dH2 at each point.
"""

from __future__ import annotations

import numpy as np

I3 = np.eye(3)


class SmallStrain:
    """Infinitesimal strain eps = sym(H); theta = tr H; no geometric stiffness."""

    name = "small"
    finite = False

    def update(self, material, H, state):
        eps = 0.5 * (H + np.swapaxes(H, -1, -2))
        return material.update_small(eps, state)

    def theta(self, H):
        """theta (e,q), dtheta/dH (e,q,3,3), d2theta/dH2 (None: it vanishes)."""
        return np.trace(H, axis1=-2, axis2=-1), np.broadcast_to(I3, H.shape), None


class FiniteStrain:
    """Total Lagrangian: F = I + H, theta = J = det F."""

    name = "finite"
    finite = True

    def update(self, material, H, state):
        return material.update_finite(I3 + H, state)

    def theta(self, H):
        """J, dJ/dF = J F^-T and d2J/dF2 = J (F^-T (x) F^-T - F^-T [x] F^-1) (Bonet & Wood 2.?)."""
        F = I3 + H
        J = np.linalg.det(F)
        FinvT = np.swapaxes(np.linalg.inv(F), -1, -2)
        dJ = J[..., None, None] * FinvT
        d2J = J[..., None, None, None, None] * (
            np.einsum("...ij,...kl->...ijkl", FinvT, FinvT)
            - np.einsum("...il,...kj->...ijkl", FinvT, FinvT)
        )
        return J, dJ, d2J


KINEMATICS = {"small": SmallStrain, "finite": FiniteStrain}
