"""Unit tests of the hexahedral families H8, H27, their faces, the hexahedron rules and the 3D
pressure bases and gradient table (powdercompact.elements).

Every check is an identity of tensor-product Lagrange interpolation or of exact Gauss quadrature
(Hughes, *The Finite Element Method*, 2000, sec. 3.6 and 3.8), with exact values from sympy.
"""

from __future__ import annotations

import functools
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from powdercompact.assembly.geometry import quadrature_geometry
from powdercompact.assembly.kinematics import FiniteStrain
from powdercompact.elements import (
    SOLID_FAMILIES,
    SOLID_MIXED_PAIRS,
    derive,
    family_for_meshio_type,
    generated,
    get_family,
    hex_rule,
    pressure_basis,
)

RNG = np.random.default_rng(20261216)
NAMES = list(SOLID_FAMILIES)


def random_points(n: int = 40) -> np.ndarray:
    return RNG.uniform(-1.0, 1.0, (n, 3))


@functools.cache
def symbolic():
    return derive.definitions()


@pytest.mark.parametrize("name", NAMES)
def test_partition_of_unity_and_kronecker(name):
    """sum_a N_a = 1, sum_a grad N_a = 0 (1e-13); N_a(x_b) = delta_ab at the VTK-ordered nodes."""
    fam = get_family(name)
    pts = random_points()
    np.testing.assert_allclose(fam.shape(pts).sum(axis=-1), 1.0, rtol=0, atol=1e-13)
    np.testing.assert_allclose(fam.dshape(pts).sum(axis=-2), 0.0, rtol=0, atol=1e-13)
    np.testing.assert_allclose(fam.shape(fam.ref_nodes), np.eye(fam.n_nodes), atol=1e-15)


@pytest.mark.parametrize("name", NAMES)
def test_dshape_matches_central_differences(name):
    """dN/d(xi, eta, zeta) equal central differences with h = 1e-6 (error O(h^2)), to 1e-7."""
    fam, h = get_family(name), 1e-6
    pts = random_points()
    fd = np.stack([(fam.shape(pts + h * e) - fam.shape(pts - h * e)) / (2 * h)
                   for e in np.eye(3)], axis=-1)
    np.testing.assert_allclose(fam.dshape(pts), fd, rtol=0, atol=1e-7)


@pytest.mark.parametrize("name", NAMES + ["P0_3D", "P1_3D"])
def test_generated_kernels_equal_sympy(name):
    """The cse-printed numpy kernels equal the stage-1 sympy expressions at rational points."""
    args, exprs = symbolic()[name]
    derivs = [[sp.diff(e, a) for a in args] for e in exprs]
    rng = np.random.default_rng(5)
    for _ in range(3):
        vals = [sp.Rational(Fraction(float(v)).limit_denominator(97)) for v in
                rng.uniform(-1, 1, len(args))]
        at = dict(zip(args, vals, strict=True))
        f = [float(v) for v in vals]
        gen = getattr(generated, f"shape_{name.lower()}")(*f)
        np.testing.assert_allclose(gen, [float(e.xreplace(at)) for e in exprs], rtol=0,
                                   atol=1e-13)
        if name.startswith("P"):
            continue
        dgen = getattr(generated, f"dshape_{name.lower()}")(*f)
        dsym = [[float(d.xreplace(at)) for d in row] for row in derivs]
        np.testing.assert_allclose(dgen, dsym, rtol=0, atol=1e-13)


@pytest.mark.parametrize("name", NAMES)
def test_completeness_tensor_degree_p(name):
    """Interpolation reproduces xi^i eta^j zeta^k for i, j, k <= p (value and gradient, 1e-13),
    and not xi^(p+1): the tensor-product space Q_p."""
    fam = get_family(name)
    pts, X = random_points(), fam.ref_nodes
    N, dN = fam.shape(pts), fam.dshape(pts)

    def error(e):
        fa = np.prod(X**e, axis=1)
        exact = np.prod(pts**e, axis=1)
        grad = np.stack([e[d] * np.prod(pts ** (e - np.eye(3, dtype=int)[d]).clip(0), axis=1)
                         if e[d] else 0.0 * exact for d in range(3)], axis=-1)
        return max(np.abs(N @ fa - exact).max(),
                   np.abs(np.einsum("qad,a->qd", dN, fa) - grad).max())

    p = fam.degree
    exps = [np.array(e) for e in np.ndindex(p + 1, p + 1, p + 1)]
    assert max(error(e) for e in exps) < 1e-13
    assert error(np.array([p + 1, 0, 0])) > 1e-3


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_hex_rule_exactness(n):
    """n^3 Gauss points integrate xi^i eta^j zeta^k exactly for i, j, k <= 2n - 1 (1e-14);
    the weights sum to the cube's volume 8."""
    p, w = hex_rule(n)
    assert p.shape == (n**3, 3) and w.sum() == pytest.approx(8.0, abs=1e-14)
    for e in [(2 * n - 1, 0, 0), (0, 2 * n - 2, 1), (2 * n - 2, 2 * n - 2, 2 * n - 2)]:
        exact = np.prod([0.0 if k % 2 else 2.0 / (k + 1) for k in e])
        assert np.sum(w * np.prod(p**np.array(e), axis=1)) == pytest.approx(exact, abs=1e-14)


@pytest.mark.parametrize("name", NAMES)
def test_faces_lie_on_the_cube_with_outward_normals(name):
    """Each face's nodes lie on one side of [-1, 1]^3; the face family maps its reference
    square onto that side (midside and centre nodes where Q9 puts them); dX/dxi x dX/deta is
    the outward unit normal times the area ratio 1."""
    fam = get_family(name)
    face = fam.face
    assert len(fam.faces) == 6 and all(len(f) == face.n_nodes for f in fam.faces)
    covered = set()
    for k, f in enumerate(fam.faces):
        X = fam.ref_nodes[list(f)]
        axis, side = k // 2, (-1.0, 1.0)[k % 2]
        np.testing.assert_array_equal(X[:, axis], side)
        corners = X[:4]
        bilinear = get_family("Q4").shape(face.ref_nodes) @ corners
        np.testing.assert_allclose(X, bilinear, atol=1e-15)
        t = np.einsum("ai,aj->ij", X, face.dshape(np.zeros(2)))
        np.testing.assert_allclose(np.cross(t[:, 0], t[:, 1]), side * np.eye(3)[axis])
        covered |= set(f)
    boundary = {a for a, x in enumerate(fam.ref_nodes) if np.abs(x).max() == 1.0}
    assert covered == boundary


def test_registry_and_pressure_pairs():
    """H8: 8 nodes, 2^3 points, meshio "hexahedron", face Q4, pressure P0 (1 mode); H27: 27
    nodes, 3^3 points, "hexahedron27", face Q9, P1 = [1, xi, eta, zeta] (4 modes)."""
    table = {f.name: (f.n_nodes, f.degree, f.meshio_type, len(f.quadrature()[1]), f.face.name)
             for f in SOLID_FAMILIES.values()}
    assert table == {"H8": (8, 1, "hexahedron", 8, "Q4"),
                     "H27": (27, 2, "hexahedron27", 27, "Q9")}
    for f in SOLID_FAMILIES.values():
        assert family_for_meshio_type(f.meshio_type) is f and f.dim == 3
    assert SOLID_MIXED_PAIRS == {"H8": "P0", "H27": "P1"}
    pts = random_points(6)
    np.testing.assert_array_equal(pressure_basis("P0", pts), np.ones((6, 1)))
    np.testing.assert_array_equal(pressure_basis("P1", pts), np.column_stack([np.ones(6), pts]))


def test_gradient_entries_3d_are_the_cartesian_gradient():
    """Section "3d": H_ij = du_i/dX_j, one entry a component, kinds dNdX, dNdY, dNdZ."""
    entries = generated.gradient_entries("3d")
    assert sorted((d, i, j) for d, i, j, _ in entries) == [
        (i, i, j) for i in range(3) for j in range(3)]
    assert {(j, kind) for _, _, j, kind in entries} == {(0, "dNdX"), (1, "dNdY"), (2, "dNdZ")}
    assert generated.GRADIENT_COORDINATES["3d"] == ("X", "Y", "Z")


def test_section_must_match_the_family_dimension():
    """A hexahedron in an axisymmetric section (or a quadrilateral in 3d) is refused by name;
    the 3d finite-strain kinematics never takes the 2D section-reduced path."""
    nodes = get_family("H8").ref_nodes
    with pytest.raises(ValueError, match="H8 is 3D but section 'axisymmetric' is 2D"):
        quadrature_geometry(nodes, np.arange(8)[None], get_family("H8"), "axisymmetric")
    with pytest.raises(ValueError, match="Q4 is 2D"):
        quadrature_geometry(nodes[:4, :2], np.arange(4)[None], get_family("Q4"), "3d")
    assert not FiniteStrain("3d").reduced and FiniteStrain("axisymmetric").reduced
