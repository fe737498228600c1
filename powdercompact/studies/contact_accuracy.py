"""pz, Sz and a at the strains issue 11 names against their mesh-converged values.

The histories of one scene on three or more meshes refined by 2 (coarse to fine) are read at
-Ez = 0.05, 0.1, 0.2, 0.3, 0.5 (``convergence.quantities``) and each quantity is extrapolated
over the three finest (``richardson.richardson``, Q4's formal order 1: docs/accuracy.md, "The
estimator"). The finest mesh's error is stated two ways: its distance to the extrapolated value
and its grid convergence index (the error band, which also covers the extrapolation's own
uncertainty); "within 1 %" is claimed only where the band is (docs/theory.md section 9,
"Accuracy against the mesh-converged values").
"""

from __future__ import annotations

import math

import numpy as np

from powdercompact.studies.convergence import FORMAL_ORDER, quantities
from powdercompact.studies.richardson import richardson
from powdercompact.studies.wobble import trend_at

STRAINS = (0.05, 0.1, 0.2, 0.3, 0.5)  # -Ez where the quantities are read (issue 11)
COLUMNS = ("pz_sy", "Sz_sy", "a_R0")


def points() -> dict:
    """The read points in the form ``convergence.quantities`` takes."""
    return {"Ez": [-s for s in STRAINS]}


def accuracy(histories, element: str = "Q4", trend: bool = False) -> list[dict]:
    """One row per column and strain: the values coarse to fine, the estimate's behaviour and
    observed order, the extrapolated value, the finest value's distance to it (``distance``)
    and its relative error band (``band``); ``histories`` coarse to fine, refined by 2.
    ``trend``: each value read from the history's local fit (:func:`~.wobble.trend_at`)
    instead of its rows."""
    read = [_trends(h) if trend else quantities(h, points()) for h in histories]
    rows = []
    for column in COLUMNS:
        for s in STRAINS:
            key = f"{column}@Ez={-s:g}"
            est = richardson([q[key] for q in read], 2.0, FORMAL_ORDER[element])
            f1, ext = est.values[-1], est.extrapolated
            rows.append({"column": column, "strain": s, "values": est.values,
                         "behaviour": est.behaviour, "order": est.order, "extrapolated": ext,
                         "distance": abs(f1 - ext) / abs(ext) if ext else math.nan,
                         "band": est.relative_uncertainty})
    return rows


def _trends(h) -> dict:
    """The quantities of ``quantities`` read from the local fits of the history ``h``."""
    x = -np.asarray(h["Ez"], float)
    return {f"{c}@Ez={-s:g}": trend_at(x, h[c], s) for c in COLUMNS for s in STRAINS}
