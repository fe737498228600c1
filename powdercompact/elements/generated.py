"""Element kernels and quadrature data -- GENERATED, DO NOT EDIT.

Generator: python -m powdercompact.elements.derive (powdercompact/elements/derive.py)
Inputs: families Q4, Q8, Q9, T3, T6; edges L2, L3; pressure bases P0, P1;
        Gauss-Legendre n = [1, 2, 3, 4, 5]; triangle rules of degree [1, 2, 4, 5];
        displacement-gradient entries for sections axisymmetric, plane_strain
sympy version: 1.14.0
Check that this file is current with `python -m powdercompact.elements.derive --check`.
"""

import numpy as np


def _stack(shape, entries):
    """Stack entries on a last axis after broadcasting each (constants too) to ``shape``."""
    return np.stack([np.broadcast_to(e, shape) for e in entries], axis=-1)


# meshio/VTK node order
REF_NODES = {
    "Q4": ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)),
    "Q8": ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)),
    "Q9": ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, 0.0)),
    "T3": ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)),
    "T6": ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5)),
}
# edge node order: end, end, middle
LINE_NODES = {
    "L2": (-1.0, 1.0),
    "L3": (-1.0, 1.0, 0.0),
}


def shape_q4(xi, eta):
    """Q4 shape functions N_a(xi, eta); result (..., 4)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = xi - 1
    t1 = (1/4)*eta - 1/4
    t2 = xi + 1
    t3 = (1/4)*eta + 1/4
    N = _stack(shape, [
        t0*t1,
        -t1*t2,
        t2*t3,
        -t0*t3,
    ])
    return N


def dshape_q4(xi, eta):
    """Q4 derivatives dN_a/d(xi, eta); result (..., 4, 2)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = (1/4)*(eta - 1)
    t1 = (1/4)*(eta + 1)
    t2 = (1/4)*(xi - 1)
    t3 = (1/4)*(xi + 1)
    dxi = _stack(shape, [
        t0,
        -t0,
        t1,
        -t1,
    ])
    deta = _stack(shape, [
        t2,
        -t3,
        t3,
        -t2,
    ])
    return np.stack([dxi, deta], axis=-1)


def shape_q8(xi, eta):
    """Q8 shape functions N_a(xi, eta); result (..., 8)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = xi - 1
    t1 = xi + 1
    t2 = eta - 1
    t3 = (1/4)*t2
    t4 = eta + 1
    t5 = (1/4)*t4
    t6 = (1/2)*t1*t2
    t7 = (1/2)*t0*t4
    N = _stack(shape, [
        -t0*t3*(eta + t1),
        t1*t3*(t4 - xi),
        t1*t5*(t2 + xi),
        -t0*t5*(eta - t1),
        t0*t6,
        -t4*t6,
        -t1*t7,
        t2*t7,
    ])
    return N


def dshape_q8(xi, eta):
    """Q8 derivatives dN_a/d(xi, eta); result (..., 8, 2)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = 2*xi
    t1 = eta + t0
    t2 = eta - 1
    t3 = (1/4)*t2
    t4 = eta - t0
    t5 = eta + 1
    t6 = (1/4)*t5
    t7 = (1/2)*t2*t5
    t8 = xi - 1
    t9 = 2*eta
    t10 = (1/4)*t9 + (1/4)*xi
    t11 = xi + 1
    t12 = (1/4)*t9 - 1/4*xi
    t13 = (1/2)*t11*t8
    dxi = _stack(shape, [
        -t1*t3,
        t3*t4,
        t1*t6,
        -t4*t6,
        t2*xi,
        -t7,
        -t5*xi,
        t7,
    ])
    deta = _stack(shape, [
        -t10*t8,
        t11*t12,
        t10*t11,
        -t12*t8,
        t13,
        -eta*t11,
        -t13,
        eta*t8,
    ])
    return np.stack([dxi, deta], axis=-1)


def shape_q9(xi, eta):
    """Q9 shape functions N_a(xi, eta); result (..., 9)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = eta - 1
    t1 = xi - 1
    t2 = t0*t1
    t3 = eta*t2
    t4 = (1/4)*xi
    t5 = xi + 1
    t6 = eta*t4
    t7 = eta + 1
    t8 = t5*t7
    t9 = (1/2)*t8
    N = _stack(shape, [
        t3*t4,
        t0*t5*t6,
        t6*t8,
        t1*t6*t7,
        -1/2*t3*t5,
        -t0*t9*xi,
        -eta*t1*t9,
        -1/2*t2*t7*xi,
        t2*t8,
    ])
    return N


def dshape_q9(xi, eta):
    """Q9 derivatives dN_a/d(xi, eta); result (..., 9, 2)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = (1/4)*eta
    t1 = eta - 1
    t2 = 2*xi
    t3 = t2 - 1
    t4 = t1*t3
    t5 = t2 + 1
    t6 = t0*t5
    t7 = eta + 1
    t8 = eta*xi
    t9 = (1/2)*t7
    t10 = (1/4)*xi
    t11 = xi - 1
    t12 = 2*eta
    t13 = t12 - 1
    t14 = t11*t13
    t15 = xi + 1
    t16 = t10*t15
    t17 = t12 + 1
    t18 = t11*t17
    t19 = (1/2)*t15
    dxi = _stack(shape, [
        t0*t4,
        t1*t6,
        t6*t7,
        t0*t3*t7,
        -t1*t8,
        -t1*t5*t9,
        -t7*t8,
        -t4*t9,
        t1*t2*t7,
    ])
    deta = _stack(shape, [
        t10*t14,
        t13*t16,
        t16*t17,
        t10*t18,
        -t14*t19,
        -t15*t8,
        -t18*t19,
        -t11*t8,
        t11*t12*t15,
    ])
    return np.stack([dxi, deta], axis=-1)


def shape_t3(xi, eta):
    """T3 shape functions N_a(xi, eta); result (..., 3)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    N = _stack(shape, [
        -eta - xi + 1,
        xi,
        eta,
    ])
    return N


def dshape_t3(xi, eta):
    """T3 derivatives dN_a/d(xi, eta); result (..., 3, 2)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    dxi = _stack(shape, [
        -1,
        1,
        0,
    ])
    deta = _stack(shape, [
        -1,
        0,
        1,
    ])
    return np.stack([dxi, deta], axis=-1)


def shape_t6(xi, eta):
    """T6 shape functions N_a(xi, eta); result (..., 6)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = eta + xi - 1
    t1 = 2*eta
    t2 = 2*xi - 1
    t3 = 4*xi
    N = _stack(shape, [
        t0*(t1 + t2),
        t2*xi,
        eta*(t1 - 1),
        -t0*t3,
        eta*t3,
        -4*eta*t0,
    ])
    return N


def dshape_t6(xi, eta):
    """T6 derivatives dN_a/d(xi, eta); result (..., 6, 2)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    t0 = 4*eta
    t1 = 4*xi
    t2 = t0 + t1 - 3
    dxi = _stack(shape, [
        t2,
        t1 - 1,
        0,
        -4*(eta + 2*xi - 1),
        t0,
        -t0,
    ])
    deta = _stack(shape, [
        t2,
        0,
        t0 - 1,
        -t1,
        t1,
        -4*(2*eta + xi - 1),
    ])
    return np.stack([dxi, deta], axis=-1)


def shape_l2(s):
    """L2 shape functions N_a(s); result (..., 2)."""
    s = np.asarray(s, dtype=float)
    shape = np.broadcast_shapes(s.shape)
    N = _stack(shape, [
        -1/2*(s - 1),
        (1/2)*(s + 1),
    ])
    return N


def dshape_l2(s):
    """L2 derivatives dN_a/d(s); result (..., 2, 1)."""
    s = np.asarray(s, dtype=float)
    shape = np.broadcast_shapes(s.shape)
    ds = _stack(shape, [
        -1/2,
        1/2,
    ])
    return np.stack([ds], axis=-1)


def shape_l3(s):
    """L3 shape functions N_a(s); result (..., 3)."""
    s = np.asarray(s, dtype=float)
    shape = np.broadcast_shapes(s.shape)
    t0 = s - 1
    t1 = (1/2)*s
    t2 = s + 1
    N = _stack(shape, [
        t0*t1,
        t1*t2,
        -t0*t2,
    ])
    return N


def dshape_l3(s):
    """L3 derivatives dN_a/d(s); result (..., 3, 1)."""
    s = np.asarray(s, dtype=float)
    shape = np.broadcast_shapes(s.shape)
    t0 = 2*s
    ds = _stack(shape, [
        (1/2)*t0 - 1/2,
        (1/2)*t0 + 1/2,
        -t0,
    ])
    return np.stack([ds], axis=-1)


def shape_p0(xi, eta):
    """P0 shape functions N_a(xi, eta); result (..., 1)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    N = _stack(shape, [
        1,
    ])
    return N


def shape_p1(xi, eta):
    """P1 shape functions N_a(xi, eta); result (..., 3)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape)
    N = _stack(shape, [
        1,
        xi,
        eta,
    ])
    return N


# n -> (points, weights) on [-1, 1]
GAUSS_LEGENDRE = {
    1: (
        (0.0,),
        (2.0,),
    ),
    2: (
        (-0.5773502691896257, 0.5773502691896257),
        (1.0, 1.0),
    ),
    3: (
        (-0.7745966692414834, 0.0, 0.7745966692414834),
        (0.5555555555555556, 0.8888888888888888, 0.5555555555555556),
    ),
    4: (
        (-0.8611363115940526, -0.33998104358485626, 0.33998104358485626, 0.8611363115940526),
        (0.34785484513745385, 0.6521451548625461, 0.6521451548625461, 0.34785484513745385),
    ),
    5: (
        (-0.906179845938664, -0.5384693101056831, 0.0, 0.5384693101056831, 0.906179845938664),
        (0.23692688505618908, 0.47862867049936647, 0.5688888888888889, 0.47862867049936647, 0.23692688505618908),
    ),
}
# degree -> (points (xi, eta), weights); triangle (0,0), (1,0), (0,1), area 1/2
TRIANGLE_RULES = {
    1: (
        (
            (0.3333333333333333, 0.3333333333333333),
        ),
        (0.5,),
    ),
    2: (
        (
            (0.16666666666666666, 0.16666666666666666),
            (0.6666666666666666, 0.16666666666666666),
            (0.16666666666666666, 0.6666666666666666),
        ),
        (0.16666666666666666, 0.16666666666666666, 0.16666666666666666),
    ),
    4: (
        (
            (0.4459484909159649, 0.4459484909159649),
            (0.10810301816807023, 0.4459484909159649),
            (0.4459484909159649, 0.10810301816807023),
            (0.09157621350977074, 0.09157621350977074),
            (0.8168475729804585, 0.09157621350977074),
            (0.09157621350977074, 0.8168475729804585),
        ),
        (0.11169079483900574, 0.11169079483900574, 0.11169079483900574, 0.054975871827660935, 0.054975871827660935, 0.054975871827660935),
    ),
    5: (
        (
            (0.3333333333333333, 0.3333333333333333),
            (0.10128650732345634, 0.10128650732345634),
            (0.7974269853530873, 0.10128650732345634),
            (0.10128650732345634, 0.7974269853530873),
            (0.4701420641051151, 0.4701420641051151),
            (0.05971587178976982, 0.4701420641051151),
            (0.4701420641051151, 0.05971587178976982),
        ),
        (0.1125, 0.06296959027241357, 0.06296959027241357, 0.06296959027241357, 0.0661970763942531, 0.0661970763942531, 0.0661970763942531),
    ),
}
# section -> (d, i, j, kind): H_ij = sum_a kind_a u_ad
GRADIENT_ENTRIES = {
    "axisymmetric": ((0, 0, 0, 'dNdR'), (0, 0, 1, 'dNdZ'), (0, 2, 2, 'N/R'), (1, 1, 0, 'dNdR'), (1, 1, 1, 'dNdZ')),
    "plane_strain": ((0, 0, 0, 'dNdR'), (0, 0, 1, 'dNdZ'), (1, 1, 0, 'dNdR'), (1, 1, 1, 'dNdZ')),
}


def gradient_entries(section):
    """Nonzero entries (d, i, j, kind) of the displacement gradient H for the section."""
    if section not in GRADIENT_ENTRIES:
        raise ValueError(f"section must be one of {tuple(GRADIENT_ENTRIES)}, got {section!r}")
    return GRADIENT_ENTRIES[section]
