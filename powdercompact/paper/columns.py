"""The columns of a run's history as float arrays: what the figures, the report and the error
bands read."""

from __future__ import annotations

import numpy as np


def columns(history) -> dict[str, np.ndarray] | None:
    """The column arrays of a History, a dict of arrays, or None (no such run / no rows)."""
    if history is None:
        return None
    cols = getattr(history, "columns", history)
    if not cols or len(next(iter(cols.values()))) == 0:
        return None
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}
