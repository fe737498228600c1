"""Helle, Easterling and Ashby's model of isostatic compaction of a dense random packing
(eqs. 9-12).

Each contact is taken to be a flat punch indenting a half-space (Prandtl's slip-line field,
contact pressure 3 sigma_y), the contacts grow as eq. 10 and their number as eq. 11; the
paper finds eq. 9 fair for density < 0.75 and too high above. Stage I only: eq. 9 states
density_0 <= density <= 0.9. density_0 is the initial (random dense packing) density, 0.64 in
the paper's Fig. 8(b); the unit cell itself starts at 2/3.
"""

from __future__ import annotations

import numpy as np

from powdercompact.comparators import ComparatorModel, quantity


def helle_py_sy(density, density_0):
    """Eq. 9: P_y / sigma_y = 3 density^2 (density - density_0) / (1 - density_0).

    P_y is the hydrostatic yield pressure, a positive magnitude (Sm = -P_y in compression).
    Shared by the Fleck model, whose eq. 15 is scaled by it.
    """
    return 3.0 * density**2 * (density - density_0) / (1.0 - density_0)


class Helle(ComparatorModel):
    """Eqs. 9-12 against relative density; parameter density_0 (default 0.64)."""

    name = "helle"
    title = "Helle, Easterling & Ashby: isostatic compaction, flat-punch contacts (eqs. 9-12)"
    reference = ("A. S. Helle, K. E. Easterling and M. F. Ashby",
                 "Acta Metallurgica 33, 2163-2174", 1985)
    doi = "10.1016/0001-6160(85)90177-7"
    parameters = {"density_0": 0.64}
    validity = {"density": ("density_0", 0.9), "density_0": (0.0, 0.9, "()")}

    @quantity("Py_sy(density)")
    def yield_pressure(self, density, *, density_0):
        """Eq. 9 (see ``helle_py_sy``)."""
        return helle_py_sy(density, density_0)

    @quantity("Ac_R02(density)")
    def contact_area(self, density, *, density_0):
        """Eq. 10: A_c / R0^2 = (pi/3) (density - density_0) / (1 - density_0), one contact."""
        return np.pi / 3.0 * (density - density_0) / (1.0 - density_0)

    @quantity("Z(density)")
    def coordination(self, density):
        """Eq. 11: Z = 12 density (12 contacts when fully dense)."""
        return 12.0 * density

    @quantity("As(density)")
    def specific_area(self, density, *, density_0):
        """Eq. 12: A_s = Z A_c / (4 pi R0^2) = density (density - density_0) / (1 - density_0)."""
        return density * (density - density_0) / (1.0 - density_0)
