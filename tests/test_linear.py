"""Linear solvers: the LDL^T path equals SuperLU, keeps its symbolic factorisation while the
pattern is unchanged, and falls back to SuperLU for a non-symmetric or indefinite-failing K."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from powdercompact.solver.linear import (
    SuperLU,
    SupernodalCholesky,
    SymmetricLDL,
    _cholmod,
    default_solver,
    qdldl,
)

pytestmark = pytest.mark.skipif(qdldl is None, reason="qdldl not installed")


def laplacian(n, shift=0.1):
    """SPD 2-d Laplacian plus shift I on an n x n grid (a pattern like an FE stiffness)."""
    T = sp.diags([-1.0, 2.0 + shift, -1.0], [-1, 0, 1], shape=(n, n))
    return (sp.kron(sp.eye(n), T) + sp.kron(T, sp.eye(n))).tocsc()


def test_ldl_equals_superlu_and_reuses_the_ordering():
    K = laplacian(20)
    b = np.random.default_rng(0).normal(size=K.shape[0])
    ldl, lu = SymmetricLDL(), SuperLU()
    x_ref = lu.solve(K, b)
    for scale in (1.0, 2.0, 0.5):  # same pattern, new values: numeric refactorisation only
        x = ldl.solve(scale * K, b)
        assert np.linalg.norm(x - x_ref / scale) <= 1e-12 * np.linalg.norm(x_ref / scale)
    assert ldl.stats == {"symbolic": 1, "numeric": 2, "fallback": 0}
    assert ldl.factorisations == 3 and lu.factorisations == 1
    smaller = K[1:, 1:]  # a dof more held: a new pattern, a new symbolic factorisation
    x = ldl.solve(smaller, b[1:])
    assert np.linalg.norm(smaller @ x - b[1:]) <= 1e-12 * np.linalg.norm(b)
    assert ldl.stats["symbolic"] == 2


def test_non_symmetric_matrix_goes_to_superlu():
    K = laplacian(10).tolil()
    K[0, 1] += 0.3
    K = K.tocsc()
    b = np.ones(K.shape[0])
    ldl = SymmetricLDL()
    x = ldl.solve(K, b)
    assert np.linalg.norm(K @ x - b) <= 1e-12 * np.linalg.norm(b)
    # the LDL^T of one triangle fails the residual test, then SuperLU: two factorisations
    assert ldl.stats["fallback"] == 1 and ldl.factorisations == 2


def test_indefinite_matrix_is_solved_accurately():
    """A symmetric indefinite K (a zero leading pivot): LDL^T without pivoting fails or is
    inaccurate there; the solver must still return x with a small residual (via SuperLU)."""
    K = laplacian(6).tolil()
    K[0, 0] = 0.0
    K = K.tocsc()
    b = np.arange(1.0, K.shape[0] + 1)
    x = SymmetricLDL().solve(K, b)
    assert np.linalg.norm(K @ x - b) <= 1e-10 * np.linalg.norm(b)


def laplacian_3d(n, shift=0.1):
    """SPD 3-d Laplacian plus shift I on an n^3 grid (the fill of a hexahedral mesh)."""
    T = sp.diags([-1.0, 2.0 + shift, -1.0], [-1, 0, 1], shape=(n, n))
    eye = sp.eye(n)
    return (sp.kron(sp.kron(eye, eye), T) + sp.kron(sp.kron(eye, T), eye)
            + sp.kron(sp.kron(T, eye), eye)).tocsr()


@pytest.mark.skipif(_cholmod is None, reason="cvxopt not installed")
def test_cholesky_equals_superlu_and_reuses_the_symbolic_factorisation():
    K = laplacian_3d(8)
    b = np.random.default_rng(1).normal(size=K.shape[0])
    chol = SupernodalCholesky()
    x_ref = SuperLU().solve(K, b)
    for scale in (1.0, 2.0, 0.5):
        x = chol.solve((scale * K).tocsr(), b)
        assert np.linalg.norm(x - x_ref / scale) <= 1e-12 * np.linalg.norm(x_ref / scale)
    assert chol.stats == {"symbolic": 1, "numeric": 3, "not_positive_definite": 0,
                          "fallback": 0}
    assert chol.factorisations == 3
    smaller = K[1:, 1:]
    x = chol.solve(smaller, b[1:])
    assert np.linalg.norm(smaller @ x - b[1:]) <= 1e-12 * np.linalg.norm(b)
    assert chol.stats["symbolic"] == 2


@pytest.mark.skipif(_cholmod is None, reason="cvxopt not installed")
def test_cholesky_hands_an_indefinite_matrix_to_the_ldl():
    """A symmetric indefinite K (a tangent past a limit point): CHOLMOD stops at the negative
    pivot, the LDL^T solves it; both attempts are counted."""
    K = (laplacian_3d(5) - 2.0 * sp.eye(125)).tocsr()  # smallest eigenvalue 1.10 - 2.0 < 0
    b = np.arange(1.0, K.shape[0] + 1)
    chol = SupernodalCholesky()
    x = chol.solve(K, b)
    assert np.linalg.norm(K @ x - b) <= 1e-10 * np.linalg.norm(b)
    assert chol.stats["not_positive_definite"] == 1 and chol.stats["fallback"] == 1
    assert chol.factorisations == 2 and chol.ldl.stats["numeric"] + chol.ldl.stats["symbolic"] == 1


def test_default_solver_by_section():
    """The 3D section takes the supernodal Cholesky (when cvxopt is there); every other the
    LDL^T, unchanged."""
    assert isinstance(default_solver(), SymmetricLDL)
    assert isinstance(default_solver("axisymmetric"), SymmetricLDL)
    expected = SupernodalCholesky if _cholmod is not None else SymmetricLDL
    assert isinstance(default_solver("3d"), expected)
