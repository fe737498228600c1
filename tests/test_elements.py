"""Unit tests of the element families, quadrature rules and pressure bases (powdercompact.elements).

Every check is a mathematical identity of Lagrange interpolation or of exact quadrature, with
the exact values computed by sympy from the symbolic definitions in ``derive.py``.
"""

from __future__ import annotations

import functools
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from powdercompact.elements import (
    FAMILIES,
    PRESSURE_SPACES,
    derive,
    family_for_meshio_type,
    generated,
    get_family,
    line_rule,
    pressure_basis,
    quad_rule,
    tri_rule,
)
from powdercompact.elements.quadrature import TRI_DEGREES, tri_exact_degree

RNG = np.random.default_rng(20240611)
NAMES = list(FAMILIES)


def random_points(kind: str, n: int = 50) -> np.ndarray:
    """n points inside the reference square [-1, 1]^2 or the unit triangle."""
    p = RNG.uniform(0.0, 1.0, (n, 2))
    if kind == "quad":
        return 2.0 * p - 1.0
    outside = p.sum(axis=1) > 1.0
    p[outside] = 1.0 - p[outside][:, ::-1]  # fold the upper half of the unit square back
    return p


@functools.cache
def symbolic():
    return derive.definitions()


@functools.cache
def exact_moment(kind: str, i: int, j: int) -> float:
    """Exact integral of xi^i eta^j over the reference square or triangle (sympy)."""
    x, y = derive.XI, derive.ETA
    lims = ((y, -1, 1), (x, -1, 1)) if kind == "quad" else ((y, 0, 1 - x), (x, 0, 1))
    return float(sp.integrate(x**i * y**j, *lims))


# ---------------------------------------------------------------- shape functions


@pytest.mark.parametrize("name", NAMES)
def test_partition_of_unity(name):
    """sum_a N_a = 1 and sum_a grad N_a = 0 (constants are reproduced), to 1e-13."""
    fam = get_family(name)
    pts = random_points(fam.shape_kind)
    np.testing.assert_allclose(fam.shape(pts).sum(axis=-1), 1.0, rtol=0, atol=1e-13)
    np.testing.assert_allclose(fam.dshape(pts).sum(axis=-2), 0.0, rtol=0, atol=1e-13)


@pytest.mark.parametrize("name", NAMES)
def test_kronecker_at_nodes(name):
    """N_a(x_b) = delta_ab at the meshio-ordered reference nodes."""
    fam = get_family(name)
    np.testing.assert_allclose(fam.shape(fam.ref_nodes), np.eye(fam.n_nodes), atol=1e-15)


@pytest.mark.parametrize("name", NAMES)
def test_dshape_matches_central_differences(name):
    """dN/dxi, dN/deta equal (N(x + h e) - N(x - h e)) / 2h, error O(h^2) = 1e-12, to 1e-7."""
    fam, h = get_family(name), 1e-6
    pts = random_points(fam.shape_kind)
    fd = np.stack([(fam.shape(pts + h * e) - fam.shape(pts - h * e)) / (2 * h)
                   for e in np.eye(2)], axis=-1)  # (nq, n, 2)
    np.testing.assert_allclose(fam.dshape(pts), fd, rtol=0, atol=1e-7)


@pytest.mark.parametrize("name", NAMES + ["L2", "L3", "P0", "P1"])
def test_generated_kernels_equal_sympy(name):
    """The cse-printed numpy kernels equal the stage-1 sympy expressions at rational points."""
    args, exprs = symbolic()[name]
    rng = np.random.default_rng(7)
    for _ in range(5):
        vals = [sp.Rational(Fraction(float(v)).limit_denominator(97)) for v in
                rng.uniform(-1, 1, len(args))]
        at = dict(zip(args, vals, strict=True))
        f = [float(v) for v in vals]
        gen = getattr(generated, f"shape_{name.lower()}")(*f)
        np.testing.assert_allclose(gen, [float(e.subs(at)) for e in exprs], rtol=0, atol=1e-13)
        if name in PRESSURE_SPACES:
            continue
        dgen = getattr(generated, f"dshape_{name.lower()}")(*f)
        dsym = [[float(sp.diff(e, a).subs(at)) for a in args] for e in exprs]
        np.testing.assert_allclose(dgen, dsym, rtol=0, atol=1e-13)


@pytest.mark.parametrize("name", NAMES)
def test_completeness_to_degree_p(name):
    """Interpolation reproduces every monomial of total degree <= p, and not all of degree p+1."""
    fam = get_family(name)
    pts, X = random_points(fam.shape_kind), fam.ref_nodes
    N, dN = fam.shape(pts), fam.dshape(pts)

    def error(i, j):
        fa = X[:, 0] ** i * X[:, 1] ** j  # nodal values (n,)
        x, y = pts[:, 0], pts[:, 1]
        grad = np.stack([i * x ** max(i - 1, 0) * y**j, j * x**i * y ** max(j - 1, 0)], -1)
        return max(np.abs(N @ fa - x**i * y**j).max(),
                   np.abs(np.einsum("qad,a->qd", dN, fa) - grad).max())

    p = fam.degree
    assert max(error(i, k - i) for k in range(p + 1) for i in range(k + 1)) < 1e-13
    assert max(error(i, p + 1 - i) for i in range(p + 2)) > 1e-3


def test_broadcasting_of_constant_entries():
    """Kernels broadcast over (..., 2) point arrays even where entries are constant (T3, P0)."""
    pts = random_points("tri", 12).reshape(4, 3, 2)
    assert get_family("T3").dshape(pts).shape == (4, 3, 3, 2)
    assert pressure_basis("P0", pts).shape == (4, 3, 1)
    assert generated.shape_q4(0.5, np.zeros(7)).shape == (7, 4)


@pytest.mark.parametrize("name", NAMES)
def test_edges_are_counter_clockwise_and_match_line_shapes(name):
    """Edges chain CCW (positive shoelace area) and N_a restricted to an edge is the line basis."""
    fam = get_family(name)
    X = fam.ref_nodes
    starts = np.array([X[e[0]] for e in fam.edges])
    area = 0.5 * np.sum(starts[:, 0] * np.roll(starts[:, 1], -1)
                        - np.roll(starts[:, 0], -1) * starts[:, 1])
    assert area == pytest.approx(4.0 if fam.shape_kind == "quad" else 0.5, abs=1e-15)
    s = np.linspace(-0.9, 0.9, 7)
    L = fam.edge.shape(s)  # (7, k)
    for e, following in zip(fam.edges, fam.edges[1:] + fam.edges[:1], strict=True):
        assert len(e) == fam.edge.n_nodes and e[1] == following[0]
        N = fam.shape(L @ X[list(e)])  # (7, n) along the edge x(s) = sum_k L_k(s) X_k
        np.testing.assert_allclose(N[:, list(e)], L, atol=1e-14)
        assert np.abs(np.delete(N, list(e), axis=1)).max() < 1e-14


def test_line_shapes():
    """L2, L3: Kronecker at nodes (-1, 1[, 0]) and dN/ds = central differences."""
    for fam in (get_family("Q4").edge, get_family("Q9").edge):
        np.testing.assert_allclose(fam.shape(fam.ref_nodes), np.eye(fam.n_nodes), atol=1e-15)
        s, h = RNG.uniform(-1, 1, 9), 1e-6
        fd = (fam.shape(s + h) - fam.shape(s - h)) / (2 * h)
        np.testing.assert_allclose(fam.dshape(s), fd, atol=1e-8)


# ---------------------------------------------------------------- quadrature


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_gauss_legendre(n):
    """Agrees with numpy's leggauss; exact for x^k, k <= 2n-1 (int = 2/(k+1), k even); not 2n."""
    x, w = line_rule(n)
    xr, wr = np.polynomial.legendre.leggauss(n)
    np.testing.assert_allclose(x, xr, atol=1e-15)
    np.testing.assert_allclose(w, wr, atol=1e-15)
    exact = [float(sp.integrate(derive.S**k, (derive.S, -1, 1))) for k in range(2 * n + 1)]
    err = [abs(w @ x**k - exact[k]) for k in range(2 * n + 1)]
    assert max(err[: 2 * n]) < 1e-14 and err[2 * n] > 1e-4


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_quad_rule_exactness(n):
    """n x n Gauss is exact for xi^i eta^j, i, j <= 2n-1 (sympy integrals), not for xi^{2n}."""
    p, w = quad_rule(n)
    assert p.shape == (n * n, 2) and w.shape == (n * n,)
    err = {(i, j): abs(w @ (p[:, 0] ** i * p[:, 1] ** j) - exact_moment("quad", i, j))
           for i in range(2 * n + 1) for j in range(2 * n + 1)}
    assert max(v for (i, j), v in err.items() if max(i, j) < 2 * n) < 1e-13
    assert err[(2 * n, 0)] > 1e-4


@pytest.mark.parametrize("degree", TRI_DEGREES)
def test_tri_rule_exactness(degree):
    """Exact for all xi^i eta^j with i + j <= degree (sympy integrals), not for all of degree+1."""
    p, w = tri_rule(degree)
    assert np.all(w > 0) and np.all(p > 0) and np.all(p.sum(axis=1) < 1)

    def err(k):
        return max(abs(w @ (p[:, 0] ** i * p[:, 1] ** (k - i)) - exact_moment("tri", i, k - i))
                   for i in range(k + 1))

    assert max(err(k) for k in range(degree + 1)) < 1e-13
    assert err(degree + 1) > 1e-6


def test_tri_rule_selection():
    """Degree 3 is served by the 6-point degree-4 rule; degree 6 is refused."""
    assert tri_exact_degree(3) == 4 and len(tri_rule(3)[1]) == 6
    assert [len(tri_rule(d)[1]) for d in (1, 2, 4, 5)] == [1, 3, 6, 7]
    with pytest.raises(ValueError, match="degree"):
        tri_rule(6)
    with pytest.raises(ValueError, match="one of"):
        line_rule(6)


# ---------------------------------------------------------------- registry and pressure


def test_registry_metadata():
    """Node counts, degrees, meshio types and default rules as documented in families.py."""
    table = {f.name: (f.n_nodes, f.degree, f.meshio_type, len(f.quadrature()[1]))
             for f in FAMILIES.values()}
    assert table == {"Q4": (4, 1, "quad", 4), "Q8": (8, 2, "quad8", 9),
                     "Q9": (9, 2, "quad9", 9), "T3": (3, 1, "triangle", 3),
                     "T6": (6, 2, "triangle6", 6)}
    for f in FAMILIES.values():
        assert family_for_meshio_type(f.meshio_type) is f
        assert f.quadrature()[1].sum() == pytest.approx(4.0 if f.shape_kind == "quad" else 0.5)
    with pytest.raises(ValueError, match="Q4, Q8, Q9, T3, T6"):
        get_family("Q5")
    with pytest.raises(ValueError, match="triangle6"):
        family_for_meshio_type("tetra")


def test_pressure_bases():
    """P0 = [1], P1 = [1, xi, eta]; n_p = 1, 3; unknown kinds are refused by name."""
    pts = random_points("quad", 8)
    np.testing.assert_array_equal(pressure_basis("P0", pts), np.ones((8, 1)))
    np.testing.assert_array_equal(pressure_basis("P1", pts), np.column_stack([np.ones(8), pts]))
    assert {k: s.n_p for k, s in PRESSURE_SPACES.items()} == {"P0": 1, "P1": 3}
    with pytest.raises(ValueError, match="P0"):
        pressure_basis("P2", pts)


def test_gradient_entries_reproduce_cylindrical_gradient():
    """u_r = aR + bZ, u_z = cR + dZ: Grad u = [[a, b, 0], [c, d, 0], [0, 0, u_r/R]] in (r, z, t)."""
    (a, b, c, d), (R, Z) = (0.3, -0.7, 1.1, 0.4), (2.0, 3.0)
    fields = [{"N": a * R + b * Z, "dNdR": a, "dNdZ": b, "N/R": (a * R + b * Z) / R},
              {"N": c * R + d * Z, "dNdR": c, "dNdZ": d, "N/R": (c * R + d * Z) / R}]
    expected = {"axisymmetric": [[a, b, 0], [c, d, 0], [0, 0, a + b * Z / R]],
                "plane_strain": [[a, b, 0], [c, d, 0], [0, 0, 0]]}
    for section, H_ref in expected.items():
        H = np.zeros((3, 3))
        for dof, i, j, kind in generated.gradient_entries(section):
            H[i, j] += fields[dof][kind]
        np.testing.assert_allclose(H, H_ref, atol=1e-15)
    with pytest.raises(ValueError, match="axisymmetric"):
        generated.gradient_entries("plane_stress")


# ---------------------------------------------------------------- generated file


def test_generated_file_is_current():
    """derive --check exits 0 on the committed file."""
    ok, msg = derive.check()
    assert ok, msg
    cmd = [sys.executable, "-m", "powdercompact.elements.derive", "--check"]
    assert subprocess.run(cmd, capture_output=True).returncode == 0


def test_check_detects_an_altered_copy(tmp_path):
    """A copy with one coefficient changed is reported stale (exit 1); the real file untouched."""
    copy = tmp_path / "generated.py"
    text = derive.GENERATED_PATH.read_text()
    copy.write_text(text)
    assert derive.check(copy)[0]
    copy.write_text(text.replace("(1/4)*", "(1/5)*", 1))
    assert not derive.check(copy)[0]
    assert derive.main(["--check", str(copy)]) == 1
    assert derive.main(["--check", str(tmp_path / "missing.py")]) == 1
    assert derive.GENERATED_PATH.read_text() == text
