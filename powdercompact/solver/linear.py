"""Sparse direct solves behind a small interface, so another backend can be swapped in."""

from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla


class LinearSolver:
    """Solve K x = b for a sparse K; subclasses implement ``solve``."""

    name = "base"

    def solve(self, K, b: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError


class SuperLU(LinearSolver):
    """scipy's SuperLU; MMD on A^T+A ordering (DESIGN: 2-2.6x faster than spsolve's default)."""

    name = "superlu"

    def __init__(self, permc_spec: str = "MMD_AT_PLUS_A"):
        self.permc_spec = permc_spec

    def solve(self, K, b):
        lu = spla.splu(K.tocsc(), permc_spec=self.permc_spec)
        x = lu.solve(b)
        if not np.all(np.isfinite(x)):
            raise np.linalg.LinAlgError("linear solve produced non-finite values")
        return x


class SpSolve(LinearSolver):
    """scipy.sparse.linalg.spsolve with its default ordering (the baseline)."""

    name = "spsolve"

    def solve(self, K, b):
        return spla.spsolve(K.tocsc(), b)


LINEAR_SOLVERS = {cls.name: cls for cls in (SuperLU, SpSolve)}
