"""The saw-tooth of a contact measure's history, measured: wobble and the largest row-to-row jump.

Wobble (docs/theory.md section 9, "The wobble, measured"): the largest relative deviation of a
history value from a local quadratic fit over -Ez +- 0.025 (at least 5 rows), over the rows
with 0.03 <= -Ez <= 0.48. The fit is by least squares through every row in the window, the row
itself included; the deviation is relative to the fit's value at the row.
"""

from __future__ import annotations

import numpy as np

HALF_WIDTH = 0.025  # half the window of the local fit, in -Ez
SPAN = (0.03, 0.48)  # the rows measured, in -Ez
MIN_ROWS = 5  # a window with fewer rows is skipped (too few for a quadratic to mean anything)


def wobble(x, y, half_width=HALF_WIDTH, span=SPAN, min_rows=MIN_ROWS) -> float:
    """Largest |y_i - q_i(x_i)| / |q_i(x_i)| over the rows with x_i in ``span``, q_i the
    quadratic least-squares fit of (x, y) over |x - x_i| <= half_width. NaN rows are dropped;
    NaN when no row has a window of ``min_rows``."""
    dev, fit = deviations(x, y, half_width, span, min_rows)
    return float(np.max(np.abs(dev) / np.abs(fit))) if len(dev) else float("nan")


def deviations(x, y, half_width=HALF_WIDTH, span=SPAN, min_rows=MIN_ROWS):
    """(y_i - q_i(x_i), q_i(x_i)) over the rows of :func:`wobble`, as two arrays."""
    x, y = _finite_rows(x, y)
    dev, fit = [], []
    for xi, yi in zip(x, y, strict=True):
        if not span[0] <= xi <= span[1]:
            continue
        near = np.abs(x - xi) <= half_width
        if near.sum() < min_rows:
            continue
        c = np.polyfit(x[near] - xi, y[near], 2)  # centred: the fit's value at xi is c[2]
        dev.append(yi - c[2])
        fit.append(c[2])
    return np.asarray(dev), np.asarray(fit)


def trend_at(x, y, x0, half_width=HALF_WIDTH, samples=2001) -> float:
    """The value at x0 of the quadratic least-squares fit to the history (x, y), taken as
    linear between rows, over |x - x0| <= half_width (clipped to the rows' range): the curve
    without its saw-tooth, weighted by strain rather than by rows, so rows bunched at the contact
    events do not pull it. NaN rows are dropped."""
    x, y = _finite_rows(x, y)
    order = np.argsort(x)
    x, y = x[order], y[order]
    s = np.linspace(max(x0 - half_width, x[0]), min(x0 + half_width, x[-1]), samples)
    c = np.polyfit(s - x0, np.interp(s, x, y), 2)  # centred: the value at x0 is c[2]
    return float(c[2])


def _finite_rows(x, y):
    """(x, y) as float arrays without the rows where either is NaN or infinite."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    return x[ok], y[ok]


def largest_jump(x, y, span=SPAN) -> float:
    """Largest |y_(i+1) - y_i| / |y_i| between successive rows with both x in ``span``."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    inside = (x >= span[0]) & (x <= span[1]) & np.isfinite(y)
    pairs = inside[:-1] & inside[1:]
    if not pairs.any():
        return float("nan")
    return float(np.max(np.abs(np.diff(y))[pairs] / np.abs(y[:-1][pairs])))


MEASURES = ("pz_sy", "Sz_sy", "Sm_sy", "a_R0")  # the contact measures the targets name


def contact_wobble(columns, measures=MEASURES) -> dict:
    """The wobble of each of ``measures`` and the largest jump of pz_sy of a history (columns
    as read from history.csv), against -Ez."""
    x = -np.asarray(columns["Ez"], float)
    out = {k: wobble(x, columns[k]) for k in measures}
    out["pz_jump"] = largest_jump(x, columns["pz_sy"])
    return out
