"""Dead surface tractions on named edges (2D) and hexahedron faces (3D), reference configuration."""

from __future__ import annotations

import numpy as np


def edge_load(nodes, edges, line_family, traction, section, n_dofs=None):
    """Consistent nodal forces f_a = int N_a t(X) ds (times 2 pi r in axisymmetry).

    edges (n_edges, 2 or 3) ordered (start, end[, mid]); traction(X (..., 2)) -> (..., 2).
    """
    s, w = line_family.quadrature()
    N = line_family.shape(s)  # (g, a)
    dN = line_family.dshape(s)  # (g, a)
    Xe = nodes[edges]  # (n, a, 2)
    X = np.einsum("ga,nai->ngi", N, Xe)
    dXds = np.einsum("ga,nai->ngi", dN, Xe)
    ds = w * np.linalg.norm(dXds, axis=-1)  # (n, g)
    if section == "axisymmetric":
        ds = ds * 2.0 * np.pi * X[..., 0]
    fe = np.einsum("ga,ngi,ng->nai", N, traction(X), ds)
    n_dofs = 2 * len(nodes) if n_dofs is None else n_dofs
    dofs = (edges[..., None] * 2 + np.arange(2)).ravel()
    return np.bincount(dofs, weights=fe.ravel(), minlength=n_dofs)


def radial_pressure(p, centre=(0.0, 0.0)):
    """Traction of a pressure p acting on a circular surface about ``centre``, pushing outwards."""
    c = np.asarray(centre, dtype=float)

    def traction(X):
        d = X - c
        return p * d / np.linalg.norm(d, axis=-1, keepdims=True)

    return traction


def face_load(nodes, faces, face_family, traction, n_dofs=None):
    """Consistent nodal forces f_a = int N_a t(X, n) dA over hexahedron faces (reference
    configuration, dead load).

    faces (n_faces, 4 or 9) in the face family's (Q4, Q9) order, counter-clockwise from
    outside; traction(X (..., 3), n (..., 3) the outward unit normal) -> (..., 3).
    dA = |dX/dxi x dX/deta| dxi deta on the isoparametric face.
    """
    points, w = face_family.quadrature()
    N = face_family.shape(points)  # (g, a)
    dN = face_family.dshape(points)  # (g, a, 2)
    Xe = nodes[faces]  # (n, a, 3)
    X = np.einsum("ga,nai->ngi", N, Xe)
    t = np.einsum("gaj,nai->ngij", dN, Xe)  # (n, g, 3, 2) tangents dX/dxi, dX/deta
    normal = np.cross(t[..., 0], t[..., 1])
    area = np.linalg.norm(normal, axis=-1)  # (n, g)
    fe = np.einsum("ga,ngi,ng->nai", N, traction(X, normal / area[..., None]), w * area)
    n_dofs = 3 * len(nodes) if n_dofs is None else n_dofs
    dofs = (faces[..., None] * 3 + np.arange(3)).ravel()
    return np.bincount(dofs, weights=fe.ravel(), minlength=n_dofs)


def normal_pressure(p):
    """Traction -p n of a pressure p acting on a face with outward normal n (pushing inwards)."""

    def traction(X, n):
        return -p * n

    return traction
