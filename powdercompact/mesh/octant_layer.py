"""The sphere octant with a fine surface layer over its level-L grid: conforming 1-to-2 sheets.

The 3D counterpart of the quarter disk's surface layer (mesh/surface_layer.py): the contact
measures' saw-tooth is set by the spacing of the surface nodes (docs/theory.md section 9), and
the octant's mapped grid ties its surface cells to its core's (n^3 cells). Here the core and the
inner part of the three patches keep the level-L grid; towards the surface each patch halves
its two side directions one at a time, each in a sheet of the 2D 1-to-2 template extruded along
the other direction (all hexahedra, no hanging node), then a regular row at the finest
spacing, so the surface has ``surface_refinement`` times as many cells a side (its square as
many cells) without refining the interior.

The three patches share faces pairwise (patch x's side s = 1 is patch y's s = 1, x's t = 1 is
z's s = 1, y's t = 1 is z's t = 1), and a shared face conforms only if both patches halve its
direction in the same sheet. With two sheets per doubling that is impossible (the three
constraints form an odd cycle), so each doubling has three sheets and each patch halves s and t
in two of them and is plain in the third (SHEETS).
"""

from __future__ import annotations

import numpy as np

from powdercompact.elements import get_family
from powdercompact.mesh.octant import (
    SphereOctant,
    graded,
    grid_params,
    octant_node_sets,
    patch_map,
)
from powdercompact.mesh.quarter_disk import merge_patches
from powdercompact.mesh.solid import hex_grid_mesh
from powdercompact.mesh.surface_layer import MAX_BAND, grid_cells, layer_options, row_cells

REFINEMENTS = (1, 2, 4, 8)  # allowed surface refinements of the octant (one doubling each)
SURFACE_ROWS = 1  # regular rows at the finest spacing (each costs 3 (n r)^2 cells)
# per patch (x, y, z), the direction each of a doubling's three sheets halves (None: plain)
SHEETS = (("t", "s", None), ("t", None, "s"), (None, "t", "s"))
SHEET_THICKNESS = 0.75  # of the coarse edge at the pole, per sheet
_FLIP = [4, 5, 6, 7, 0, 1, 2, 3]  # a hexahedron with its bottom and top faces swapped


def _extrude(quads, cuts, axis: int) -> np.ndarray:
    """Hexahedra (cell, 8, 3) in (s, t, w): quadrilaterals (q, 4, 2) in (a, w), a the side
    parameter other than ``axis`` (0: s, 1: t), extruded along ``axis`` over the intervals of
    ``cuts``, the bottom face at the lower cut and the top face at the upper one."""
    q, k = len(quads), len(cuts) - 1
    out = np.empty((q, k, 8, 3))
    for face, c in ((slice(0, 4), cuts[:-1]), (slice(4, 8), cuts[1:])):
        out[:, :, face, 1 - axis] = quads[:, None, :, 0]
        out[:, :, face, 2] = quads[:, None, :, 1]
        out[:, :, face, axis] = c[None, :, None]
    return out.reshape(-1, 8, 3)


def sheet_cells(halve, ns: int, nt: int, w0: float, tau: float) -> np.ndarray:
    """Parameter hexahedra (cell, 8, 3) in (s, t, w) of one sheet over an ns x nt side grid
    (uniform parameters) from w0 to w0 + tau: the 1-to-2 template along s (``halve = "s"``:
    ns coarse edges to 2 ns, extruded along t), along t, or a plain row (None)."""
    if halve == "s":
        return _extrude(row_cells(ns, w0, tau), grid_params(nt, "H8"), axis=1)
    if halve == "t":
        return _extrude(row_cells(nt, w0, tau), grid_params(ns, "H8"), axis=0)
    quads = grid_cells(grid_params(ns, "H8"), np.array([w0, w0 + tau]))  # (s, w) x one row
    return _extrude(quads, grid_params(nt, "H8"), axis=1)


class SurfaceLayerOctant(SphereOctant):
    """``SphereOctant(R0, level, element, grading, radial_grading, focus)`` with
    ``surface_refinement`` (1, 2, 4, 8) times as many cells along each patch side at the surface.

    Each patch is mapped from (s, t, w) in [0, 1]^3 (s, t along its sides, uniform before the
    side grading; w from the core face, 0, to the sphere, 1) by the octant's own patch map. The
    level-L grid fills w <= w_c; then per doubling three sheets (SHEETS) and SURFACE_ROWS
    regular rows at the finest spacing reach the surface. A doubling's sheets are
    SHEET_THICKNESS times its coarse edge at the pole thick, where contact starts (the whole
    band at most MAX_BAND of w). Refinement 1 is SphereOctant itself. Node sets are
    SphereOctant's; every surface node lies on the sphere. H8 and H27 (the 27 nodes at the
    trilinear image of the parameter cell's reference nodes).
    """

    def __init__(self, R0=1.0, level=0, element="H8", grading=3.0, radial_grading=1.5,
                 focus="poles", surface_refinement=2, surface_rows=SURFACE_ROWS):
        self.surface_refinement, self.surface_rows = layer_options(
            surface_refinement, surface_rows, REFINEMENTS, " for the octant")
        super().__init__(R0, level, element, grading, radial_grading, focus)

    @property
    def doublings(self) -> int:
        """Number of side doublings: log2(surface_refinement)."""
        return int(round(np.log2(self.surface_refinement)))

    def band(self) -> tuple[float, list[float], float]:
        """(w_c, sheet thicknesses, regular row thickness) in the patch parameter w.

        The coarse edge at the pole spans (pi/4) R0 g(1/n) of arc and w runs over R0/2 of
        radius there (core corner to pole), so a square cell at the pole is (pi/2) g(1/n) thick.
        """
        tau0 = 0.5 * np.pi * float(graded(1.0 / self.n, self.grading, self.focus))
        taus = [SHEET_THICKNESS * tau0 / 2**j for j in range(self.doublings) for _ in range(3)]
        fine = tau0 / self.surface_refinement
        total = sum(taus) + self.surface_rows * fine
        scale = min(1.0, MAX_BAND / total)
        return 1.0 - scale * total, [scale * t for t in taus], scale * fine

    def patch_cells(self, patch: int) -> np.ndarray:
        """The parameter hexahedra (cell, 8, 3) in (s, t, w) of the band of patch 0, 1 or 2
        (x, y, z) above the level-L grid, sheet by sheet to the surface."""
        w, taus, fine = self.band()
        ns = nt = self.n
        parts = []
        for j, tau in enumerate(taus):
            halve = SHEETS[patch][j % 3]
            parts.append(sheet_cells(halve, ns, nt, w, tau))
            ns, nt = (2 * ns, nt) if halve == "s" else (ns, 2 * nt) if halve == "t" else (ns, nt)
            w += tau
        for r in range(self.surface_rows):
            top = 1.0 if r == self.surface_rows - 1 else w + fine
            parts.append(sheet_cells(None, ns, nt, w, top - w))
            w = top
        return np.concatenate(parts)

    def _layer_part(self, patch: int):
        """(nodes, cells, ids) of patch ``patch``'s band: its parameter cells mapped, each made
        right-handed, with the element's nodes at the parameter cell's reference nodes."""
        P = self.patch_cells(patch)
        h8, family = get_family("H8"), get_family(self.element)

        def mapped(Q):  # points (..., 3) in (s, t, w) -> physical points
            g = lambda a: graded(a, self.grading, self.focus)  # noqa: E731
            return patch_map(patch, g(Q[..., 0]), g(Q[..., 1]), Q[..., 2], self.R0)

        J = np.einsum("eai,aj->eij", mapped(P), h8.dshape(np.zeros(3)))
        P = np.where((np.linalg.det(J) < 0.0)[:, None, None], P[:, _FLIP], P)
        Q = np.einsum("ra,eai->eri", h8.shape(family.ref_nodes), P)  # (cell, nodes, 3)
        x = mapped(Q).reshape(-1, 3)
        return x, np.arange(len(x)).reshape(Q.shape[:2]), np.zeros(0, np.int64)

    def _build(self):
        if self.surface_refinement == 1:
            return super()._build()
        w_c = self.band()[0]
        parts = [hex_grid_mesh(X, self.element) for X in self._grids(w_top=w_c)]
        parts += [self._layer_part(p) for p in range(3)]
        nodes, cells, _ = merge_patches(parts, 1e-9 * self.R0)
        return nodes, cells, octant_node_sets(nodes, self.R0), None
