"""Sparse direct solves behind a small interface, so another backend can be swapped in.

The condensed tangent of the unit cell is symmetric to round-off (associative J2 on the Hencky
energy, constraints eliminated; measured in docs/performance.md), so the default is an LDL^T
factorisation (qdldl) that keeps its fill-reducing ordering and symbolic factorisation while
the sparsity pattern (the free dofs) is unchanged; SuperLU with partial pivoting is the
dependency-free fallback for a non-symmetric matrix or a failed LDL^T solve.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

try:
    import qdldl
except ImportError:  # pragma: no cover - qdldl is a declared dependency
    qdldl = None


class LinearSolver:
    """Solve K x = b for a sparse K; subclasses implement ``solve`` and count every numeric
    factorisation they make in ``factorisations`` (the solver counters read it)."""

    name = "base"
    factorisations = 0

    def solve(self, K, b: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError


class SuperLU(LinearSolver):
    """scipy's SuperLU; MMD on A^T+A ordering (measured 2-2.6x faster than spsolve's default)."""

    name = "superlu"

    def __init__(self, permc_spec: str = "MMD_AT_PLUS_A"):
        self.permc_spec = permc_spec

    def solve(self, K, b):
        self.factorisations += 1
        lu = spla.splu(K.tocsc(), permc_spec=self.permc_spec)
        x = lu.solve(b)
        if not np.all(np.isfinite(x)):
            raise np.linalg.LinAlgError("linear solve produced non-finite values")
        return x


class SpSolve(LinearSolver):
    """scipy.sparse.linalg.spsolve with its default ordering (the baseline)."""

    name = "spsolve"

    def solve(self, K, b):
        self.factorisations += 1
        return spla.spsolve(K.tocsc(), b)


class SymmetricLDL(LinearSolver):
    """LDL^T (qdldl, AMD ordering, no pivoting) with the symbolic factorisation reused while
    the pattern is unchanged; SuperLU when qdldl is missing or fails, or the solve leaves a
    relative residual |K x - b| / |b| above ``residual_tol``. LDL^T reads one triangle only,
    so a non-symmetric K fails that residual test: no separate symmetry check (it cost a
    quarter of the solve time)."""

    name = "ldl"

    def __init__(self, residual_tol: float = 1e-10):
        self.residual_tol = residual_tol
        self.fallback = SuperLU()
        self._ldl = None
        self._pattern = None
        self.stats = {"symbolic": 0, "numeric": 0, "fallback": 0}

    def solve(self, K, b):
        K = K.tocsr()  # a no-op for the CSR the Newton solver passes
        if not K.has_canonical_format:  # the permutation below assumes sorted, unique entries
            K = K.copy()
            K.sum_duplicates()
        x = self._ldl_solve(K, b) if qdldl is not None else None
        if x is None:
            self.stats["fallback"] += 1
            self.factorisations += 1
            return self.fallback.solve(K, b)
        return x

    def _ldl_solve(self, K, b):
        """x, or None when the factorisation fails or the solve is not accurate."""
        self.factorisations += 1
        try:
            if self._pattern is not None and self._pattern.matches(K):
                self._ldl.update(self._pattern.upper(K), upper=True)
                self.stats["numeric"] += 1
            else:
                self._pattern = _UpperPattern(K)
                self._ldl = qdldl.Solver(self._pattern.upper(K), upper=True)
                self.stats["symbolic"] += 1
            x = self._ldl.solve(b)
        except (ValueError, RuntimeError):
            self._ldl = self._pattern = None
            return None
        r = K @ x - b
        if not (np.all(np.isfinite(x))
                and np.linalg.norm(r) <= self.residual_tol * np.linalg.norm(b)):
            return None
        return x


class _UpperPattern:
    """The upper triangle (row <= column) of a CSR pattern as a CSC matrix, by a permutation of
    the CSR data found once: what qdldl's own ``triu`` made on every factorisation (about 3 ms
    each at mesh level 0), the same entries in the same order, without the COO round trip."""

    def __init__(self, K):
        self.indptr, self.indices = K.indptr.copy(), K.indices.copy()
        n = K.shape[0]
        rows = np.repeat(np.arange(n), np.diff(K.indptr))
        cols = K.indices
        keep = np.nonzero(rows <= cols)[0]
        order = np.lexsort((rows[keep], cols[keep]))  # column-major, rows ascending
        self.take = keep[order]
        self.upper_indices = rows[self.take].astype(np.int32)
        self.upper_indptr = np.searchsorted(cols[self.take], np.arange(n + 1)).astype(np.int32)
        self.shape = K.shape

    def matches(self, K) -> bool:
        return (K.shape == self.shape and K.indices.shape == self.indices.shape
                and np.array_equal(K.indptr, self.indptr)
                and np.array_equal(K.indices, self.indices))

    def upper(self, K) -> sp.csc_matrix:
        return sp.csc_matrix((K.data[self.take], self.upper_indices, self.upper_indptr),
                             shape=self.shape)


def default_solver() -> LinearSolver:
    """One solver per run: LDL^T with SuperLU as fallback (a fresh one for each run, since it
    keeps the last symbolic factorisation)."""
    return SymmetricLDL()


LINEAR_SOLVERS = {cls.name: cls for cls in (SuperLU, SpSolve, SymmetricLDL)}
