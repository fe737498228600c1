"""Laptev and Ulyanov's contact radius for a sphere compressed between flat plates (eq. 8).

Assumption (paper, section 4.1.1): the free surface stays part of a sphere of radius Rs
centred on the particle's centre ("uniform radial expansion") and the volume is conserved.
The truncated sphere |z| <= H then has volume 2 pi H (Rs^2 - H^2 / 3) = (4/3) pi R0^3, so

    Rs^2 = (2/3) R0^3 / H + H^2 / 3,      a^2 = Rs^2 - H^2 = (2/3) (R0^3 / H) (1 - (H/R0)^3),

the second being eq. 8. Rs is also the mid-section radius R of the unit cell with no lateral
wall. The paper finds that eq. 8 over-predicts a for -Ez = -ln(H/R0) > 0.25.
"""

from __future__ import annotations

import numpy as np

from powdercompact.comparators import ComparatorModel, quantity


class Laptev(ComparatorModel):
    """Eq. 8: a/R0 and R/R0 against H/R0 for uniaxial compression; valid 0 < H/R0 <= 1."""

    name = "laptev"
    title = "Laptev & Ulyanov: spherical free surface, volume conserved (eq. 8)"
    reference = ("Laptev and Ulyanov", "Soviet Powder Metallurgy and Metal Ceramics", 1984)
    doi = "n/a"
    validity = {"H_R0": (0.0, 1.0, "(]")}

    @quantity("a_R0(H_R0)")
    def contact_radius(self, H_R0):
        """Eq. 8: a/R0 = [(2/3) (H/R0)^-1 (1 - (H/R0)^3)]^(1/2); a = 0 at H = R0."""
        return np.sqrt(2.0 / 3.0 / H_R0 * (1.0 - H_R0**3))

    @quantity("R_R0(H_R0)")
    def midsection_radius(self, H_R0):
        """R/R0 = [(2/3) (H/R0)^-1 + (H/R0)^2 / 3]^(1/2): eq. 8's sphere radius (docstring)."""
        return np.sqrt(2.0 / 3.0 / H_R0 + H_R0**2 / 3.0)
