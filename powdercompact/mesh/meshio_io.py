"""Mesh files through meshio: write any Mesh or SolidMesh, read a single-family mesh back.

A file whose cells are hexahedra (H8, H27) reads back as a SolidMeshFile with 3D points and face
sets rebuilt from the node sets (boundary faces with all nodes in a set, outward); lower-
dimensional cells beside them (gmsh boundary entities) are ignored.

What round-trips: nodes, cells and element family (from the meshio cell type), and node sets,
written as integer point_data masks "set:NAME" (kept by .vtu, .vtk and gmsh .msh; all
tested) or, for Abaqus .inp, as node sets (*NSET). .msh means gmsh 4.1. Edge sets are not written;
on reading they are rebuilt from the node sets: the boundary edges whose nodes all lie in a set,
oriented as in their (counter-clockwise) cells and chained end to start. For the built-in meshes
this reproduces the original edge sets.
"""

from __future__ import annotations

import contextlib
import io
import os

import meshio
import numpy as np

from powdercompact.io.atomic import atomic_path
from powdercompact.mesh.base import CELL_TYPES, LOCAL_EDGES, Mesh, MeshError
from powdercompact.mesh.solid import SOLID_CELL_TYPES, SolidMesh, SolidMeshFile

FAMILIES = {v: k for k, v in CELL_TYPES.items()}  # meshio cell type -> family
SOLID_TYPES = {v: k for k, v in SOLID_CELL_TYPES.items()}  # meshio cell type -> hexahedron
_LOWER_DIMENSIONAL = {"vertex", "line", "line3"}  # ignored on reading (gmsh boundary entities)
SET_PREFIX = "set:"
_POINT_SET_FORMATS = {"abaqus"}  # formats meshio writes point_sets to natively


def to_meshio(mesh: Mesh | SolidMesh, point_sets: bool = False) -> meshio.Mesh:
    """The mesh as meshio.Mesh: points (2D ones padded with z = 0), one cell block, node sets as
    point_data masks "set:NAME", or as meshio point_sets if ``point_sets``."""
    points = mesh.nodes
    if points.shape[1] == 2:
        points = np.column_stack([mesh.nodes, np.zeros(mesh.n_nodes)])
    if point_sets:
        return meshio.Mesh(points, [(mesh.cell_type, mesh.cells)], point_sets=mesh.node_sets)
    masks = {}
    for name, ids in mesh.node_sets.items():
        masks[SET_PREFIX + name] = np.zeros(mesh.n_nodes, dtype=np.int32)
        masks[SET_PREFIX + name][ids] = 1
    return meshio.Mesh(points, [(mesh.cell_type, mesh.cells)], point_data=masks)


def write_mesh(mesh: Mesh | SolidMesh, path: str | os.PathLike,
               file_format: str | None = None) -> None:
    """Write atomically; the format follows the extension (.msh: gmsh) unless given."""
    if file_format is None:
        ext = os.path.splitext(str(path))[1]
        file_format = "gmsh" if ext == ".msh" else meshio.extension_to_filetypes[ext][0]
    m = to_meshio(mesh, point_sets=file_format in _POINT_SET_FORMATS)
    if file_format.startswith("gmsh"):  # one physical and geometrical entity, tag 1
        m.cell_data = {k: [np.ones(mesh.n_cells, dtype=np.int32)]
                       for k in ("gmsh:physical", "gmsh:geometrical")}
    with atomic_path(path) as tmp:
        meshio.write(tmp, m, file_format=file_format)


class MeshFile(Mesh):
    """A Mesh from given arrays (what read_mesh returns); edge sets default to those rebuilt
    from the node sets."""

    def __init__(self, nodes, cells, element, node_sets=None, edge_sets=None, source=None):
        self._data = (nodes, cells, dict(node_sets or {}), edge_sets)
        self.source = source
        super().__init__(element)

    def _build(self):
        nodes, cells, node_sets, edge_sets = self._data
        if edge_sets is None:
            edge_sets = boundary_edge_sets(np.asarray(cells, np.int64), self.element, node_sets)
        return nodes, cells, node_sets, edge_sets


def read_mesh(path: str | os.PathLike, element: str | None = None) -> MeshFile | SolidMeshFile:
    """Read a mesh of one cell type; ``element`` (optional) must match the file's family.

    Whatever meshio cannot read (an empty or truncated file, an unknown format: it raises its
    own errors or even SystemExit, and prints to stderr) becomes one MeshError.
    """
    m = _meshio_read(path)
    if any(b.type in SOLID_TYPES for b in m.cells):
        return _read_solid(m, path, element)
    blocks = [b for b in m.cells if b.type not in _LOWER_DIMENSIONAL]
    types = sorted({b.type for b in blocks})
    if len(types) != 1 or types[0] not in FAMILIES:
        raise MeshError(f"{path}: found cell types {types or 'none'} besides {_LOWER_DIMENSIONAL}; "
                        f"a Mesh holds exactly one of {sorted(FAMILIES)}")
    family = FAMILIES[types[0]]
    if element is not None and element != family:
        raise MeshError(f"{path}: holds {types[0]} cells ({family}), not {element}")
    return MeshFile(_planar(m.points, path), np.concatenate([b.data for b in blocks]), family,
                    _node_sets(m), source=str(path))


def _read_solid(m: meshio.Mesh, path, element) -> SolidMeshFile:
    """The hexahedra of a meshio mesh (one type) as a SolidMeshFile; other cells are ignored."""
    types = sorted({b.type for b in m.cells if b.type in SOLID_TYPES})
    if len(types) != 1:
        raise MeshError(f"{path}: found hexahedra of types {types}; a SolidMesh holds one of "
                        f"{sorted(SOLID_TYPES)}")
    family = SOLID_TYPES[types[0]]
    if element is not None and element != family:
        raise MeshError(f"{path}: holds {types[0]} cells ({family}), not {element}")
    cells = np.concatenate([b.data for b in m.cells if b.type == types[0]])
    return SolidMeshFile(m.points, cells, family, _node_sets(m), source=str(path))


def _meshio_read(path) -> meshio.Mesh:
    said = io.StringIO()
    try:
        with contextlib.redirect_stderr(said), contextlib.redirect_stdout(said):
            return meshio.read(path)
    except (Exception, SystemExit) as exc:  # noqa: B902 - meshio exits on unreadable files
        detail = " ".join(said.getvalue().split()) or str(exc) or type(exc).__name__
        raise MeshError(f"{path}: not a mesh meshio can read ({detail})") from None


def _planar(points: np.ndarray, path) -> np.ndarray:
    """(x, y) of the points; a z column must be all zero."""
    if points.shape[1] == 3:
        if np.any(points[:, 2] != 0.0):
            raise MeshError(f"{path}: z coordinates are not all zero (max |z| = "
                            f"{np.abs(points[:, 2]).max():.3g}); a Mesh lies in the (r, z) plane")
        points = points[:, :2]
    return points


def _node_sets(m: meshio.Mesh) -> dict[str, np.ndarray]:
    sets = {k: np.asarray(v) for k, v in (m.point_sets or {}).items()}
    for key, mask in m.point_data.items():
        if key.startswith(SET_PREFIX):
            sets[key[len(SET_PREFIX):]] = np.flatnonzero(np.asarray(mask).ravel())
    return sets


def boundary_edge_sets(cells: np.ndarray, element: str, node_sets: dict) -> dict:
    """For each node set, the boundary edges with all nodes in it, chained along the boundary."""
    edges = cells[:, LOCAL_EDGES[element]].reshape(-1, LOCAL_EDGES[element].shape[1])
    key = np.sort(edges[:, :2], axis=1)
    _, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = edges[count[inv.ravel()] == 1]  # edges of one cell only
    out = {}
    for name, ids in node_sets.items():
        mine = boundary[np.isin(boundary, ids).all(axis=1)]
        if len(mine):
            out[name] = _chain(mine)
    return out


def _chain(edges: np.ndarray) -> np.ndarray:
    """Order edges end to start, beginning at starts that end no edge (loops over the boundary)."""
    following = {s: k for k, s in enumerate(edges[:, 0])}
    ends = set(edges[:, 1].tolist())
    starts = [k for k, s in enumerate(edges[:, 0]) if s not in ends] + list(range(len(edges)))
    seen, order = np.zeros(len(edges), dtype=bool), []
    for k in starts:
        while k is not None and not seen[k]:
            seen[k] = True
            order.append(k)
            k = following.get(edges[k, 1])
    return edges[order]
