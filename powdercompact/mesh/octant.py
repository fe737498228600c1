"""The sphere octant x, y, z >= 0 (the simple cubic cell's particle) and the spherical shell
octant (Lame's thick sphere), mapped hexahedral meshes built on a cubed-sphere surface.

The octant of the sphere's surface is split into three quadrilateral patches meeting at the
body diagonal (1, 1, 1)/sqrt 3, one around each pole (the points where the contacts with walls
normal to x, y and z start): patch x is the set of directions (1, tan(pi s/4), tan(pi t/4))
normalised, s, t in [0, 1] (an equiangular cubed sphere), and cyclically for y and z. Surface
nodes (corner, midside and face nodes alike) lie on the exact sphere.
"""

from __future__ import annotations

import numpy as np

from powdercompact.elements import get_family
from powdercompact.mesh.quarter_disk import graded_sizes, merge_patches
from powdercompact.mesh.rectangle import stretch
from powdercompact.mesh.solid import SolidMesh, hex_grid_mesh

CORE = (0.5, 0.5 * (0.5 + np.sqrt(3.0) / 6.0), 0.35)  # core corners on an axis, face, diagonal
N0 = 2  # cells along each patch side at level 0
M0 = 2  # cells from the core to the surface at level 0


def patch_directions(patch: int, s, t) -> np.ndarray:
    """Unit vectors (..., 3) of surface patch 0 (around +x), 1 (+y) or 2 (+z) at (s, t)."""
    a, b = np.broadcast_arrays(np.tan(0.25 * np.pi * np.asarray(s, float)),
                               np.tan(0.25 * np.pi * np.asarray(t, float)))
    one = np.ones_like(a)
    v = np.stack([(one, a, b), (a, one, b), (a, b, one)][patch], axis=-1)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def core_map(a, b, c, corners=CORE) -> np.ndarray:
    """Trilinear map of [0, 1]^3 onto the core: the corner with index set S (the axes where
    its parameter is 1) sits at corners[|S| - 1] on those axes and 0 on the others."""
    a, b, c = np.broadcast_arrays(*(np.asarray(x, float) for x in (a, b, c)))
    out = np.zeros(a.shape + (3,))
    for idx in np.ndindex(2, 2, 2):
        k = sum(idx)
        if k == 0:
            continue
        w = np.prod([p if i else 1.0 - p for p, i in zip((a, b, c), idx, strict=True)], axis=0)
        out += w[..., None] * corners[k - 1] * np.array(idx, float)
    return out


def patch_map(patch: int, s, t, w, R0) -> np.ndarray:
    """Points (..., 3) of patch 0, 1 or 2 at graded side parameters (s, t) and w: the straight
    line from the core face (w = 0) to the sphere (w = 1), X = (1 - w) core + w R0 direction."""
    c = tuple(R0 * v for v in CORE)
    one = np.ones_like(s)
    inner = (core_map(one, s, t, c), core_map(s, one, t, c), core_map(s, t, one, c))[patch]
    return (1.0 - w)[..., None] * inner + (w * R0)[..., None] * patch_directions(patch, s, t)


def _right_handed(X: np.ndarray) -> np.ndarray:
    """The grid itself or with its first two axes swapped, whichever makes (i, j, k) a
    right-handed frame (checked at the first cell)."""
    d = [X[1, 0, 0] - X[0, 0, 0], X[0, 1, 0] - X[0, 0, 0], X[0, 0, 1] - X[0, 0, 0]]
    return X if np.dot(np.cross(d[0], d[1]), d[2]) > 0 else X.transpose(1, 0, 2, 3)


def grid_params(n: int, element: str) -> np.ndarray:
    """Uniform parameters in [0, 1] of the grid lines of n cells: n + 1 (H8) or 2 n + 1 (H27,
    the odd ones through the midside, face and centre nodes)."""
    return np.linspace(0.0, 1.0, get_family(element).degree * n + 1)


FOCUS = ("poles", "contacts")  # where the surface cells are finest (SphereOctant's focus)


def graded(p, grading, focus="poles"):
    """The patch side's grading map of uniform parameters p in [0, 1]: fine at 0 (the pole),
    or for focus "contacts" fine at both ends, each half graded as a whole side."""
    p = np.asarray(p, dtype=np.float64)
    if focus == "poles":
        return stretch(p, np.log(grading))
    half = 0.5 * stretch(2.0 * np.minimum(p, 1.0 - p), np.log(grading))
    return np.where(p <= 0.5, half, 1.0 - half)


def _st(n, element, grading, focus="poles"):
    """Graded patch parameters of n cells (n even for focus "contacts")."""
    return graded(grid_params(n, element), grading, focus)


def _symmetry_sets(nodes, R0, tol):
    """Node sets of the symmetry planes and of the sphere of radius R0 (if R0 is given)."""
    sets = {f"{a}0": np.flatnonzero(np.abs(nodes[:, k]) <= tol) for k, a in enumerate("xyz")}
    return sets


def octant_node_sets(nodes, R0) -> dict:
    """The octant's node sets: the symmetry planes "x0", "y0", "z0", the sphere "surface" and
    the three poles "pole_x", "pole_y", "pole_z"."""
    tol = 1e-9 * R0
    sets = _symmetry_sets(nodes, R0, tol)
    sets["surface"] = np.flatnonzero(np.abs(np.linalg.norm(nodes, axis=1) - R0) <= tol)
    for k, a in enumerate("xyz"):
        pole = np.zeros(3)
        pole[k] = R0
        sets[f"pole_{a}"] = np.flatnonzero(np.linalg.norm(nodes - pole, axis=1) <= tol)
    return sets


class SphereOctant(SolidMesh):
    """The octant 0 <= x, y, z, |X| <= R0 of a sphere: a core and three curved patches.

    The core is the trilinear image of a cube with corners at c = 0.5 R0 on the axes, 0.39 R0
    on the face diagonals and 0.35 R0 on the body diagonal. Each patch joins a core face to its
    surface patch by straight lines: X = (1 - w) core + w R0 direction. Level L has
    n = 2^(L+1) cells along each patch side and each core edge and m = n from core to surface:
    4 n^3 cells (32, 256, 2048 for L = 0, 1, 2).

    Grading (fixed maps, so refinement keeps it): along the surface, cell sizes grow
    geometrically from the three poles to the body diagonal, ``grading`` being the limit ratio of
    the last to the first cell; radially the cells shrink towards the surface by
    ``radial_grading``. ``focus = "contacts"`` grades each patch side from both ends towards
    its middle instead: fine at the poles and also along the patch edges, where the contacts
    of the BCC (the body diagonal, the patches' common corner) and FCC arrays (the face
    diagonals on the symmetry planes, corners of two patches) start (docs/theory.md section
    11). Node sets "x0", "y0", "z0" (symmetry planes), "surface", "pole_x", "pole_y",
    "pole_z"; face sets "x0", "y0", "z0", "surface" (outward).
    """

    def __init__(self, R0=1.0, level=0, element="H8", grading=3.0, radial_grading=1.5,
                 focus="poles"):
        if focus not in FOCUS:
            raise ValueError(f"focus {focus!r}: allowed {', '.join(FOCUS)}")
        self.focus = focus
        graded_sizes(self, R0, level, grading, radial_grading, N0, M0)
        super().__init__(element)

    def _grids(self, w_top=1.0):
        """Grids (Ni, Nj, Nk, 3) of the core and of the three patches, the patches from the
        core (w = 0) to w = ``w_top`` of the way to the surface."""
        u = _st(self.n, self.element, self.grading, self.focus)
        w = 1.0 - stretch(1.0 - grid_params(self.m, self.element), np.log(self.radial_grading))
        w = w if w_top == 1.0 else w_top * w
        c = tuple(self.R0 * v for v in CORE)
        core = core_map(*np.meshgrid(u, u, u, indexing="ij"), corners=c)
        s, t, ww = np.meshgrid(u, u, w, indexing="ij")
        patches = [patch_map(p, s, t, ww, self.R0) for p in range(3)]
        return [_right_handed(core)] + [_right_handed(X) for X in patches]

    def _build(self):
        parts = [hex_grid_mesh(X, self.element) for X in self._grids()]
        nodes, cells, _ = merge_patches(parts, 1e-9 * self.R0)
        return nodes, cells, octant_node_sets(nodes, self.R0), None


class ShellOctant(SolidMesh):
    """The octant of the spherical shell a <= |X| <= b, x, y, z >= 0: the three cubed-sphere
    patches extruded radially, n cells along each patch side and m through the wall (3 n^2 m
    cells), uniform in angle and radius. Node and face sets "x0", "y0", "z0", "inner",
    "outer"."""

    def __init__(self, a=1.0, b=2.0, n=2, m=2, element="H8"):
        if not 0 < a < b or n < 1 or m < 1:
            raise ValueError(f"need 0 < a < b, n >= 1, m >= 1; got a={a}, b={b}, n={n}, m={m}")
        self.a, self.b, self.n, self.m = float(a), float(b), int(n), int(m)
        super().__init__(element)

    def _build(self):
        u = grid_params(self.n, self.element)
        r = self.a + (self.b - self.a) * grid_params(self.m, self.element)
        s, t, rr = np.meshgrid(u, u, r, indexing="ij")
        parts = [hex_grid_mesh(_right_handed(rr[..., None] * patch_directions(p, s, t)),
                               self.element) for p in range(3)]
        nodes, cells, _ = merge_patches(parts, 1e-9 * self.b)
        tol = 1e-9 * self.b
        sets = _symmetry_sets(nodes, None, tol)
        rho = np.linalg.norm(nodes, axis=1)
        sets["inner"] = np.flatnonzero(np.abs(rho - self.a) <= tol)
        sets["outer"] = np.flatnonzero(np.abs(rho - self.b) <= tol)
        return nodes, cells, sets, None
