"""The pieces every check uses: a table row, interpolation, and the minimum of pz_bar."""

from __future__ import annotations

import math

import numpy as np

from powdercompact.studies.minimum import EARLY, _median5, pz_minimum

__all__ = ["EARLY", "_at", "_median5", "_no_data", "_row", "pz_minimum"]



def _row(quantity, section, paper, ours="-", difference="-", bound="-", within=None,
         note="", value=None) -> dict:
    """One number the paper states. ``value``: our number(s) at full precision (a float or a
    tuple of floats, in the order ``ours`` shows them), compared between quick and full runs."""
    if value is not None:
        value = tuple(float(v) for v in np.atleast_1d(value))
    return {"quantity": quantity, "section": section, "paper": paper, "ours": ours,
            "difference": difference, "bound": bound, "within": within, "note": note,
            "value": value}


def _no_data(quantity, section, paper, bound, why) -> dict:
    return _row(quantity, section, paper, bound=bound, note=why)


def _at(x, y, x0) -> float:
    """y at x0 by linear interpolation (x increasing); NaN outside the data."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if not len(x) or x0 < x.min() or x0 > x.max():
        return math.nan
    order = np.argsort(x, kind="stable")
    return float(np.interp(x0, x[order], y[order]))
