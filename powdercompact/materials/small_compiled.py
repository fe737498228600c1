"""Small compiled helpers shared by the compiled point loops (numba): what a loop over points
needs per point without allocating, as the numpy forms in materials/tensors.py and section.py."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def log_dd(la, lb):
    """(ln la - ln lb) / (la - lb), stable for la -> lb (tensors.log_divided_difference,
    section.log_dd2): 2/s atanh(r)/r with s = la + lb, r = (la - lb) / s."""
    s = la + lb
    r = (la - lb) / s
    if r == 0.0:
        return 2.0 / s
    return 2.0 / s * (math.atanh(r) / r)


@njit(cache=True, nogil=True)
def inv3(F, out):
    """out = F^-1 by the adjugate; returns det F."""
    c00 = F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1]
    c01 = F[1, 2] * F[2, 0] - F[1, 0] * F[2, 2]
    c02 = F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]
    det = F[0, 0] * c00 + F[0, 1] * c01 + F[0, 2] * c02
    out[0, 0], out[1, 0], out[2, 0] = c00 / det, c01 / det, c02 / det
    out[0, 1] = (F[0, 2] * F[2, 1] - F[0, 1] * F[2, 2]) / det
    out[1, 1] = (F[0, 0] * F[2, 2] - F[0, 2] * F[2, 0]) / det
    out[2, 1] = (F[0, 1] * F[2, 0] - F[0, 0] * F[2, 1]) / det
    out[0, 2] = (F[0, 1] * F[1, 2] - F[0, 2] * F[1, 1]) / det
    out[1, 2] = (F[0, 2] * F[1, 0] - F[0, 0] * F[1, 2]) / det
    out[2, 2] = (F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]) / det
    return det
