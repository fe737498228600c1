"""The unit cell's quarter disk: a graded O-grid ("butterfly") of a core and two curved patches.

Read as (x, y) the same mesh is the quadrant of a cylinder's cross-section in plane strain.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from powdercompact.mesh.annulus import polar
from powdercompact.mesh.base import Mesh
from powdercompact.mesh.rectangle import chain_edges, grid_mesh, grid_params, stretch

N0 = 2  # cells along each core side (= along each half of the arc) at level 0
M0 = 2  # cells across each curved patch (core to surface) at level 0


def graded_sizes(mesh, R0, level, grading, radial_grading, n0, m0) -> None:
    """Check and set the size and gradings of a graded sphere mesh (the quarter disk or the
    octant): n cells along each core side and m across the patches, both doubling per level."""
    if R0 <= 0 or level < 0 or grading <= 0 or radial_grading <= 0:
        raise ValueError(f"need R0 > 0, level >= 0, gradings > 0; got R0={R0}, "
                         f"level={level}, grading={grading}, radial_grading={radial_grading}")
    mesh.R0, mesh.level = float(R0), int(level)
    mesh.grading, mesh.radial_grading = float(grading), float(radial_grading)
    mesh.n, mesh.m = n0 * 2**mesh.level, m0 * 2**mesh.level


CORE = 0.5  # the core's corners on the axes, (CORE, 0) and (0, CORE), in units of R0
# the core's corner on the diagonal is (DIAG, DIAG) * CORE: where core and patches meet at 120 deg
DIAG = 0.5 + np.sqrt(3.0) / 6.0


def _line(p, q, t):
    """Points (1 - t) p + t q, exact at both ends."""
    t = np.asarray(t)[:, None]
    return (1.0 - t) * np.asarray(p, float) + t * np.asarray(q, float)


def transfinite(bottom, top, left, right, ub, ut, vl, vr) -> np.ndarray:
    """Transfinite (Coons) interpolation of four edge node rows into a grid X[i, j] (Ni, Nj, 2).

    ``bottom``/``top`` (Ni, 2) run along i at edge parameters ``ub``/``ut`` in [0, 1];
    ``left``/``right`` (Nj, 2) along j at ``vl``/``vr``. Opposite edges may be spaced
    differently: node (i, j) takes the (u, v) where the line joining bottom ub_i to top ut_i
    meets the line joining left vl_j to right vr_j (u = ub + v (ut - ub), v = vl + u (vr - vl)),
    then X = (1-u) L + u R + (1-v) B + v T - bilinear corners. Edge rows are kept exactly.
    """
    du, dv = (ut - ub)[:, None], (vr - vl)[None, :]
    u = (ub[:, None] + vl[None, :] * du) / (1.0 - du * dv)  # (Ni, Nj)
    v = vl[None, :] + u * dv
    u, v = u[..., None], v[..., None]
    corners = ((1 - u) * (1 - v) * bottom[0] + u * (1 - v) * bottom[-1]
               + (1 - u) * v * top[0] + u * v * top[-1])
    X = ((1 - u) * left[None] + u * right[None] + (1 - v) * bottom[:, None] + v * top[:, None]
         - corners)
    X[:, 0], X[:, -1], X[0, :], X[-1, :] = bottom, top, left, right
    return X


def merge_patches(parts, tol):
    """Join patches (nodes, cells, ids) into one mesh, fusing nodes closer than ``tol``."""
    offsets = np.cumsum([0] + [len(p[0]) for p in parts])
    nodes = np.concatenate([p[0] for p in parts])
    cells = np.concatenate([p[1] + o for p, o in zip(parts, offsets, strict=False)])
    grids = [np.where(p[2] >= 0, p[2] + o, -1) for p, o in zip(parts, offsets, strict=False)]
    pairs = cKDTree(nodes).query_pairs(tol, output_type="ndarray")  # (pair, 2), i < j
    rep = np.arange(len(nodes))
    np.minimum.at(rep, pairs[:, 1], pairs[:, 0])  # every coincident group maps to its lowest id
    keep = rep == np.arange(len(nodes))
    new = (np.cumsum(keep) - 1)[rep]
    return nodes[keep], new[cells], [np.where(g >= 0, new[g], -1) for g in grids]


class QuarterDisk(Mesh):
    """The quarter disk 0 <= r, 0 <= z, r^2 + z^2 <= R0^2, all-quadrilateral (or split) O-grid.

    A core quadrilateral (0,0), (c,0), (d,d), (0,c) with c = 0.5 R0 and d = 0.789 c (three
    patches meet at 120 degrees) and two curved patches, from the core to the arc below and above
    45 degrees, each made by transfinite interpolation. Level L has n = 2^(L+1) cells along each
    core side and each half of the arc and n across each curved patch: 3 n^2 cells, i.e. 12, 48,
    192, 768, 3072 for L = 0..4. Every node of level L is a node of level L + 1.

    Grading (the maps are fixed, so refinement keeps it): along the arc, cell sizes grow
    geometrically from the equator (R0, 0) and the pole (0, R0) to 45 degrees; ``grading`` G is
    the fine-mesh limit of (arc of the cell at 45 degrees)/(arc of the cell at the pole), exactly
    G^((n-1)/n) on a mesh. The first cell at the pole spans (pi/4) R0 (G^(1/n) - 1)/(G - 1) of
    arc, e.g. 0.058 R0 for L = 2, G = 3 (uniform: 0.098 R0). Radially the patch cells shrink
    towards the surface: ``radial_grading`` Gr is the same ratio of innermost to surface cell.
    Midside and centre nodes follow the same maps, so surface nodes lie on the circle.

    Node sets "axis" (r = 0), "symmetry" (z = 0), "surface" (ids increase with angle from the
    equator to the pole), "pole", "equator". Edge sets "symmetry" (centre -> equator),
    "surface" (equator -> pole) and "axis" (pole -> centre): counter-clockwise around the region.
    """

    def __init__(self, R0=1.0, level=2, element="Q4", grading=3.0, radial_grading=1.5):
        graded_sizes(self, R0, level, grading, radial_grading, N0, M0)
        super().__init__(element)

    def _edge_params(self):
        """Graded parameters along the arc halves (fine at 0) and across the patches (fine at 1)."""
        arc = stretch(grid_params(self.n, self.element), np.log(self.grading))
        rad = 1.0 - stretch(1.0 - grid_params(self.m, self.element), np.log(self.radial_grading))
        return arc, rad

    def _patches(self):
        """Grids of the core, the equator patch (below 45 deg) and the pole patch (above)."""
        R0, c = self.R0, CORE * self.R0
        P0, P1, P2, P3 = (0.0, 0.0), (c, 0.0), (DIAG * c, DIAG * c), (0.0, c)
        E, N, D = (R0, 0.0), (0.0, R0), polar(R0, np.pi / 4)
        t, (arc, rad) = grid_params(self.n, self.element), self._edge_params()
        core = transfinite(_line(P0, P1, t), _line(P3, P2, arc), _line(P0, P3, t),
                           _line(P1, P2, arc), t, arc, t, arc)
        below = transfinite(_line(P1, E, rad), _line(P2, D, rad), _line(P1, P2, arc),
                            polar(R0, np.pi / 4 * arc), rad, rad, arc, arc)
        above = transfinite(_line(P3, P2, arc), polar(R0, np.pi / 2 - np.pi / 4 * arc),
                            _line(P3, N, rad), _line(P2, D, rad), arc, arc, rad, rad)
        return core, below, above

    def _build(self):
        parts = [grid_mesh(X, self.element) for X in self._patches()]
        nodes, cells, (core, below, above) = merge_patches(parts, 1e-9 * self.R0)
        seqs = {
            "symmetry": np.concatenate([core[:, 0], below[1:, 0]]),
            "surface": np.concatenate([below[-1, :], above[-2::-1, -1]]),
            "axis": np.concatenate([above[0, ::-1], core[0, -2::-1]]),
        }
        return surface_last(nodes, cells, seqs, self.element)


def surface_last(nodes, cells, seqs, element):
    """(nodes, cells, node_sets, edge_sets) renumbered so that the surface nodes come last, in
    order of angle (their sorted ids follow the arc: the unit cell reads them so), from the
    ordered boundary node rows ``seqs`` ("symmetry", "surface", "axis")."""
    rest = np.setdiff1d(np.arange(len(nodes)), seqs["surface"])
    order = np.concatenate([rest, seqs["surface"]])
    new = np.empty_like(order)
    new[order] = np.arange(len(order))
    seqs = {k: new[v] for k, v in seqs.items()}
    node_sets = dict(seqs, pole=seqs["surface"][-1:], equator=seqs["surface"][:1])
    edge_sets = {k: chain_edges(v, element) for k, v in seqs.items()}
    return nodes[order], new[cells], node_sets, edge_sets
