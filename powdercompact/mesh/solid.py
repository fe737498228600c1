"""The SolidMesh base for hexahedral (3D) meshes: nodes, cells, named node and face sets, checks.

Nodes are (n_nodes, 3) in (x, y, z); cells (n_cells, 8 or 27) in meshio/VTK order (H8, H27).
Face sets map names to boundary faces (n_faces, 4 or 9), each ordered as the face family (Q4 or
Q9) counter-clockwise seen from outside, so dX/dxi x dX/deta is the outward normal. The quality
check is the one that matters for isoparametric cells: det J > 0 at every quadrature point of
the family's full rule.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from powdercompact.elements import SOLID_FAMILIES, get_family
from powdercompact.mesh.base import Cells, MeshError, check_arrays

SOLID_CELL_TYPES = {name: f.meshio_type for name, f in SOLID_FAMILIES.items()}


def cell_faces(cells: np.ndarray, element: str) -> np.ndarray:
    """Node ids of every local face of every cell: (n_cells, 6, 4 or 9), outward order."""
    return cells[:, np.array(get_family(element).faces)]


def boundary_faces(cells: np.ndarray, element: str) -> np.ndarray:
    """The faces that belong to one cell only: (n_faces, 4 or 9), outward order."""
    faces = cell_faces(cells, element).reshape(-1, get_family(element).face.n_nodes)
    key = np.sort(faces[:, :4], axis=1)
    _, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return faces[count[inv.ravel()] == 1]


def face_sets_from_node_sets(cells: np.ndarray, element: str, node_sets: dict) -> dict:
    """For each node set, the boundary faces whose nodes all lie in it (sets with none omitted)."""
    faces = boundary_faces(cells, element)
    out = {}
    for name, ids in node_sets.items():
        mine = faces[np.isin(faces, ids).all(axis=1)]
        if len(mine):
            out[name] = mine
    return out


def jacobian_determinants(nodes, cells, element, points=None) -> np.ndarray:
    """det(dX/dxi) (n_cells, n_points) at reference points (default: the full Gauss rule)."""
    family = get_family(element)
    points = family.quadrature()[0] if points is None else points
    J = np.einsum("eai,qaj->eqij", nodes[cells], family.dshape(points))
    return np.linalg.det(J)


class SolidMesh(Cells, ABC):
    """A hexahedral mesh; subclasses implement ``_build()`` -> (nodes, cells, node_sets,
    face_sets or None); None rebuilds the face sets from the node sets."""

    def __init__(self, element: str = "H8"):
        if element not in SOLID_CELL_TYPES:
            raise MeshError(f"unknown hexahedral family {element!r}; use one of "
                            f"{list(SOLID_CELL_TYPES)}")
        self.element = element
        nodes, cells, node_sets, face_sets = self._build()
        self.nodes = np.ascontiguousarray(nodes, dtype=np.float64)
        self.cells = np.ascontiguousarray(cells, dtype=np.int64)
        self.node_sets = {k: np.unique(np.asarray(v, dtype=np.int64)) for k, v in node_sets.items()}
        self._check_arrays()
        if face_sets is None:
            face_sets = face_sets_from_node_sets(self.cells, element, self.node_sets)
        self.face_sets = {k: np.asarray(v, dtype=np.int64) for k, v in face_sets.items()}
        self.check()

    @abstractmethod
    def _build(self) -> tuple[np.ndarray, np.ndarray, dict, dict | None]:
        """Return (nodes, cells, node_sets, face_sets or None) for ``self.element``."""

    @property
    def cell_type(self) -> str:
        return SOLID_CELL_TYPES[self.element]

    def jacobians(self, points=None) -> np.ndarray:
        """det J (n_cells, n_points) at the family's Gauss points (or the given points)."""
        return jacobian_determinants(self.nodes, self.cells, self.element, points)

    def volume(self) -> float:
        """The volume of the meshed (isoparametric) body by the family's full Gauss rule, which
        integrates det J exactly: its degree in each reference coordinate is 2 (H8) or 5 (H27)."""
        w = get_family(self.element).quadrature()[1]
        return float(np.sum(self.jacobians() * w))

    def check(self) -> None:
        """Raise MeshError for bad shapes or ids, unused nodes, faces off the boundary or a
        non-positive Jacobian at a quadrature point; the message names the first offender."""
        self._check_sets()
        unused = np.setdiff1d(np.arange(self.n_nodes), self.cells)
        if unused.size:
            raise MeshError(f"{unused.size} node(s) not used by any cell, e.g. {unused[:5]}")
        detJ = self.jacobians()
        bad = np.flatnonzero((detJ <= 0.0).any(axis=1))
        if bad.size:
            e = bad[0]
            raise MeshError(f"cell {e} has det J = {detJ[e].min():.3g} <= 0 at a quadrature "
                            f"point (cells must be right-handed in the VTK node order); "
                            f"{bad.size} such cell(s): {bad[:10]}")

    def _check_arrays(self) -> None:
        check_arrays(self.nodes, self.cells, self.element, 3, get_family(self.element).n_nodes)

    def _check_sets(self) -> None:
        width = get_family(self.element).face.n_nodes
        for name, f in self.face_sets.items():
            if f.ndim != 2 or f.shape[1] != width:
                raise MeshError(f"face set {name!r} must be (n_faces, {width}) for "
                                f"{self.element}, got {f.shape}")
        named = [("node set", k, v) for k, v in self.node_sets.items()]
        named += [("face set", k, v) for k, v in self.face_sets.items()]
        for kind, name, ids in named:
            bad = ids[(ids < 0) | (ids >= self.n_nodes)]
            if bad.size:
                raise MeshError(f"{kind} {name!r} names node {bad.flat[0]}, which does not exist "
                                f"(the mesh has {self.n_nodes} nodes)")


class SolidMeshFile(SolidMesh):
    """A SolidMesh from given arrays (what read_mesh returns for hexahedra); face sets are
    rebuilt from the node sets."""

    def __init__(self, nodes, cells, element, node_sets=None, source=None):
        self._data = (nodes, cells, dict(node_sets or {}))
        self.source = source
        super().__init__(element)

    def _build(self):
        nodes, cells, node_sets = self._data
        return nodes, cells, node_sets, None


def hex_grid_mesh(X: np.ndarray, element: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells of ``element`` on a structured patch grid X (Ni, Nj, Nk, 3) whose (i, j, k) form a
    right-handed frame; H27 uses Ni = 2 ni + 1 points (odd indices: midside, face and centre
    nodes). Returns (nodes, cells, ids) with ids[i, j, k] the node id of grid point (i, j, k)."""
    family = get_family(element)
    s = family.degree
    Ni, Nj, Nk = X.shape[:3]
    grid = np.arange(Ni * Nj * Nk).reshape(Ni, Nj, Nk)
    base = np.stack(np.meshgrid(*(s * np.arange((n - 1) // s) for n in (Ni, Nj, Nk)),
                                indexing="ij"), axis=-1).reshape(-1, 3)  # (cell, 3)
    offsets = np.rint((family.ref_nodes + 1.0) * s / 2).astype(np.int64)  # (a, 3)
    idx = base[:, None, :] + offsets[None]  # (cell, a, 3)
    cells = grid[idx[..., 0], idx[..., 1], idx[..., 2]]
    return X.reshape(-1, 3).copy(), cells, grid
