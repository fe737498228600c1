"""Fleck, Kuhn and McMeeking's yield surface for powder bonded by isolated contacts (eq. 15).

    phi = (sqrt(5) Sm / (3 P_y))^2 + (5 |S| / (18 P_y) + 2/3)^2 - 1 = 0,
    valid for density_0 <= density <= 0.9,

with Sm = (2 Sr + Sz)/3, S = Sz - Sr and P_y the hydrostatic yield pressure of eq. 9 (Helle et
al.), a positive magnitude. Derived for a random aggregate of rigid-perfectly-plastic spheres
with isolated contacts (Stage I). Consequences checked in the tests:

- S = 0 gives (5/9) (Sm/P_y)^2 = 5/9, i.e. Sm = -P_y on the compressive side;
- Sm = 0 gives |S| = (18/5)(1/3) P_y = 1.2 P_y;
- because |S| enters linearly, the surface has a corner at the hydrostatic point (-P_y, 0):
  there d|S|/d|Sm| = 3 on each branch instead of the vertical tangent of a smooth surface.
  The paper contrasts this corner with the FE surfaces' corner at the precompaction loading
  point (section 4.4).
"""

from __future__ import annotations

import numpy as np

from powdercompact.comparators import YieldSurfaceModel
from powdercompact_comparators.helle import helle_py_sy


class Fleck(YieldSurfaceModel):
    """Eq. 15 with P_y from eq. 9; parameter density_0 (default 0.64) enters through P_y."""

    name = "fleck"
    title = "Fleck, Kuhn & McMeeking: isolated contacts yield surface (eq. 15)"
    reference = ("N. A. Fleck, L. T. Kuhn and R. M. McMeeking",
                 "Journal of the Mechanics and Physics of Solids 40, 1139-1162", 1992)
    doi = "10.1016/0022-5096(92)90064-9"
    parameters = {"density_0": 0.64}
    validity = {"density": ("density_0", 0.9), "density_0": (0.0, 0.9, "()")}

    def yield_function(self, Sm_sy, S_sy, density, *, density_0=0.64):
        """Eq. 15, phi(Sm, S; density), stresses over sigma_y."""
        py = helle_py_sy(density, density_0)
        return (np.sqrt(5.0) * Sm_sy / (3.0 * py)) ** 2 + (
            5.0 * np.abs(S_sy) / (18.0 * py) + 2.0 / 3.0) ** 2 - 1.0

    def hydrostatic_sy(self, density, *, density_0=0.64):
        """P_y / sigma_y from eq. 9: eq. 15 at S = 0 is |Sm| = P_y."""
        return helle_py_sy(np.asarray(density, float), density_0)

    def deviatoric_sy(self, Sm_sy, density, *, density_0=0.64):
        """Eq. 15 solved for |S|: (18/5) P_y [(1 - 5 (Sm/P_y)^2 / 9)^(1/2) - 2/3], |Sm| <= P_y."""
        py = helle_py_sy(density, density_0)
        root = np.sqrt(np.maximum(1.0 - 5.0 * (Sm_sy / py) ** 2 / 9.0, 0.0)) - 2.0 / 3.0
        return np.where(root >= 0.0, 18.0 / 5.0 * py * root, np.nan)
