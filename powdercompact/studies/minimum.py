"""The minimum of the contact pressure pz_bar along a history (paper, sec. 4.3.1), read on a
running median because the contact grows node by node and pz_bar has a saw-tooth of that period
on a coarse mesh."""

from __future__ import annotations

import numpy as np

EARLY = 0.01  # -Ez past the initial fall of pz from the elastic contact (sec. 4.1.2)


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
    x, pz = -np.asarray(c["Ez"], float), np.asarray(c["pz_sy"], float)
    idx = np.nonzero((x >= after) & np.isfinite(pz))[0]
    if not len(idx):
        return None
    smooth = _median5(pz[idx])
    i = int(np.argmin(smooth))
    turned = bool(np.max(smooth[i:]) > smooth[i] * (1 + rise))
    return float(smooth[i]), float(x[idx[i]]), turned
