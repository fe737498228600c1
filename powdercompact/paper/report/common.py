"""The pieces every check uses: a table row, interpolation, and the minimum of pz_bar."""

from __future__ import annotations

import math

import numpy as np

EARLY = 0.01  # -Ez past the initial fall of pz from the elastic contact (sec. 4.1.2)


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


def _median5(y: np.ndarray) -> np.ndarray:
    """Running median of 5 (3 at the ends): the contact grows node by node, and pz_bar has a
    saw-tooth of that period on a coarse mesh whose teeth are not the curve's minimum."""
    if len(y) < 5:
        return y
    pad = np.r_[y[0], y[0], y, y[-1], y[-1]]
    return np.median(np.lib.stride_tricks.sliding_window_view(pad, 5), axis=1)


def pz_minimum(c, after: float = EARLY, rise: float = 0.005):
    """(min pz_bar/sigma_y, -Ez there, turned?) over -Ez >= ``after``, on the running median
    of 5 increments. ``turned`` is True when the curve rises after the minimum by more than
    ``rise`` (relative) by the end of the run: a minimum, not a curve still falling."""
    x, pz = -c["Ez"], c["pz_sy"]
    idx = np.nonzero((x >= after) & np.isfinite(pz))[0]
    if not len(idx):
        return None
    smooth = _median5(pz[idx])
    i = int(np.argmin(smooth))
    turned = bool(np.max(smooth[i:]) > smooth[i] * (1 + rise))
    return float(smooth[i]), float(x[idx[i]]), turned
