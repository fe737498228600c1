"""The Mesh base: nodes, cells of one element family, named node and edge sets, geometric checks.

Subclasses add a mesh generator by implementing ``_build()``; the base stores, normalises and
checks what it returns, so every mesh in the package satisfies the same contract.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

# family name -> meshio/VTK cell type
CELL_TYPES = {"Q4": "quad", "Q8": "quad8", "Q9": "quad9", "T3": "triangle", "T6": "triangle6"}
NODES_PER_CELL = {"Q4": 4, "Q8": 8, "Q9": 9, "T3": 3, "T6": 6}
_Q_EDGES = [[0, 1, 4], [1, 2, 5], [2, 3, 6], [3, 0, 7]]
_T_EDGES = [[0, 1, 3], [1, 2, 4], [2, 0, 5]]
# local (start, end[, mid]) node of each cell edge, counter-clockwise, meshio/VTK numbering
LOCAL_EDGES = {
    "Q4": np.array(_Q_EDGES)[:, :2],
    "Q8": np.array(_Q_EDGES),
    "Q9": np.array(_Q_EDGES),
    "T3": np.array(_T_EDGES)[:, :2],
    "T6": np.array(_T_EDGES),
}
MIDSIDE_BOUND = 0.5  # sanity bound: midside offset from the straight midpoint / edge length


def is_quadratic(element: str) -> bool:
    """True for the families with midside nodes (Q8, Q9, T6)."""
    return element in ("Q8", "Q9", "T6")


def n_corners(element: str) -> int:
    """Number of corner (vertex) nodes: 4 for quadrilaterals, 3 for triangles."""
    return 4 if element.startswith("Q") else 3


class MeshError(ValueError):
    """A mesh breaks the contract; the message names the cell, node or set and the problem."""


def check_arrays(nodes, cells, element: str, dim: int, n_per: int) -> None:
    """Nodes (n_nodes, dim) finite, cells (n_cells, n_per) naming existing nodes: the array
    checks every mesh (a 2D section or a 3D solid) makes before its geometric ones."""
    if nodes.ndim != 2 or nodes.shape[1] != dim:
        raise MeshError(f"nodes must be (n_nodes, {dim}), got {nodes.shape}")
    if not np.all(np.isfinite(nodes)):
        raise MeshError(f"node {np.flatnonzero(~np.isfinite(nodes).all(1))[0]} not finite")
    if cells.ndim != 2 or cells.shape[1] != n_per:
        raise MeshError(f"{element} cells must be (n_cells, {n_per}), got {cells.shape}")
    bad = np.flatnonzero(((cells < 0) | (cells >= len(nodes))).any(axis=1))
    if bad.size:
        raise MeshError(f"cell {bad[0]} names a node outside 0..{len(nodes) - 1}: "
                        f"{cells[bad[0]]}")


class Cells:
    """What every mesh (a 2D section or a 3D solid) says of its size: nodes, cells, repr."""

    nodes: np.ndarray
    cells: np.ndarray
    element: str

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_cells(self) -> int:
        return len(self.cells)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.element}, {self.n_cells} cells, {self.n_nodes} nodes)"


class Mesh(Cells, ABC):
    """Nodes (n_nodes, 2) in (r, z) or (x, y), cells (n_cells, n_per_cell) counter-clockwise.

    ``node_sets`` map names to sorted unique node ids; ``edge_sets`` map names to boundary edges
    (n_edges, 2 or 3) as (start, end[, mid]), ordered along the boundary.
    """

    def __init__(self, element: str = "Q4"):
        if element not in CELL_TYPES:
            raise MeshError(f"unknown element family {element!r}; use one of {list(CELL_TYPES)}")
        self.element = element
        nodes, cells, node_sets, edge_sets = self._build()
        self.nodes = np.ascontiguousarray(nodes, dtype=np.float64)
        self.cells = np.ascontiguousarray(cells, dtype=np.int64)
        self.node_sets = {k: np.unique(np.asarray(v, dtype=np.int64)) for k, v in node_sets.items()}
        self.edge_sets = {k: np.asarray(v, dtype=np.int64) for k, v in edge_sets.items()}
        self.check()

    @abstractmethod
    def _build(self) -> tuple[np.ndarray, np.ndarray, dict, dict]:
        """Return (nodes, cells, node_sets, edge_sets) for ``self.element``."""

    @property
    def cell_type(self) -> str:
        """The meshio/VTK cell type of the family."""
        return CELL_TYPES[self.element]


    def _corners(self) -> np.ndarray:
        return self.nodes[self.cells[:, : n_corners(self.element)]]  # (e, a, 2)

    def cell_areas(self) -> np.ndarray:
        """Signed cell areas by the shoelace formula on the corners (exact for straight sides)."""
        x = self._corners()
        nxt = np.roll(x, -1, axis=1)
        return 0.5 * np.sum(x[..., 0] * nxt[..., 1] - nxt[..., 0] * x[..., 1], axis=1)

    def area(self) -> float:
        """Total area of the straight-sided (corner-node) cells."""
        return float(np.sum(self.cell_areas()))

    def corner_cross(self) -> np.ndarray:
        """Cross product (next - this) x (previous - this) at every corner: (n_cells, n_corners)."""
        x = self._corners()
        e1 = np.roll(x, -1, axis=1) - x
        e2 = np.roll(x, 1, axis=1) - x
        return e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]

    def check(self) -> None:
        """Raise MeshError for bad shapes or ids, inverted or degenerate cells, stray midside
        nodes or unused nodes; the message names the first offending cell or node."""
        self._check_arrays()
        self._check_sets()
        self._check_shape()
        self._check_midsides()
        unused = np.setdiff1d(np.arange(self.n_nodes), self.cells)
        if unused.size:
            raise MeshError(f"{unused.size} node(s) not used by any cell, e.g. {unused[:5]}")

    def _check_arrays(self) -> None:
        check_arrays(self.nodes, self.cells, self.element, 2, NODES_PER_CELL[self.element])

    def _check_sets(self) -> None:
        named = [("node set", k, v) for k, v in self.node_sets.items()]
        named += [("edge set", k, v) for k, v in self.edge_sets.items()]
        width = 3 if is_quadratic(self.element) else 2
        for name, e in self.edge_sets.items():
            if e.ndim != 2 or e.shape[1] != width:
                raise MeshError(f"edge set {name!r} must be (n_edges, {width}) for "
                                f"{self.element}, got {e.shape}")
        for kind, name, ids in named:
            bad = ids[(ids < 0) | (ids >= self.n_nodes)]
            if bad.size:
                raise MeshError(f"{kind} {name!r} names node {bad.flat[0]}, which does not exist "
                                f"(the mesh has {self.n_nodes} nodes)")

    def _check_shape(self) -> None:
        area = self.cell_areas()
        cross = self.corner_cross()
        tol = 1e-12 * np.mean(np.abs(area))
        inverted = (cross < -tol).any(axis=1)
        degenerate = ~inverted & ((area < tol) | (cross <= tol).any(axis=1))
        for mask, what in ((inverted, "inverted"), (degenerate, "degenerate")):
            if mask.any():
                e = np.flatnonzero(mask)[0]
                raise MeshError(
                    f"cell {e} is {what}: area {area[e]:.3g}, corner cross products "
                    f"{np.array2string(cross[e], precision=3)} (cells must be counter-clockwise "
                    f"with positive area); {mask.sum()} such cell(s): {np.flatnonzero(mask)[:10]}")

    def _check_midsides(self) -> None:
        if not is_quadratic(self.element):
            return
        edges = self.cells[:, LOCAL_EDGES[self.element]]  # (e, edge, 3)
        xa, xb, xm = (self.nodes[edges[..., k]] for k in range(3))
        off = np.linalg.norm(xm - 0.5 * (xa + xb), axis=-1) / np.linalg.norm(xb - xa, axis=-1)
        bad = np.argwhere(off > MIDSIDE_BOUND)
        if bad.size:
            e, k = bad[0]
            a, b, mid = edges[e, k]
            raise MeshError(f"cell {e}: midside node {mid} of edge {a}-{b} is {off[e, k]:.3g} "
                            f"edge lengths off the edge's midpoint (bound {MIDSIDE_BOUND})")
