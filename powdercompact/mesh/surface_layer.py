"""The quarter disk with a fine surface layer over its coarse O-grid: conforming 1-to-2 rows.

The contact measures' saw-tooth is set by the spacing of the surface nodes (docs/theory.md
section 9), and the O-grid ties the arc's cells to its core's. Here the core and the inner part
of both curved patches keep the level-L O-grid; towards the surface each patch gets rows of
1-to-2 transition cells (two coarse edges to four fine ones, all quadrilaterals, no hanging
node), then a few regular rows at the finest spacing, so the surface has
``surface_refinement`` times as many cells without refining the interior.
"""

from __future__ import annotations

import numpy as np

from powdercompact.elements import get_family
from powdercompact.mesh.annulus import polar
from powdercompact.mesh.base import MeshError, is_quadratic
from powdercompact.mesh.quarter_disk import CORE, DIAG, QuarterDisk, merge_patches, surface_last
from powdercompact.mesh.rectangle import (
    _compact,
    grid_mesh,
    grid_params,
    quad_family_cells,
    stretch,
)
from powdercompact.mesh.solid import jacobian_determinants

REFINEMENTS = (1, 2, 4, 8, 16)  # allowed surface refinements (powers of 2: one 1-to-2 row each)
SURFACE_ROWS = 2  # regular rows of the finest cells under the surface
MAX_BAND = 0.5  # the transition band takes at most this fraction of a patch's radial parameter

# The 1-to-2 template over two coarse edges, in units of the coarse edge (along) and of the
# row's thickness (across): corners B0 B1 B2 on the coarse side, T0..T4 on the fine side and
# three inner nodes L, C, R; six quadrilaterals, counter-clockwise with "along" to the right.
_TEMPLATE_POINTS = {"B0": (0.0, 0.0), "B1": (1.0, 0.0), "B2": (2.0, 0.0),
                    "T0": (0.0, 1.0), "T1": (0.5, 1.0), "T2": (1.0, 1.0), "T3": (1.5, 1.0),
                    "T4": (2.0, 1.0), "L": (0.5, 0.5), "C": (1.0, 0.6), "R": (1.5, 0.5)}
_TEMPLATE_CELLS = [("B0", "L", "T1", "T0"), ("L", "C", "T2", "T1"), ("C", "R", "T3", "T2"),
                   ("R", "B2", "T4", "T3"), ("B0", "B1", "C", "L"), ("B1", "B2", "R", "C")]
TEMPLATE = np.array([[_TEMPLATE_POINTS[k] for k in cell] for cell in _TEMPLATE_CELLS])  # (6, 4, 2)
_FLIP = {4: [0, 3, 2, 1], 9: [0, 3, 2, 1, 7, 6, 5, 4, 8]}  # the same cell, clockwise <-> ccw


def _line(p, q):
    p, q = np.asarray(p, float), np.asarray(q, float)
    return lambda t: (1.0 - t[:, None]) * p + t[:, None] * q


def coons(bottom, top, left, right, u, v) -> np.ndarray:
    """Coons patch X(u, v) of four edge curves (functions of an (k,) parameter to (k, 2)):
    bottom/top run along u at v = 0/1, left/right along v at u = 0/1 (the map QuarterDisk's
    transfinite grids sample, here evaluated at any points)."""
    zero, one = np.zeros(1), np.ones(1)
    b0, b1, t0, t1 = bottom(zero)[0], bottom(one)[0], top(zero)[0], top(one)[0]
    U, V = u[:, None], v[:, None]
    corners = (1 - U) * (1 - V) * b0 + U * (1 - V) * b1 + (1 - U) * V * t0 + U * V * t1
    return ((1 - U) * left(v) + U * right(v) + (1 - V) * bottom(u) + V * top(u) - corners)


def row_cells(n_coarse: int, w0: float, tau: float) -> np.ndarray:
    """Parameter quadrilaterals (6 n_coarse / 2, 4, 2) of one 1-to-2 row: ``n_coarse`` edges of
    1/n_coarse along t in [0, 1] at w = w0 to twice as many at w = w0 + tau."""
    delta = 1.0 / n_coarse
    t0 = 2.0 * delta * np.arange(n_coarse // 2)
    along = t0[:, None, None] + delta * TEMPLATE[None, :, :, 0]
    across = w0 + tau * np.broadcast_to(TEMPLATE[None, :, :, 1], along.shape)
    return np.stack([along, across], axis=-1).reshape(-1, 4, 2)


def grid_cells(t, w) -> np.ndarray:
    """Parameter quadrilaterals of the regular grid of corner parameters t (along) x w (across)."""
    i, j = np.meshgrid(np.arange(len(t) - 1), np.arange(len(w) - 1), indexing="ij")
    i, j = i.ravel(), j.ravel()
    ti = np.stack([t[i], t[i + 1], t[i + 1], t[i]], axis=1)
    wj = np.stack([w[j], w[j], w[j + 1], w[j + 1]], axis=1)
    return np.stack([ti, wj], axis=-1)


def quad_points(P, quadratic: bool) -> np.ndarray:
    """The quad9-local nodes (cell, 9, 2) of parameter quadrilaterals P (cell, 4, 2): corners,
    edge midpoints and the corner mean (in the parameters, so the map curves them); corners
    only (cell, 4, 2) for the linear families."""
    if not quadratic:
        return P
    mids = 0.5 * (P + np.roll(P, -1, axis=1))
    return np.concatenate([P, mids, P.mean(axis=1, keepdims=True)], axis=1)


def layer_options(surface_refinement, surface_rows, allowed, where="") -> tuple[int, int]:
    """(surface_refinement, surface_rows) as integers, or a ValueError that names the allowed
    values (``where``: the mesh they are for, in the message)."""
    if surface_refinement not in allowed:
        raise ValueError(f"surface_refinement must be one of {allowed}{where}, "
                         f"got {surface_refinement!r}")
    if int(surface_rows) != surface_rows or surface_rows < 1:
        raise ValueError(f"surface_rows must be an integer >= 1, got {surface_rows!r}")
    return int(surface_refinement), int(surface_rows)


class SurfaceLayerDisk(QuarterDisk):
    """The quarter disk of ``QuarterDisk(R0, level, element, grading, radial_grading)`` with
    ``surface_refinement`` (1, 2, 4, 8, 16) times as many cells along the surface.

    Each curved patch is mapped from (t, w) in [0, 1]^2 (t along the arc, uniform before the arc
    grading's stretch; w from the core, 0, to the surface, 1) by its Coons map. The level-L grid
    fills w <= w_c, then k = log2(surface_refinement) rows of 1-to-2 templates (6 cells per two
    coarse edges) and SURFACE_ROWS regular rows at the finest spacing reach the surface. A
    template row is as thick as its coarse edge at the graded end (equator or pole), where
    contact starts, so its cells are about square there (the band at most MAX_BAND of w).
    Refinement 1 is QuarterDisk itself. Node and edge sets are QuarterDisk's; every node on the
    surface lies on the circle. Q4, Q8, Q9, T3 and T6 (triangles split the quadrilaterals).
    """

    def __init__(self, R0=1.0, level=2, element="Q4", grading=3.0, radial_grading=1.5,
                 surface_refinement=2, surface_rows=SURFACE_ROWS):
        self.surface_refinement, self.surface_rows = layer_options(
            surface_refinement, surface_rows, REFINEMENTS)
        super().__init__(R0, level, element, grading, radial_grading)

    @property
    def transitions(self) -> int:
        """Number of 1-to-2 rows: log2(surface_refinement)."""
        return int(round(np.log2(self.surface_refinement)))

    def band(self) -> tuple[float, list[float], float]:
        """(w_c, template row thicknesses, regular row thickness) in the patch parameter w.

        The coarse edge at the graded end spans (pi/4) R0 s(1/n) of arc and w runs over about
        R0/2 of radius (core corner to equator), so a square cell there is (pi/2) s(1/n) thick.
        """
        k = self.transitions
        tau0 = 0.5 * np.pi * float(stretch(1.0 / self.n, np.log(self.grading)))
        taus = [tau0 / 2**j for j in range(k)]
        fine = tau0 / 2**k
        total = sum(taus) + self.surface_rows * fine
        scale = min(1.0, MAX_BAND / total)
        return 1.0 - scale * total, [scale * t for t in taus], scale * fine

    def _maps(self):
        """The Coons maps (s, w) -> x of the patch below 45 degrees and the one above; s is the
        graded arc parameter (0 at the equator / the pole, 1 at 45 degrees)."""
        R0, c = self.R0, CORE * self.R0
        P1, P2, P3 = (c, 0.0), (DIAG * c, DIAG * c), (0.0, c)
        E, N, D = (R0, 0.0), (0.0, R0), polar(R0, np.pi / 4)

        def below(s, w):  # QuarterDisk's patch below 45 degrees: u = w (radial), v = s (arc)
            arc = lambda v: polar(R0, np.pi / 4 * v)  # noqa: E731
            return coons(_line(P1, E), _line(P2, D), _line(P1, P2), arc, w, s)

        def above(s, w):  # the patch above 45 degrees: u = s (arc from the pole), v = w
            arc = lambda u: polar(R0, np.pi / 2 - np.pi / 4 * u)  # noqa: E731
            return coons(_line(P3, P2), arc, _line(P3, N), _line(P2, D), s, w)

        return below, above

    def patch_cells(self) -> np.ndarray:
        """The parameter quadrilaterals (cell, 4, 2) in (t, w) of one curved patch, coarse to
        fine, counter-clockwise with t to the right and w up."""
        w_c, taus, fine = self.band()
        rad = 1.0 - stretch(1.0 - grid_params(self.m, "Q4"), np.log(self.radial_grading))
        parts = [grid_cells(grid_params(self.n, "Q4"), w_c * rad)]
        w = w_c
        for j, tau in enumerate(taus):
            parts.append(row_cells(self.n * 2**j, w, tau))
            w += tau
        n_fine = self.n * self.surface_refinement
        rows = np.append(w + fine * np.arange(self.surface_rows), 1.0)
        parts.append(grid_cells(grid_params(n_fine, "Q4"), rows))
        return np.concatenate(parts)

    def _build(self):
        if self.surface_refinement == 1:
            return super()._build()
        quadratic = is_quadratic(self.element)
        shape = "Q9" if quadratic else "Q4"
        core = grid_mesh(self._patches()[0], shape)
        P = quad_points(self.patch_cells(), quadratic)  # (cell, 4 or 9, 2)
        beta = np.log(self.grading)
        parts = [core]
        for patch_map, flip in zip(self._maps(), (True, False), strict=True):
            x = patch_map(stretch(P[..., 0].ravel(), beta), P[..., 1].ravel())
            q = np.arange(len(x)).reshape(P.shape[:2])
            parts.append((x, q[:, _FLIP[P.shape[1]]] if flip else q, np.zeros(0, np.int64)))
        nodes, q, _ = merge_patches(parts, 1e-9 * self.R0)
        nodes, cells = quad_family_cells(nodes, q, self.element)
        nodes, cells, _ = _compact(nodes, cells, np.zeros(0, np.int64))
        return surface_last(nodes, cells, self._boundary_rows(nodes), self.element)

    def _boundary_rows(self, nodes) -> dict:
        """The ordered node rows "symmetry" (centre -> equator), "surface" (equator -> pole) and
        "axis" (pole -> centre), found on the lines z = 0, r = 0 and the circle."""
        tol = 1e-9 * self.R0
        r, z = nodes[:, 0], nodes[:, 1]
        sym, axis = np.flatnonzero(np.abs(z) < tol), np.flatnonzero(np.abs(r) < tol)
        surf = np.flatnonzero(np.abs(np.hypot(r, z) - self.R0) < tol)
        return {"symmetry": sym[np.argsort(r[sym])], "axis": axis[np.argsort(-z[axis])],
                "surface": surf[np.argsort(np.arctan2(z[surf], r[surf]))]}

    def check(self) -> None:
        """QuarterDisk's checks, and det J > 0 at the corners and Gauss points of every cell
        (a template cell curved by the map must not fold)."""
        super().check()
        family = get_family(self.element)
        points = np.concatenate([family.quadrature()[0], family.ref_nodes])
        detJ = jacobian_determinants(self.nodes, self.cells, self.element, points)
        bad = np.flatnonzero((detJ <= 0.0).any(axis=1))
        if bad.size:
            raise MeshError(f"cell {bad[0]} has det J = {detJ[bad[0]].min():.3g} <= 0; "
                            f"{bad.size} such cell(s): {bad[:10]}")
