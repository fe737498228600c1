"""Quadrature rules on the reference line [-1, 1], square [-1, 1]^2 and unit triangle.

Gauss-Legendre points and weights are derived with sympy in ``derive.py`` (roots of the Legendre
polynomial P_n, Abramowitz & Stegun 25.4.29) and emitted into ``generated.py``; the tests check
them against ``numpy.polynomial.legendre.leggauss`` and exact integrals. An n-point rule is exact
for polynomials of degree 2n - 1. Square rules are tensor products (exact for xi^i eta^j with
i, j <= 2n - 1), and so are hexahedron rules (xi^i eta^j zeta^k, i, j, k <= 2n - 1). Triangle
rules are symmetric with positive weights and interior points (Strang
& Fix 1973, Table 4.1; Dunavant 1985, IJNME 21:1129): degree 1 (1 point), 2 (3), 4 (6), 5 (7).
"""

from __future__ import annotations

import numpy as np

from powdercompact.elements import generated

LINE_POINTS = tuple(sorted(generated.GAUSS_LEGENDRE))
TRI_DEGREES = tuple(sorted(generated.TRIANGLE_RULES))


def line_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """n-point Gauss-Legendre rule on [-1, 1]: points (n,), weights (n,); exact to degree 2n-1."""
    if n not in generated.GAUSS_LEGENDRE:
        raise ValueError(f"line_rule: n must be one of {LINE_POINTS}, got {n!r}")
    x, w = generated.GAUSS_LEGENDRE[n]
    return np.array(x), np.array(w)


def quad_rule(n_1d: int) -> tuple[np.ndarray, np.ndarray]:
    """n_1d x n_1d Gauss rule on [-1, 1]^2: points (n_1d^2, 2), xi fastest; weights (n_1d^2,)."""
    x, w = line_rule(n_1d)
    xi, eta = np.meshgrid(x, x, indexing="xy")  # (n, n): rows eta, columns xi
    return np.column_stack([xi.ravel(), eta.ravel()]), np.outer(w, w).ravel()


def hex_rule(n_1d: int) -> tuple[np.ndarray, np.ndarray]:
    """n_1d^3 Gauss rule on [-1, 1]^3: points (n_1d^3, 3), xi fastest then eta; weights."""
    x, w = line_rule(n_1d)
    zeta, eta, xi = np.meshgrid(x, x, x, indexing="ij")
    points = np.column_stack([xi.ravel(), eta.ravel(), zeta.ravel()])
    return points, np.einsum("i,j,k->ijk", w, w, w).ravel()


def tri_exact_degree(degree: int) -> int:
    """Exact degree of the rule ``tri_rule(degree)`` uses: the lowest stored one >= degree."""
    higher = [d for d in TRI_DEGREES if d >= degree]
    if degree < 0 or not higher:
        raise ValueError(f"tri_rule: degree must be 0..{TRI_DEGREES[-1]}, got {degree!r}")
    return higher[0]


def tri_rule(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Symmetric rule exact to at least ``degree`` on the unit triangle (weights sum to 1/2).

    Degree 3 is served by the 6-point degree-4 rule (the 4-point degree-3 rule has a negative
    weight). Returns points (nq, 2) in (xi, eta) and weights (nq,).
    """
    p, w = generated.TRIANGLE_RULES[tri_exact_degree(degree)]
    return np.array(p), np.array(w)
