"""Structured grids: one patch of grid points to cells of any family, and the Rectangle on it.

A patch is a grid ``X[i, j]`` (Ni, Nj, 2) whose i and j directions form a right-handed pair, so
cells come out counter-clockwise. Linear families use Ni = ni + 1 points per direction, quadratic
ones Ni = 2 ni + 1: odd grid indices are the midside and centre nodes, placed by the same map.
"""

from __future__ import annotations

import numpy as np

from powdercompact.mesh.base import Mesh, is_quadratic

# quad9-local node patterns of the two triangles of a cell, for each choice of diagonal
_TRI = {
    True: np.array([[0, 1, 2, 4, 5, 8], [0, 2, 3, 8, 6, 7]]),  # diagonal 0-2
    False: np.array([[0, 1, 3, 4, 8, 7], [1, 2, 3, 5, 6, 8]]),  # diagonal 1-3
}


def stretch(t, beta: float) -> np.ndarray:
    """Map [0, 1] onto itself, h(t) = (e^(beta t) - 1)/(e^beta - 1), with h(0) = 0, h(1) = 1.

    A uniform grid of n cells in t becomes cells growing by e^(beta/n) one to the next, so the
    last is e^(beta (n-1)/n) times the first; beta = 0 is the identity.
    """
    t = np.asarray(t, dtype=np.float64)
    return t if abs(beta) < 1e-12 else np.expm1(beta * t) / np.expm1(beta)


def beta_for_ratio(ratio: float, n: int) -> float:
    """The ``stretch`` beta whose n cells have last/first size exactly ``ratio``."""
    return n * np.log(ratio) / (n - 1) if n > 1 else 0.0


def grid_params(n: int, element: str) -> np.ndarray:
    """Uniform parameters in [0, 1] of the corner (and midside) grid lines of n cells."""
    return np.linspace(0.0, 1.0, (2 if is_quadratic(element) else 1) * n + 1)


def grid_mesh(X: np.ndarray, element: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells of ``element`` on a patch grid X (Ni, Nj, 2); returns (nodes, cells, ids).

    ``ids[i, j]`` is the node id of grid point (i, j), -1 where a cell centre is dropped (Q8).
    Triangles split each quadrilateral along its shorter diagonal; T6 takes the Q9 layout with
    the centre node moved to the midpoint of that diagonal.
    """
    s = 2 if is_quadratic(element) else 1
    Ni, Nj = X.shape[:2]
    grid = np.arange(Ni * Nj).reshape(Ni, Nj)
    i0, j0 = np.meshgrid(s * np.arange((Ni - 1) // s), s * np.arange((Nj - 1) // s), indexing="ij")
    i0, j0 = i0.ravel(), j0.ravel()
    local = [(i0, j0), (i0 + s, j0), (i0 + s, j0 + s), (i0, j0 + s)]
    if s == 2:
        local += [(i0 + 1, j0), (i0 + 2, j0 + 1), (i0 + 1, j0 + 2), (i0, j0 + 1), (i0 + 1, j0 + 1)]
    q = np.stack([grid[i, j] for i, j in local], axis=1)  # (cell, 4 or 9) quad9-local order
    nodes, cells = quad_family_cells(X.reshape(-1, 2).copy(), q, element)
    return _compact(nodes, cells, grid)


def quad_family_cells(nodes, q, element):
    """Cells of ``element`` from quadrilaterals q (cell, 4) or (cell, 9) in quad9-local order
    (Q4/T3 from 4 corners, Q8/Q9/T6 from 9 nodes); returns (nodes, cells). Triangles split each
    quadrilateral along its shorter diagonal; T6 moves the centre node to that diagonal's
    midpoint (in ``nodes``, changed in place). Nodes no cell uses are left for the caller."""
    if element in ("Q4", "Q9"):
        return nodes, q
    if element == "Q8":
        return nodes, q[:, :8]
    x = nodes[q[:, :4]]
    d02, d13 = (np.linalg.norm(x[:, a + 2] - x[:, a], axis=1) for a in (0, 1))
    use02 = d02 <= d13
    k = 6 if is_quadratic(element) else 3
    pattern = np.where(use02[:, None, None], _TRI[True][:, :k], _TRI[False][:, :k])
    cells = np.take_along_axis(q[:, None, :], pattern, axis=2).reshape(-1, k)
    if k == 6:
        nodes[q[:, 8]] = np.where(use02[:, None], x[:, 0] + x[:, 2], x[:, 1] + x[:, 3]) / 2
    return nodes, cells


def _compact(nodes, cells, grid):
    """Drop nodes no cell uses and renumber; grid ids of dropped nodes become -1."""
    used = np.zeros(len(nodes), dtype=bool)
    used[cells.ravel()] = True
    new = np.full(len(nodes), -1, dtype=np.int64)
    new[used] = np.arange(used.sum())
    return nodes[used], new[cells], new[grid]


def chain_edges(seq: np.ndarray, element: str) -> np.ndarray:
    """Boundary edges (start, end[, mid]) from the ordered grid nodes along one boundary."""
    seq = np.asarray(seq)
    if is_quadratic(element):
        return np.stack([seq[0:-1:2], seq[2::2], seq[1::2]], axis=1)
    return np.stack([seq[:-1], seq[1:]], axis=1)


def _mid_nodes_from_corners(X: np.ndarray) -> None:
    """Put midside nodes at edge midpoints and centres at the corner mean (in place, 2n+1 grid)."""
    X[1::2, ::2] = 0.5 * (X[:-1:2, ::2] + X[2::2, ::2])
    X[::2, 1::2] = 0.5 * (X[::2, :-1:2] + X[::2, 2::2])
    X[1::2, 1::2] = 0.25 * (X[:-1:2, :-1:2] + X[2::2, :-1:2] + X[2::2, 2::2] + X[:-1:2, 2::2])


class Rectangle(Mesh):
    """Structured mesh of [x0, x0 + width] x [y0, y0 + height] with nx by ny cells.

    ``x_grading``: width of the last (right) cell column over the first (geometric).
    ``distortion``: interior corner nodes move by up to that fraction of the local spacing in
    each direction (uniform random, ``seed``); boundary nodes stay, so the sides stay straight;
    midside nodes sit at the midpoints of the moved corners, centres at the corner mean. Values
    up to about 0.3 keep cells convex. Node and edge sets "left", "right", "bottom", "top"; edges
    run counter-clockwise around the region (outward normal = (t_y, -t_x)).
    """

    def __init__(self, width=1.0, height=1.0, nx=4, ny=4, element="Q4", origin=(0.0, 0.0),
                 distortion=0.0, seed=0, x_grading=1.0):
        self.width, self.height, self.nx, self.ny = float(width), float(height), int(nx), int(ny)
        self.origin = (float(origin[0]), float(origin[1]))
        self.distortion, self.seed, self.x_grading = float(distortion), seed, float(x_grading)
        super().__init__(element)

    def _build(self):
        s = 2 if is_quadratic(self.element) else 1
        x = self.origin[0] + self.width * stretch(
            grid_params(self.nx, self.element), beta_for_ratio(self.x_grading, self.nx))
        y = self.origin[1] + self.height * grid_params(self.ny, self.element)
        X = np.stack(np.meshgrid(x, y, indexing="ij"), axis=-1)  # (Ni, Nj, 2)
        if self.distortion:
            self._distort(X[::s, ::s])
            if s == 2:
                _mid_nodes_from_corners(X)
        nodes, cells, ids = grid_mesh(X, self.element)
        seqs = {"bottom": ids[:, 0], "right": ids[-1, :], "top": ids[::-1, -1],
                "left": ids[0, ::-1]}
        edge_sets = {k: chain_edges(v, self.element) for k, v in seqs.items()}
        return nodes, cells, dict(seqs), edge_sets

    def _distort(self, C: np.ndarray) -> None:
        """Move the interior corner nodes of the corner grid C (nx+1, ny+1, 2) in place."""
        rng = np.random.default_rng(self.seed)
        hx, hy = np.diff(C[:, 0, 0]), np.diff(C[0, :, 1])
        local = np.stack(np.meshgrid(np.minimum(hx[:-1], hx[1:]), np.minimum(hy[:-1], hy[1:]),
                                     indexing="ij"), axis=-1)  # (nx-1, ny-1, 2)
        C[1:-1, 1:-1] += self.distortion * local * rng.uniform(-1.0, 1.0, local.shape)
