"""Derive element kernels and quadrature rules with sympy and write ``generated.py``.

Stages: (1) symbolic definitions -- nodal Lagrange bases N = m(x)^T V^-1 from a monomial set m
and the Vandermonde matrix V_ik = m_k(x_i) at the nodes (Hughes, *The Finite Element Method*,
2000, ch. 3: Lagrange and serendipity elements), Gauss-Legendre rules from the roots of P_n,
symmetric triangle rules from moment equations; (2) common-subexpression elimination (sympy cse,
canonical order); (3) numpy source. Output depends only on these inputs and the sympy version.

    python -m powdercompact.elements.derive           # rewrite generated.py
    python -m powdercompact.elements.derive --check   # exit 1 if generated.py is stale
    python -m powdercompact.elements.derive --check PATH   # the same for another copy
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from powdercompact.io.atomic import atomic_open

GENERATED_PATH = Path(__file__).with_name("generated.py")
XI, ETA, ZETA, S = sp.symbols("xi eta zeta s")
_QUAD = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
_QUAD_MID = [(0, -1), (1, 0), (0, 1), (-1, 0)]
_TRI = [(0, 0), (1, 0), (0, 1)]
_TRI_MID = [(sp.Rational(1, 2), 0), (sp.Rational(1, 2), sp.Rational(1, 2)), (0, sp.Rational(1, 2))]
_P1 = [1, XI, ETA]
_P2 = _P1 + [XI**2, XI * ETA, ETA**2]

# name -> (reference nodes in meshio/VTK order, spanning monomials)
FAMILY_SPECS = {
    "Q4": (_QUAD, _P1 + [XI * ETA]),
    "Q8": (_QUAD + _QUAD_MID, _P2 + [XI**2 * ETA, XI * ETA**2]),
    "Q9": (_QUAD + _QUAD_MID + [(0, 0)], _P2 + [XI**2 * ETA, XI * ETA**2, XI**2 * ETA**2]),
    "T3": (_TRI, _P1),
    "T6": (_TRI + _TRI_MID, _P2),
}
# Hexahedra, meshio/VTK order: corners (zeta = -1 then +1, counter-clockwise), the midpoints of
# edges 01 12 23 30 45 56 67 74 04 15 26 37, face centres x-, x+, y-, y+, z-, z+, the centre.
_HEX = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1),
        (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
_HEX_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
              (0, 4), (1, 5), (2, 6), (3, 7)]
_HEX_MID = [tuple(sp.Rational(a + b, 2) for a, b in zip(_HEX[i], _HEX[j], strict=True))
            for i, j in _HEX_EDGES]
_HEX_FACE = [(-1, 0, 0), (1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1)]
# name -> (reference nodes, 1D Lagrange degree): tensor-product Lagrange hexahedra
HEX_SPECS = {"H8": (_HEX, 1), "H27": (_HEX + _HEX_MID + _HEX_FACE + [(0, 0, 0)], 2)}
LINE_SPECS = {"L2": ([-1, 1], [1, S]), "L3": ([-1, 1, 0], [1, S, S**2])}
PRESSURE_SPECS = {"P0": [sp.Integer(1)], "P1": _P1}
# 3D pressure bases in reference coordinates (mapped P1 = [1, xi, eta, zeta])
PRESSURE_SPECS_3D = {"P0_3D": [sp.Integer(1)], "P1_3D": [sp.Integer(1), XI, ETA, ZETA]}
GAUSS_N = (1, 2, 3, 4, 5)
TRI_DEGREES = (1, 2, 4, 5)
_DIGITS = 40


def lagrange_basis(nodes, monomials, args):
    """Nodal basis N_a with N_a(x_b) = delta_ab: N = m^T V^-1, V_ik = m_k(x_i)."""
    V = sp.Matrix([[sp.sympify(m).subs(dict(zip(args, x, strict=True))) for m in monomials]
                   for x in nodes])
    N = sp.Matrix([monomials]) * V.inv()
    return [sp.factor(n) for n in N]


def tensor_lagrange_basis(nodes, degree, args):
    """Hexahedral Lagrange basis N_a = l_i(xi) l_j(eta) l_k(zeta) (Hughes 2000, sec. 3.6),
    l the 1D Lagrange polynomials of the given degree on equally spaced points of [-1, 1];
    node a at (xi_i, eta_j, zeta_k). Equal to the Vandermonde construction on the tensor
    monomials, without inverting a 27 x 27 matrix."""
    pts = [sp.Integer(-1) + sp.Rational(2 * i, degree) for i in range(degree + 1)]

    def lag(x, at):
        others = [p for p in pts if p != at]
        return sp.Mul(*[(x - p) / (at - p) for p in others])

    return [sp.factor(sp.Mul(*[lag(a, sp.sympify(c)) for a, c in zip(args, x, strict=True)]))
            for x in nodes]


def definitions():
    """Stage 1: name -> (args, shape functions) for every element, edge and pressure basis."""
    defs = {n: ((XI, ETA), lagrange_basis(nodes, m, (XI, ETA)))
            for n, (nodes, m) in FAMILY_SPECS.items()}
    defs |= {n: ((XI, ETA, ZETA), tensor_lagrange_basis(nodes, p, (XI, ETA, ZETA)))
             for n, (nodes, p) in HEX_SPECS.items()}
    defs |= {n: ((S,), lagrange_basis([[x] for x in nodes], m, (S,)))
             for n, (nodes, m) in LINE_SPECS.items()}
    defs |= {n: ((XI, ETA), [sp.sympify(m) for m in b]) for n, b in PRESSURE_SPECS.items()}
    defs |= {n: ((XI, ETA, ZETA), list(b)) for n, b in PRESSURE_SPECS_3D.items()}
    return defs


def gauss_legendre(n):
    """Roots x_i of P_n; weights 2 / ((1 - x_i^2) P_n'(x_i)^2) (Abramowitz & Stegun 25.4.29)."""
    p = sp.legendre(n, S)
    roots = sorted(sp.Poly(p, S).real_roots(), key=lambda r: sp.N(r, _DIGITS))
    w = [2 / ((1 - r**2) * sp.diff(p, S).subs(S, r) ** 2) for r in roots]
    return [sp.N(r, _DIGITS) for r in roots], [sp.N(x, _DIGITS) for x in w]


def _orbit(a):
    """The three points of an S21 orbit, barycentric (a, a, 1 - 2a), in (xi, eta)."""
    return [(a, a), (1 - 2 * a, a), (a, 1 - 2 * a)]


def _triangle_moment_rule(guess):
    """Two-orbit degree-4 rule (Dunavant 1985, IJNME 21:1129, n=6): moment equations, nsolve."""
    a1, w1, a2, w2 = sp.symbols("a1 w1 a2 w2")
    pts = [(p, w1) for p in _orbit(a1)] + [(p, w2) for p in _orbit(a2)]
    eqs = [sum(w * p[0] ** k for p, w in pts) - sp.integrate(XI**k, (ETA, 0, 1 - XI), (XI, 0, 1))
           for k in (0, 2, 3, 4)]
    sol = sp.nsolve(eqs, (a1, w1, a2, w2), guess, prec=_DIGITS)
    return [(p, sol[1]) for p in _orbit(sol[0])] + [(p, sol[3]) for p in _orbit(sol[2])]


def triangle_rules():
    """degree -> [((xi, eta), w)] on the unit triangle (area 1/2); Strang & Fix 1973, Table 4.1.

    Degree 1: centroid; 2: three interior points; 4: Dunavant's six points; 5: Radon's seven
    points (Radon 1948, closed form in sqrt 15). All weights positive, all points interior.
    """
    r15, h, third = sp.sqrt(15), sp.Rational(1, 2), sp.Rational(1, 3)
    radon = [((third, third), sp.Rational(9, 80))]
    radon += [(p, (155 - r15) / 2400) for p in _orbit((6 - r15) / 21)]
    radon += [(p, (155 + r15) / 2400) for p in _orbit((6 + r15) / 21)]
    return {1: [((third, third), h)],
            2: [(p, sp.Rational(1, 6)) for p in _orbit(sp.Rational(1, 6))],
            4: _triangle_moment_rule([0.4459, 0.1117, 0.0916, 0.0550]),
            5: radon}


def gradient_table(section):
    """(d, i, j, kind) with H_ij = sum_a kind_a u_ad, kind in N, dNd<coordinate>, N/R (Grad u).

    Axisymmetric: embed u = u_r e_r(theta) + u_z e_z in Cartesian (R cos t, R sin t, Z), take the
    Cartesian gradient and rotate it to the (r, z, theta) basis at t = 0; plane strain drops t.
    3d: u = c_d N e_d in Cartesian (X, Y, Z), H_ij = d u_i / d X_j, all nine components.
    """
    if section == "3d":
        X = sp.symbols("X Y Z", positive=True)
        n, c = sp.Function("N")(*X), sp.symbols("c0 c1 c2")
        kinds = {sp.diff(n, v): f"dNd{v}" for v in X}
        H = sp.Matrix([[sp.diff(c[d] * n, v) for v in X] for d in range(3)])
        return tuple((d, i, j, kinds[sp.diff(H[i, j], c[d])])
                     for d in range(3) for i in range(3) for j in range(3)
                     if sp.diff(H[i, j], c[d]) != 0)
    R, Z, t = sp.symbols("R Z t", positive=True)
    n, c = sp.Function("N")(R, Z), sp.symbols("c0 c1")
    kinds = {n: "N", sp.diff(n, R): "dNdR", sp.diff(n, Z): "dNdZ", n / R: "N/R"}
    if section == "plane_strain":
        H = sp.Matrix([[sp.diff(c[d] * n, v) for v in (R, Z)] + [0] for d in (0, 1)] + [[0] * 3])
    else:
        x, y = sp.symbols("x y", positive=True)
        at = {x: R * sp.cos(t), y: R * sp.sin(t)}
        u = sp.Matrix([c[0] * n * sp.cos(t), c[0] * n * sp.sin(t), c[1] * n])
        jac = u.jacobian([R, t, Z]) * sp.Matrix([[R * sp.cos(t), R * sp.sin(t), Z]]).jacobian(
            [R, t, Z]).inv()  # du/dx = du/d(R, t, Z) d(R, t, Z)/dx
        Q = sp.Matrix([[sp.cos(t), sp.sin(t), 0], [0, 0, 1], [-sp.sin(t), sp.cos(t), 0]])
        H = (Q * jac * Q.T).subs(at).subs(t, 0)  # rows/cols (r, z, theta)
    return tuple((d, i, j, kinds[sp.simplify(sp.diff(H[i, j], c[d]))])
                 for d in (0, 1) for i in range(3) for j in range(3)
                 if sp.simplify(sp.diff(H[i, j], c[d])) != 0)


def _float(x) -> str:
    return repr(float(sp.N(x, _DIGITS)))


def _tuple(items) -> str:
    items = list(items)
    return "(" + ", ".join(items) + ("," if len(items) == 1 else "") + ")"


def emit_kernel(name, args, exprs, deriv=False):
    """Stages 2-3: cse, then a numpy function returning (..., n) or, for deriv, (..., n, dim)."""
    rows = [[sp.diff(e, a) for e in exprs] for a in args] if deriv else [exprs]
    subs, reduced = sp.cse([sp.factor(e) for r in rows for e in r],
                           symbols=sp.numbered_symbols("t"), order="canonical")
    pr = NumPyPrinter({"fully_qualified_modules": False})
    n, sig = len(exprs), ", ".join(map(str, args))
    what = f"derivatives dN_a/d({sig}); result (..., {n}, {len(args)})" if deriv else \
        f"shape functions N_a({sig}); result (..., {n})"
    out = [f"def {'d' if deriv else ''}shape_{name.lower()}({sig}):", f'    """{name} {what}."""']
    out += [f"    {a} = np.asarray({a}, dtype=float)" for a in args]
    out.append(f"    shape = np.broadcast_shapes({', '.join(f'{a}.shape' for a in args)})")
    out += [f"    {s} = {pr.doprint(e)}" for s, e in subs]
    names = [f"d{a}" for a in args] if deriv else ["N"]
    for i, var in enumerate(names):
        out += [f"    {var} = _stack(shape, ["]
        out += [f"        {pr.doprint(e)}," for e in reduced[i * n:(i + 1) * n]] + ["    ])"]
    ret = f"np.stack([{', '.join(names)}], axis=-1)" if deriv else "N"
    return "\n".join(out + [f"    return {ret}", "", "", ""])


SECTIONS = ("axisymmetric", "plane_strain", "3d")
# section -> the reference coordinates that the dNd<name> kinds differentiate by, in axis order
COORDINATES = {"axisymmetric": ("R", "Z"), "plane_strain": ("R", "Z"), "3d": ("X", "Y", "Z")}
GRADIENT_FUNCTION = '''def gradient_entries(section):
    """Nonzero entries (d, i, j, kind) of the displacement gradient H for the section."""
    if section not in GRADIENT_ENTRIES:
        raise ValueError(f"section must be one of {tuple(GRADIENT_ENTRIES)}, got {section!r}")
    return GRADIENT_ENTRIES[section]
'''
HEADER = '''"""Element kernels and quadrature data -- GENERATED, DO NOT EDIT.

Generator: python -m powdercompact.elements.derive (powdercompact/elements/derive.py)
Inputs: families {families}; hexahedra {hexes}; edges {lines};
        pressure bases {pressure}; 3D pressure bases {pressure3d};
        Gauss-Legendre n = {gauss}; triangle rules of degree {tri};
        displacement-gradient entries for sections {sections}
sympy version: {version}
Check that this file is current with `python -m powdercompact.elements.derive --check`.
"""

import numpy as np


def _stack(shape, entries):
    """Stack entries on a last axis after broadcasting each (constants too) to ``shape``."""
    return np.stack([np.broadcast_to(e, shape) for e in entries], axis=-1)


'''


@functools.cache
def generate_source() -> str:
    """The full text of generated.py; deterministic (fixed order, no timestamps), so it is
    derived once per process."""
    text = HEADER.format(families=", ".join(FAMILY_SPECS), hexes=", ".join(HEX_SPECS),
                         lines=", ".join(LINE_SPECS), pressure=", ".join(PRESSURE_SPECS),
                         pressure3d=", ".join(PRESSURE_SPECS_3D), gauss=list(GAUSS_N),
                         tri=list(TRI_DEGREES), sections=", ".join(SECTIONS),
                         version=sp.__version__)
    text += "# meshio/VTK node order\nREF_NODES = {\n" + "".join(
        f'    "{n}": {_tuple(_tuple(map(_float, x)) for x in nd)},\n'
        for n, (nd, _) in (FAMILY_SPECS | HEX_SPECS).items())
    text += "}\n# edge node order: end, end, middle\nLINE_NODES = {\n" + "".join(
        f'    "{n}": {_tuple(map(_float, nd))},\n' for n, (nd, _) in LINE_SPECS.items())
    text += "}\n\n\n"
    for name, (args, exprs) in definitions().items():
        text += emit_kernel(name, args, exprs)
        if name not in PRESSURE_SPECS and name not in PRESSURE_SPECS_3D:
            text += emit_kernel(name, args, exprs, deriv=True)
    text += "# n -> (points, weights) on [-1, 1]\nGAUSS_LEGENDRE = {\n"
    for n in GAUSS_N:
        x, w = gauss_legendre(n)
        text += f"    {n}: (\n        {_tuple(map(_float, x))},\n"
        text += f"        {_tuple(map(_float, w))},\n    ),\n"
    text += "}\n# degree -> (points (xi, eta), weights); triangle (0,0), (1,0), (0,1), area 1/2\n"
    text += "TRIANGLE_RULES = {\n"
    for d, rule in triangle_rules().items():
        pts = "".join(f"            {_tuple(map(_float, p))},\n" for p, _ in rule)
        text += f"    {d}: (\n        (\n{pts}        ),\n"
        text += f"        {_tuple(_float(w) for _, w in rule)},\n    ),\n"
    text += "}\n# section -> (d, i, j, kind): H_ij = sum_a kind_a u_ad\nGRADIENT_ENTRIES = {\n"
    text += "".join(f'    "{sec}": {gradient_table(sec)},\n' for sec in SECTIONS)
    text += "}\n# section -> reference coordinates named by the dNd<name> kinds, in axis order\n"
    text += "GRADIENT_COORDINATES = {\n" + "".join(
        f'    "{sec}": {_tuple(repr(c) for c in COORDINATES[sec])},\n' for sec in SECTIONS)
    return text + "}\n\n\n" + GRADIENT_FUNCTION


def check(path: str | Path = GENERATED_PATH) -> tuple[bool, str]:
    """Whether ``path`` holds exactly what would be generated, with a message."""
    path = Path(path)
    if not path.exists():
        return False, f"{path} does not exist; run python -m powdercompact.elements.derive"
    if path.read_text() != generate_source():
        return False, f"{path} is stale; run python -m powdercompact.elements.derive"
    return True, f"{path} is current"


def main(argv=None) -> int:
    """CLI: no arguments regenerates; ``--check [PATH]`` returns 1 if PATH is stale."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["--check"]:
        ok, msg = check(*argv[1:2])
        print(msg, file=sys.stdout if ok else sys.stderr)
        return 0 if ok else 1
    with atomic_open(GENERATED_PATH) as fh:
        fh.write(generate_source())
    print(f"wrote {GENERATED_PATH}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
