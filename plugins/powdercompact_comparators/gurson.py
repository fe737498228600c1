"""Gurson's yield surface for a porous solid with isolated pores (eq. 16).

    phi_G = (2 f / density^2) [cosh(3 Sm / (2 sigma_y)) - 1] + (S / (sigma_y density))^2 - 1 = 0

with porosity f = 1 - density. Multiplying by density^2 = (1 - f)^2 gives Gurson's usual
(S/sigma_y)^2 + 2 f cosh(3 Sm / (2 sigma_y)) - 1 - f^2 = 0. Consequences checked in the tests:

- density = 1 (f = 0): |S| = sigma_y for every Sm, von Mises;
- Sm = 0: |S| = density sigma_y;
- S = 0: cosh(3 Sm / 2) = (1 + f^2) / (2 f), so |Sm| = (2/3) ln(1/f), i.e. on the compressive
  side Sm / sigma_y = (2/3) ln(1 - density) (negative), with a vertical tangent (no corner).

The model assumes isolated pores, the last stage of compaction; we declare it valid for
0.9 <= density <= 1. The paper also draws it at 0.7 and 0.8 (Fig. 16): pass extrapolate=True.
"""

from __future__ import annotations

import numpy as np

from powdercompact.comparators import YieldSurfaceModel


class Gurson(YieldSurfaceModel):
    """Eq. 16 with f = 1 - density; no parameters."""

    name = "gurson"
    title = "Gurson: porous solid with isolated pores (eq. 16)"
    reference = ("A. L. Gurson",
                 "Journal of Engineering Materials and Technology 99, 2-15", 1977)
    doi = "10.1115/1.3443401"
    validity = {"density": (0.9, 1.0)}

    def yield_function(self, Sm_sy, S_sy, density):
        """Eq. 16, phi_G(Sm, S; density), stresses over sigma_y."""
        f = 1.0 - density
        return 2.0 * f / density**2 * (np.cosh(1.5 * Sm_sy) - 1.0) + (S_sy / density) ** 2 - 1.0

    def hydrostatic_sy(self, density):
        """Eq. 16 at S = 0: P / sigma_y = (2/3) ln(1 / (1 - density)); infinite at density 1."""
        with np.errstate(divide="ignore"):
            return -2.0 / 3.0 * np.log(1.0 - np.asarray(density, float))

    def deviatoric_sy(self, Sm_sy, density):
        """Eq. 16 solved for |S|: [density^2 - 2 f (cosh(3 Sm / 2) - 1)]^(1/2), NaN if < 0."""
        square = density**2 - 2.0 * (1.0 - density) * (np.cosh(1.5 * Sm_sy) - 1.0)
        return np.where(square >= 0.0, np.sqrt(np.maximum(square, 0.0)), np.nan)
