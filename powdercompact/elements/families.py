"""Element families Q4, Q8, Q9, T3, T6 and their edges, and the hexahedra H8, H27 and their
faces: metadata plus the generated kernels.

Each family binds the sympy-derived shape functions of ``generated.py`` (see ``derive.py``) to its
meshio/VTK node order, counter-clockwise edges ordered (start, end[, mid]), complete polynomial
degree p and default full-integration rule. Reference cells: [-1, 1]^2 and (0,0), (1,0), (0,1);
[-1, 1]^3 for the hexahedra, whose faces are quadrilaterals Q4 (H8) or Q9 (H27) ordered
counter-clockwise seen from outside, so that dX/dxi x dX/deta is the outward normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from powdercompact.elements import generated
from powdercompact.elements.quadrature import hex_rule, line_rule, quad_rule, tri_rule


def _frozen(rows) -> np.ndarray:
    a = np.array(rows, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class LineFamily:
    """An edge element L2 or L3 on s in [-1, 1], nodes ordered (end, end[, middle])."""

    name: str
    n_nodes: int
    ref_nodes: np.ndarray  # (n_nodes,)

    def shape(self, s) -> np.ndarray:
        """N_a(s): (..., n_nodes)."""
        return getattr(generated, f"shape_{self.name.lower()}")(s)

    def dshape(self, s) -> np.ndarray:
        """dN_a/ds: (..., n_nodes)."""
        return getattr(generated, f"dshape_{self.name.lower()}")(s)[..., 0]

    def quadrature(self, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Gauss rule with n points (default n_nodes: exact for N_a N_b r on a straight edge)."""
        return line_rule(self.n_nodes if n is None else n)


@dataclass(frozen=True, eq=False)
class ElementFamily:
    """A 2D Lagrange (or serendipity) element family with its generated kernels."""

    name: str
    n_nodes: int
    degree: int
    shape_kind: str
    ref_nodes: np.ndarray  # (n_nodes, 2), meshio/VTK order
    meshio_type: str
    edges: tuple[tuple[int, ...], ...]
    edge: LineFamily
    default_quadrature: int  # n_1d for quads, exact degree for triangles

    @property
    def dim(self) -> int:
        return 2

    def shape(self, points) -> np.ndarray:
        """N_a at reference points (..., 2): (..., n_nodes)."""
        points = np.asarray(points, dtype=float)
        return getattr(generated, f"shape_{self.name.lower()}")(points[..., 0], points[..., 1])

    def dshape(self, points) -> np.ndarray:
        """dN_a/d(xi, eta) at reference points (..., 2): (..., n_nodes, 2)."""
        points = np.asarray(points, dtype=float)
        return getattr(generated, f"dshape_{self.name.lower()}")(points[..., 0], points[..., 1])

    def quadrature(self, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Rule (points (nq, 2), weights (nq,)); n is n_1d (quad) or exact degree (tri)."""
        n = self.default_quadrature if n is None else n
        return quad_rule(n) if self.shape_kind == "quad" else tri_rule(n)


_L2 = LineFamily("L2", 2, _frozen(generated.LINE_NODES["L2"]))
_L3 = LineFamily("L3", 3, _frozen(generated.LINE_NODES["L3"]))
_QUAD_EDGES = ((0, 1, 4), (1, 2, 5), (2, 3, 6), (3, 0, 7))
_TRI_EDGES = ((0, 1, 3), (1, 2, 4), (2, 0, 5))


def _family(name, degree, kind, meshio_type, edges, edge, rule) -> ElementFamily:
    nodes = _frozen(generated.REF_NODES[name])
    return ElementFamily(name, len(nodes), degree, kind, nodes, meshio_type, edges, edge, rule)


# T3 uses the degree-2 rule and T6 the degree-4 rule so that the axisymmetric N_a / r terms of
# the hoop strain are integrated well (they are not polynomial).
FAMILIES: dict[str, ElementFamily] = {
    "Q4": _family("Q4", 1, "quad", "quad", tuple(e[:2] for e in _QUAD_EDGES), _L2, 2),
    "Q8": _family("Q8", 2, "quad", "quad8", _QUAD_EDGES, _L3, 3),
    "Q9": _family("Q9", 2, "quad", "quad9", _QUAD_EDGES, _L3, 3),
    "T3": _family("T3", 1, "tri", "triangle", tuple(e[:2] for e in _TRI_EDGES), _L2, 2),
    "T6": _family("T6", 2, "tri", "triangle6", _TRI_EDGES, _L3, 4),
}


@dataclass(frozen=True, eq=False)
class SolidFamily:
    """A hexahedral Lagrange family on [-1, 1]^3 with its generated kernels and its faces."""

    name: str
    n_nodes: int
    degree: int
    ref_nodes: np.ndarray  # (n_nodes, 3), meshio/VTK order
    meshio_type: str
    faces: tuple[tuple[int, ...], ...]  # local nodes of each face, in the face family's order
    face: ElementFamily
    default_quadrature: int  # n_1d of the tensor Gauss rule
    shape_kind: str = "hex"

    @property
    def dim(self) -> int:
        return 3

    def shape(self, points) -> np.ndarray:
        """N_a at reference points (..., 3): (..., n_nodes)."""
        points = np.asarray(points, dtype=float)
        return getattr(generated, f"shape_{self.name.lower()}")(*np.moveaxis(points, -1, 0))

    def dshape(self, points) -> np.ndarray:
        """dN_a/d(xi, eta, zeta) at reference points (..., 3): (..., n_nodes, 3)."""
        points = np.asarray(points, dtype=float)
        return getattr(generated, f"dshape_{self.name.lower()}")(*np.moveaxis(points, -1, 0))

    def quadrature(self, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Tensor Gauss rule with n points a direction (default: full integration)."""
        return hex_rule(self.default_quadrature if n is None else n)


# Faces x-, x+, y-, y+, z-, z+ of the VTK hexahedron: corners counter-clockwise from outside,
# then (H27) the midpoints of the face's edges in the same turn and the face centre.
_HEX_FACES = ((0, 4, 7, 3, 16, 15, 19, 11, 20), (1, 2, 6, 5, 9, 18, 13, 17, 21),
              (0, 1, 5, 4, 8, 17, 12, 16, 22), (3, 7, 6, 2, 19, 14, 18, 10, 23),
              (0, 3, 2, 1, 11, 10, 9, 8, 24), (4, 5, 6, 7, 12, 13, 14, 15, 25))


def _solid(name, degree, meshio_type, face, rule) -> SolidFamily:
    nodes = _frozen(generated.REF_NODES[name])
    faces = tuple(f[: face.n_nodes] for f in _HEX_FACES)
    return SolidFamily(name, len(nodes), degree, nodes, meshio_type, faces, face, rule)


# Full integration: 2^3 points for H8, 3^3 for H27 (exact for the stiffness of a
# parallelepiped cell).
SOLID_FAMILIES: dict[str, SolidFamily] = {
    "H8": _solid("H8", 1, "hexahedron", FAMILIES["Q4"], 2),
    "H27": _solid("H27", 2, "hexahedron27", FAMILIES["Q9"], 3),
}
_ALL = FAMILIES | SOLID_FAMILIES
_BY_MESHIO = {f.meshio_type: f for f in _ALL.values()}


def get_family(name: str) -> ElementFamily | SolidFamily:
    """The registered family called ``name``; ValueError naming the allowed ones otherwise."""
    if name not in _ALL:
        raise ValueError(f"unknown element family {name!r}; allowed: {', '.join(_ALL)}")
    return _ALL[name]


def family_for_meshio_type(cell_type: str) -> ElementFamily | SolidFamily:
    """The family whose meshio cell type is ``cell_type`` (e.g. "quad9" -> Q9)."""
    if cell_type not in _BY_MESHIO:
        raise ValueError(f"no element family for meshio cell type {cell_type!r}; "
                         f"allowed: {', '.join(_BY_MESHIO)}")
    return _BY_MESHIO[cell_type]
