"""The axisymmetric quadrant turned into a whole 3D particle for viewing.

Three plain-array stages, no pyvista:

1. :func:`linear_section` splits quadratic cells into linear triangles and quads through their
   mid-side (and centre) nodes, so the revolved solid follows the curved element edges instead
   of only the corners: quad9 -> 4 quads, quad8 -> 4 corner triangles + the mid-side quad,
   triangle6 -> 4 triangles.
2. :func:`mirror_section` reflects it about the symmetry plane z = 0 (nodes on the plane are
   shared, mirrored cells re-ordered to stay counter-clockwise).
3. :func:`revolve` sweeps it about the axis r = 0 in ``n_theta`` sectors. Each section cell
   becomes one linear solid per sector; nodes on the axis exist once, so the degenerate cells
   there are written as the proper smaller cells instead of collapsed hexahedra:

   ============================  ===============  =================================
   section cell                  nodes on axis    solid per sector
   ============================  ===============  =================================
   quad                          0                hexahedron
   quad                          2 (an edge)      wedge
   quad                          1                split into 2 triangles, below
   triangle                      0 / 1 / 2        wedge / pyramid / tetra
   ============================  ===============  =================================

The nodes stay on the true surface (x = r cos theta, y = r sin theta), so the solid is
inscribed: its side faces are planar trapezoids and its volume is exactly
``sin(dt)/dt * 2 pi * int r dA`` with ``dt = 2 pi / n_theta`` (Pappus times the faceting factor
of an inscribed n-gon; 0.29 % low at n_theta = 48, 1.1 % at 24). Hand-built cells were chosen
over pyvista's ``extrude_rotate`` because that sweeps a surface and leaves zero-thickness
cells, not merged nodes, on the axis.

Fields follow the conventions of :mod:`powdercompact.io.vtk_frames`: (r, z) vectors become
(v_r cos t, v_r sin t, v_z); (rr, zz, tt, rz) tensors become symmetric Cartesian tensors in
VTK's order (xx, yy, zz, xy, yz, xz); cell fields are rotated to the mid-angle of their sector.
"""

from __future__ import annotations

from dataclasses import dataclass

import meshio
import numpy as np

from powdercompact.io.vtk_frames import Frame, measures_field_data, walls_field_data, write_mesh

# local connectivity of the linear pieces of each family (all counter-clockwise in (r, z))
SPLITS = {
    "triangle": [("triangle", [[0, 1, 2]])],
    "triangle6": [("triangle", [[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])],
    "quad": [("quad", [[0, 1, 2, 3]])],
    "quad8": [("triangle", [[0, 4, 7], [1, 5, 4], [2, 6, 5], [3, 7, 6]]), ("quad", [[4, 5, 6, 7]])],
    "quad9": [("quad", [[0, 4, 8, 7], [4, 1, 5, 8], [8, 5, 2, 6], [7, 8, 6, 3]])],
}
REVERSE = {"triangle": [0, 2, 1], "quad": [0, 3, 2, 1]}  # orientation flip under z -> -z


@dataclass
class LinearSection:
    """A section made of linear triangles and quads, meshio-style blocks and cell data.

    ``points`` (n, 2) are (r, z); ``blocks`` is a list of (type, (m, k) connectivity);
    ``cell_data[name]`` is a list aligned with ``blocks``; ``on_axis`` (n,) marks r = 0 nodes.
    """

    points: np.ndarray
    on_axis: np.ndarray
    blocks: list[tuple[str, np.ndarray]]
    point_data: dict[str, np.ndarray]
    cell_data: dict[str, list[np.ndarray]]


def _tolerance(frame: Frame) -> float:
    return 1e-9 * max(float(np.abs(frame.nodes).max(initial=0.0)), 1.0)


def linear_section(frame: Frame, *, deformed: bool = True) -> LinearSection:
    """Split the frame's cells into linear pieces; each piece carries its parent's cell data."""
    cells = frame.cells
    blocks, cell_data = [], {name: [] for name in frame.cell_data}
    for kind, local in SPLITS[frame.cell_type]:
        local = np.asarray(local)  # (s, k)
        blocks.append((kind, cells[:, local].reshape(-1, local.shape[1])))  # (e*s, k)
        for name, value in frame.cell_data.items():
            cell_data[name].append(np.repeat(np.asarray(value), len(local), axis=0))
    point_data = {"displacement": frame.displacement}
    point_data.update({k: np.asarray(v) for k, v in frame.point_data.items()})
    on_axis = np.abs(frame.nodes[:, 0]) <= _tolerance(frame)
    return LinearSection(frame.coordinates(deformed), on_axis, blocks, point_data, cell_data)


def reflect_z(value: np.ndarray) -> np.ndarray:
    """A field seen from the mirror image z -> -z: flips u_z of vectors and rz of tensors."""
    value = np.asarray(value)
    ncomp = value.shape[1] if value.ndim == 2 else 1
    sign = {2: [1.0, -1.0], 4: [1.0, 1.0, 1.0, -1.0]}.get(ncomp)
    return value if sign is None else value * np.asarray(sign)


def mirror_section(section: LinearSection, on_plane: np.ndarray) -> LinearSection:
    """Append the mirror image about z = 0; nodes with ``on_plane`` are shared, not doubled."""
    n = len(section.points)
    off = ~on_plane
    image = np.arange(n)
    image[off] = n + np.arange(off.sum())
    points = np.vstack([section.points, section.points[off] * [1.0, -1.0]])
    blocks = [
        (kind, np.vstack([conn, image[conn][:, REVERSE[kind]]])) for kind, conn in section.blocks
    ]
    point_data = {k: np.concatenate([v, reflect_z(v[off])]) for k, v in section.point_data.items()}
    cell_data = {
        k: [np.concatenate([v, reflect_z(v)]) for v in per_block]
        for k, per_block in section.cell_data.items()
    }
    on_axis = np.concatenate([section.on_axis, section.on_axis[off]])
    return LinearSection(points, on_axis, blocks, point_data, cell_data)


def rotate_field(value: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Field values (m, ...) at angles theta (m,) in Cartesian components.

    (m, 2) vectors (v_r, v_z) -> (m, 3); (m, 4) tensors (rr, zz, tt, rz) -> (m, 6) in VTK's
    symmetric order (xx, yy, zz, xy, yz, xz) from s = s_rr e_r e_r + s_tt e_t e_t + s_zz e_z e_z
    + s_rz (e_r e_z + e_z e_r), e_r = (c, s, 0), e_t = (-s, c, 0); other shapes unchanged.
    """
    value = np.asarray(value)
    if value.ndim != 2 or value.shape[1] not in (2, 4):
        return value
    c, s = np.cos(theta), np.sin(theta)
    if value.shape[1] == 2:
        return np.column_stack([value[:, 0] * c, value[:, 0] * s, value[:, 1]])
    rr, zz, tt, rz = value.T
    return np.column_stack(
        [rr * c**2 + tt * s**2, rr * s**2 + tt * c**2, zz, (rr - tt) * c * s, rz * s, rz * c]
    )


def _first(mask: np.ndarray) -> np.ndarray:
    """Roll each row so that the first True of ``mask`` (m, k) comes first: (m, k) indices."""
    k = mask.shape[1]
    return (np.argmax(mask, axis=1)[:, None] + np.arange(k)) % k


def _classify(section: LinearSection):
    """Triangles and quads (conn, cell data) ready to sweep, with quads touching the axis at one
    node split into two triangles (rolled so the axis node is first; both keep it)."""
    tris, quads = [], []
    for b, (kind, conn) in enumerate(section.blocks):
        data = {k: v[b] for k, v in section.cell_data.items()}
        if kind == "triangle":
            tris.append((conn, data))
            continue
        ax = section.on_axis[conn]  # (m, 4)
        edge = ax & np.roll(ax, 1, axis=1)  # node i and i-1 on the axis
        keep = (ax.sum(1) == 0) | ((ax.sum(1) == 2) & edge.any(1))
        quads.append((conn[keep], {k: v[keep] for k, v in data.items()}))
        split = np.take_along_axis(conn[~keep], _first(ax[~keep]), axis=1)  # (m, 4)
        halves = np.vstack([split[:, [0, 1, 2]], split[:, [0, 2, 3]]])
        tris.append((halves, {k: np.concatenate([v[~keep]] * 2) for k, v in data.items()}))
    return tris, quads


class _Sweep:
    """Index arithmetic of the revolved nodes: axis nodes once, the others once per layer."""

    def __init__(self, on_axis: np.ndarray, n_theta: int):
        self.on_axis, self.n_theta = on_axis, n_theta
        self.n_axis = int(on_axis.sum())
        self.slot = np.empty(len(on_axis), dtype=np.int64)
        self.slot[on_axis] = np.arange(self.n_axis)
        self.slot[~on_axis] = np.arange(len(on_axis) - self.n_axis)

    def at(self, node: np.ndarray, layer: int) -> np.ndarray:
        """(m, n_theta) revolved index of section nodes ``node`` (m,) in sector j, layer j+layer."""
        j = (np.arange(self.n_theta) + layer) % self.n_theta  # (n_theta,)
        node = node[:, None]
        off = self.n_axis + self.slot[node] * self.n_theta + j
        return np.where(self.on_axis[node], self.slot[node], off)  # (m, n_theta)


def _solids(sweep: _Sweep, tris, quads):
    """Yield (solid type, (m, n_theta, k) connectivity, (m,) cell data dict) for every class.

    Node orders are meshio's (its wedge is gmsh's: the (0, 1, 2) face points into the cell).
    A counter-clockwise (r, z) face at angle t has its right-hand normal along -e_t, out of the
    sector, so hexahedra and wedges list the layer j+1 face first; the orders of the cells on
    the axis are the ones with positive volume (tests/test_vtk.py checks every case).
    """
    for conn, data in tris:
        on = sweep.on_axis[conn]
        for n_on, kind in ((0, "wedge"), (1, "pyramid"), (2, "tetra")):
            sel = on.sum(1) == n_on
            c = np.take_along_axis(conn[sel], _first(on[sel] if n_on < 2 else ~on[sel]), axis=1)
            a, b, d = c.T
            lay = {
                "wedge": [(a, 1), (b, 1), (d, 1), (a, 0), (b, 0), (d, 0)],
                "pyramid": [(b, 0), (d, 0), (d, 1), (b, 1), (a, 0)],
                "tetra": [(a, 1), (a, 0), (b, 0), (d, 0)],
            }[kind]
            yield kind, np.stack([sweep.at(i, j) for i, j in lay], -1), _take(data, sel)
    for conn, data in quads:
        on = sweep.on_axis[conn]
        for n_on, kind in ((0, "hexahedron"), (2, "wedge")):
            sel = on.sum(1) == n_on
            roll = _first(on[sel] & np.roll(on[sel], -1, axis=1)) + 1  # axis edge -> (3, 0)
            c = np.take_along_axis(conn[sel], roll % 4 if n_on else _first(~on[sel]), axis=1)
            a, b, d, e = c.T
            lay = {
                "hexahedron": [(a, 1), (b, 1), (d, 1), (e, 1), (a, 0), (b, 0), (d, 0), (e, 0)],
                "wedge": [(a, 0), (b, 0), (b, 1), (e, 0), (d, 0), (d, 1)],
            }[kind]
            yield kind, np.stack([sweep.at(i, j) for i, j in lay], -1), _take(data, sel)


def _take(data: dict, sel: np.ndarray) -> dict:
    return {k: v[sel] for k, v in data.items()}


def revolve(
    frame: Frame, n_theta: int = 24, mirror: bool = True, *, deformed: bool = True
) -> meshio.Mesh:
    """The section (mirrored about z = 0 when ``mirror``) swept about the z axis: a meshio mesh
    of linear solids with rotated point and cell fields (see the module docstring)."""
    if n_theta < 3:
        raise ValueError("n_theta must be at least 3")
    section = linear_section(frame, deformed=deformed)
    if mirror:
        on_plane = np.abs(frame.nodes[:, 1]) <= _tolerance(frame)
        section = mirror_section(section, on_plane)
    sweep = _Sweep(section.on_axis, n_theta)
    theta = 2.0 * np.pi * np.arange(n_theta) / n_theta  # (n_theta,) layer angles
    mid = theta + np.pi / n_theta  # sector mid-angles

    ax, off = section.on_axis, ~section.on_axis
    r = np.repeat(section.points[off, 0], n_theta)  # node-major, as in _Sweep
    t = np.tile(theta, off.sum())
    z_axis, z_off = section.points[ax, 1], np.repeat(section.points[off, 1], n_theta)
    points = np.vstack(
        [
            np.column_stack([np.zeros_like(z_axis), np.zeros_like(z_axis), z_axis]),
            np.column_stack([r * np.cos(t), r * np.sin(t), z_off]),
        ]
    )
    point_data = {
        k: np.concatenate(
            [
                rotate_field(v[ax], np.zeros(ax.sum())),
                rotate_field(np.repeat(v[off], n_theta, axis=0), t),
            ]
        )
        for k, v in section.point_data.items()
    }

    tris, quads = _classify(section)
    by_type: dict[str, list] = {}
    for kind, conn, data in _solids(sweep, tris, quads):
        if len(conn):
            by_type.setdefault(kind, []).append((conn, data))
    cells, cell_data = [], {k: [] for k in section.cell_data}
    for kind in ("tetra", "pyramid", "wedge", "hexahedron"):
        if kind not in by_type:
            continue
        pieces = by_type[kind]
        cells.append((kind, np.concatenate([c.reshape(-1, c.shape[-1]) for c, _ in pieces])))
        for k in cell_data:
            values = np.concatenate([d[k] for _, d in pieces])  # (m, ...)
            m = len(values)
            cell_data[k].append(rotate_field(np.repeat(values, n_theta, axis=0), np.tile(mid, m)))
    field_data = {"TimeValue": np.array([frame.time], dtype=float)}
    field_data.update(walls_field_data(frame.walls))
    field_data.update(measures_field_data(frame.measures))
    return meshio.Mesh(
        points, cells, point_data=point_data, cell_data=cell_data, field_data=field_data
    )


def write_revolved(frame: Frame, path, n_theta: int, *, deformed: bool = True):
    """Write the mirrored section of ``frame`` revolved into a 3D solid of ``n_theta`` sectors
    (:func:`revolve`) to ``path`` as .vtu, and return the path."""
    return write_mesh(revolve(frame, n_theta=n_theta, deformed=deformed), path)
