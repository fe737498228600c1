"""Heckel's compaction equation, an empirical law for die compaction of metal powders.

    ln(1 / (1 - density)) = K P + A

Heckel (1961) found the densification pressure P linear in ln(1/(1 - density)) and K close to
1 / (3 sigma_y). Written as a pressure and with A fixed so that P = 0 at density_0:

    P / sigma_y = ln((1 - density_0) / (1 - density)) / k,   k = K sigma_y (default 1/3).

P is the applied die pressure (positive in compression), not a hydrostatic one, so the overlay
on Helle's eq. 9 (``Py_sy(density)``) is qualitative.
"""

from __future__ import annotations

import numpy as np

from powdercompact.comparators import ComparatorModel, quantity


class Heckel(ComparatorModel):
    """Heckel's law as P/sigma_y against density; parameters density_0 and k = K sigma_y."""

    name = "heckel"
    title = "Heckel: ln(1/(1 - density)) linear in pressure"
    reference = ("R. W. Heckel", "Transactions of the Metallurgical Society of AIME 221, 671",
                 1961)
    doi = "n/a"
    parameters = {"density_0": 0.64, "k": 1.0 / 3.0}
    validity = {"density": ("density_0", 0.95), "density_0": (0.0, 0.95, "()"),
                "k": (0.0, 10.0, "(]")}

    @quantity("Py_sy(density)")
    def pressure(self, density, *, density_0, k):
        """P / sigma_y = ln((1 - density_0) / (1 - density)) / k."""
        return np.log((1.0 - density_0) / (1.0 - density)) / k
