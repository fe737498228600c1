"""Element kernels and quadrature data -- GENERATED, DO NOT EDIT.

Generator: python -m powdercompact.elements.derive (powdercompact/elements/derive.py)
Inputs: families Q4, Q8, Q9, T3, T6; hexahedra H8, H27; edges L2, L3;
        pressure bases P0, P1; 3D pressure bases P0_3D, P1_3D;
        Gauss-Legendre n = [1, 2, 3, 4, 5]; triangle rules of degree [1, 2, 4, 5];
        displacement-gradient entries for sections axisymmetric, plane_strain, 3d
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
    "H8": ((-1.0, -1.0, -1.0), (1.0, -1.0, -1.0), (1.0, 1.0, -1.0), (-1.0, 1.0, -1.0), (-1.0, -1.0, 1.0), (1.0, -1.0, 1.0), (1.0, 1.0, 1.0), (-1.0, 1.0, 1.0)),
    "H27": ((-1.0, -1.0, -1.0), (1.0, -1.0, -1.0), (1.0, 1.0, -1.0), (-1.0, 1.0, -1.0), (-1.0, -1.0, 1.0), (1.0, -1.0, 1.0), (1.0, 1.0, 1.0), (-1.0, 1.0, 1.0), (0.0, -1.0, -1.0), (1.0, 0.0, -1.0), (0.0, 1.0, -1.0), (-1.0, 0.0, -1.0), (0.0, -1.0, 1.0), (1.0, 0.0, 1.0), (0.0, 1.0, 1.0), (-1.0, 0.0, 1.0), (-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0), (-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -1.0), (0.0, 0.0, 1.0), (0.0, 0.0, 0.0)),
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


def shape_h8(xi, eta, zeta):
    """H8 shape functions N_a(xi, eta, zeta); result (..., 8)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape, zeta.shape)
    t0 = xi - 1
    t1 = eta - 1
    t2 = (1/8)*zeta - 1/8
    t3 = t1*t2
    t4 = xi + 1
    t5 = eta + 1
    t6 = t2*t5
    t7 = (1/8)*zeta + 1/8
    t8 = t1*t7
    t9 = t5*t7
    N = _stack(shape, [
        -t0*t3,
        t3*t4,
        -t4*t6,
        t0*t6,
        t0*t8,
        -t4*t8,
        t4*t9,
        -t0*t9,
    ])
    return N


def dshape_h8(xi, eta, zeta):
    """H8 derivatives dN_a/d(xi, eta, zeta); result (..., 8, 3)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape, zeta.shape)
    t0 = eta - 1
    t1 = (1/8)*zeta - 1/8
    t2 = t0*t1
    t3 = eta + 1
    t4 = t1*t3
    t5 = (1/8)*zeta + 1/8
    t6 = t0*t5
    t7 = t3*t5
    t8 = xi - 1
    t9 = t1*t8
    t10 = xi + 1
    t11 = t1*t10
    t12 = t5*t8
    t13 = t10*t5
    t14 = (1/8)*t0
    t15 = t14*t8
    t16 = t10*t14
    t17 = (1/8)*t3
    t18 = t10*t17
    t19 = t17*t8
    dxi = _stack(shape, [
        -t2,
        t2,
        -t4,
        t4,
        t6,
        -t6,
        t7,
        -t7,
    ])
    deta = _stack(shape, [
        -t9,
        t11,
        -t11,
        t9,
        t12,
        -t13,
        t13,
        -t12,
    ])
    dzeta = _stack(shape, [
        -t15,
        t16,
        -t18,
        t19,
        t15,
        -t16,
        t18,
        -t19,
    ])
    return np.stack([dxi, deta, dzeta], axis=-1)


def shape_h27(xi, eta, zeta):
    """H27 shape functions N_a(xi, eta, zeta); result (..., 27)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape, zeta.shape)
    t0 = eta - 1
    t1 = xi - 1
    t2 = zeta - 1
    t3 = t0*t1*t2
    t4 = eta*t3
    t5 = xi*zeta
    t6 = (1/8)*t5
    t7 = t0*t2
    t8 = xi + 1
    t9 = eta*t6
    t10 = t8*t9
    t11 = eta + 1
    t12 = t11*t8
    t13 = t2*t9
    t14 = t1*t11
    t15 = zeta + 1
    t16 = t0*t15
    t17 = t1*t16
    t18 = t12*t15
    t19 = t14*t15
    t20 = (1/4)*zeta
    t21 = t4*t8
    t22 = (1/4)*t5
    t23 = eta*t20
    t24 = t1*t23
    t25 = t11*t3
    t26 = t0*t18
    t27 = (1/4)*xi
    t28 = t15*t27
    t29 = eta*t2*t27
    t30 = (1/2)*xi
    t31 = (1/2)*t1
    N = _stack(shape, [
        t4*t6,
        t10*t7,
        t12*t13,
        t13*t14,
        t17*t9,
        t10*t16,
        t18*t9,
        t19*t9,
        -t20*t21,
        -t12*t22*t7,
        -t12*t2*t24,
        -t22*t25,
        -t17*t23*t8,
        -t22*t26,
        -t18*t24,
        -t14*t16*t22,
        -t28*t4,
        -eta*t28*t7*t8,
        -t18*t29,
        -t19*t29,
        t15*t25*t30,
        t18*t30*t7,
        (1/2)*t15*t21,
        eta*t18*t2*t31,
        (1/2)*t12*t3*zeta,
        t26*t31*zeta,
        -t18*t3,
    ])
    return N


def dshape_h27(xi, eta, zeta):
    """H27 derivatives dN_a/d(xi, eta, zeta); result (..., 27, 3)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape, zeta.shape)
    t0 = 2*xi
    t1 = t0 - 1
    t2 = (1/8)*t1
    t3 = eta - 1
    t4 = zeta - 1
    t5 = eta*t4
    t6 = t5*zeta
    t7 = t3*t6
    t8 = t0 + 1
    t9 = (1/8)*t8
    t10 = eta + 1
    t11 = t10*t5
    t12 = t11*zeta
    t13 = zeta + 1
    t14 = eta*t13
    t15 = t14*t2
    t16 = t3*zeta
    t17 = t14*t9
    t18 = t10*zeta
    t19 = t3*xi
    t20 = (1/2)*t6
    t21 = (1/4)*t3
    t22 = t18*t21
    t23 = t4*t8
    t24 = (1/2)*xi
    t25 = t1*t22
    t26 = t13*t19
    t27 = (1/2)*eta
    t28 = t27*zeta
    t29 = t13*t8
    t30 = t13*xi
    t31 = t21*t5
    t32 = t1*t13
    t33 = (1/4)*t11
    t34 = (1/2)*t4
    t35 = t10*t3
    t36 = t13*t35
    t37 = t18*t19
    t38 = xi - 1
    t39 = t38*xi
    t40 = (1/8)*zeta
    t41 = 2*eta
    t42 = t41 - 1
    t43 = t4*t42
    t44 = t40*t43
    t45 = xi + 1
    t46 = t45*xi
    t47 = t41 + 1
    t48 = t40*t47
    t49 = t4*t48
    t50 = t30*t38
    t51 = t40*t42
    t52 = t30*t45
    t53 = (1/4)*t43
    t54 = t38*t45
    t55 = t54*zeta
    t56 = (1/4)*t55
    t57 = t47*t56
    t58 = t13*t42
    t59 = (1/4)*t4*t47
    t60 = t30*t5
    t61 = t34*t54
    t62 = eta*t54
    t63 = t62*zeta
    t64 = (1/8)*eta
    t65 = 2*zeta
    t66 = t65 - 1
    t67 = t19*t66
    t68 = t38*t67
    t69 = t45*t64
    t70 = t10*t64
    t71 = t66*t70
    t72 = t65 + 1
    t73 = t19*t72
    t74 = t38*t73
    t75 = t70*t72
    t76 = t62*t66
    t77 = (1/4)*t10
    t78 = t45*t77
    t79 = t62*t72
    t80 = t19*t28
    t81 = eta*t18*t24
    t82 = t35*t54
    t83 = (1/2)*t82
    dxi = _stack(shape, [
        t2*t7,
        t7*t9,
        t12*t9,
        t12*t2,
        t15*t16,
        t16*t17,
        t17*t18,
        t15*t18,
        -t19*t20,
        -t22*t23,
        -t12*t24,
        -t25*t4,
        -t26*t28,
        -t22*t29,
        -t18*t27*t30,
        -t13*t25,
        -t31*t32,
        -t29*t31,
        -t29*t33,
        -t32*t33,
        t32*t34*t35,
        (1/2)*t23*t36,
        t26*t5,
        t11*t30,
        t37*t4,
        t18*t26,
        -t0*t36*t4,
    ])
    deta = _stack(shape, [
        t39*t44,
        t44*t46,
        t46*t49,
        t39*t49,
        t50*t51,
        t51*t52,
        t48*t52,
        t48*t50,
        -t53*t55,
        -t20*t46,
        -t4*t57,
        -t20*t39,
        -t56*t58,
        -t28*t52,
        -t13*t57,
        -t28*t50,
        -t50*t53,
        -t52*t53,
        -t52*t59,
        -t50*t59,
        t38*t60,
        t45*t60,
        t58*t61,
        t13*t47*t61,
        t54*t6,
        t13*t63,
        -t13*t4*t41*t54,
    ])
    dzeta = _stack(shape, [
        t64*t68,
        t67*t69,
        t46*t71,
        t39*t71,
        t64*t74,
        t69*t73,
        t46*t75,
        t39*t75,
        -t21*t76,
        -t67*t78,
        -t76*t77,
        -t68*t77,
        -t21*t79,
        -t73*t78,
        -t77*t79,
        -t74*t77,
        -t38*t80,
        -t45*t80,
        -t45*t81,
        -t38*t81,
        t37*t38,
        t37*t45,
        t3*t63,
        t18*t62,
        t66*t83,
        t72*t83,
        -t65*t82,
    ])
    return np.stack([dxi, deta, dzeta], axis=-1)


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


def shape_p0_3d(xi, eta, zeta):
    """P0_3D shape functions N_a(xi, eta, zeta); result (..., 1)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape, zeta.shape)
    N = _stack(shape, [
        1,
    ])
    return N


def shape_p1_3d(xi, eta, zeta):
    """P1_3D shape functions N_a(xi, eta, zeta); result (..., 4)."""
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    shape = np.broadcast_shapes(xi.shape, eta.shape, zeta.shape)
    N = _stack(shape, [
        1,
        xi,
        eta,
        zeta,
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
    "3d": ((0, 0, 0, 'dNdX'), (0, 0, 1, 'dNdY'), (0, 0, 2, 'dNdZ'), (1, 1, 0, 'dNdX'), (1, 1, 1, 'dNdY'), (1, 1, 2, 'dNdZ'), (2, 2, 0, 'dNdX'), (2, 2, 1, 'dNdY'), (2, 2, 2, 'dNdZ')),
}
# section -> reference coordinates named by the dNd<name> kinds, in axis order
GRADIENT_COORDINATES = {
    "axisymmetric": ('R', 'Z'),
    "plane_strain": ('R', 'Z'),
    "3d": ('X', 'Y', 'Z'),
}


def gradient_entries(section):
    """Nonzero entries (d, i, j, kind) of the displacement gradient H for the section."""
    if section not in GRADIENT_ENTRIES:
        raise ValueError(f"section must be one of {tuple(GRADIENT_ENTRIES)}, got {section!r}")
    return GRADIENT_ENTRIES[section]
