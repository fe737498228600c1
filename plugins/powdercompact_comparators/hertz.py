"""Hertz's elastic contact of a sphere of radius R0 with a rigid flat (frictionless).

    a^3 = 3 P R0 / (4 E*),   1/E* = (1 - nu^2) / E,   delta = a^2 / R0,   p_mean = P / (pi a^2)

(Hertz 1882; e.g. Johnson, Contact Mechanics, 1985, ch. 4). P > 0 is the compressive contact
force, delta the approach of the flat towards the centre, so H = R0 - delta in the unit cell.
Elastic only: for sigma_y / E = 1e-3 and nu = 0.3 first yield (peak pressure 1.6 sigma_y) comes
at a/R0 ~ 2e-3, after which the FE contact grows faster. Half-space theory needs a << R0; we
declare a/R0 <= 0.1, i.e. P/(E R0^2) <= 1e-3 and H/R0 >= 0.99. The approach delta of a sphere
between two walls differs from the half-space one at relative order a/R0.
"""

from __future__ import annotations

import numpy as np

from powdercompact.comparators import ComparatorModel, quantity


class Hertz(ComparatorModel):
    """Elastic contact size and pressure; parameter nu (default 0.3, the paper's value)."""

    name = "hertz"
    title = "Hertz: elastic sphere on a rigid flat"
    reference = ("H. Hertz", "Journal fuer die reine und angewandte Mathematik 92, 156-171", 1882)
    doi = "n/a"
    parameters = {"nu": 0.3}
    validity = {"P_ER02": (0.0, 1e-3), "H_R0": (0.99, 1.0), "a_R0": (0.0, 0.1),
                "nu": (0.0, 0.5)}

    @quantity("a_R0(P_ER02)")
    def radius_from_force(self, P_ER02, *, nu):
        """a/R0 = [3 (1 - nu^2) P / (4 E R0^2)]^(1/3)."""
        return np.cbrt(0.75 * (1.0 - nu**2) * P_ER02)

    @quantity("a_R0(H_R0)")
    def radius_from_height(self, H_R0):
        """a/R0 = (1 - H/R0)^(1/2), from delta = a^2 / R0: half the plastic (eq. 8) value of a^2."""
        return np.sqrt(1.0 - H_R0)

    @quantity("pz_E(a_R0)")
    def mean_pressure(self, a_R0, *, nu):
        """p_mean / E = 4 (a/R0) / (3 pi (1 - nu^2)), i.e. P/(pi a^2) with the a^3 law."""
        return 4.0 * a_R0 / (3.0 * np.pi * (1.0 - nu**2))
