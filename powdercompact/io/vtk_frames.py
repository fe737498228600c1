"""One output frame of a run as plain arrays, and its export to a VTK ``.vtu`` file.

The solver fills a :class:`Frame`; this module turns it into a meshio mesh (points embedded in
3D as (r, z, 0), the displacement as a 3-component vector) and writes it atomically, so a run
killed mid-write never leaves a truncated frame under its final name. pyvista is not needed
here: meshio writes the XML, and ParaView or pyvista read it back.

Array conventions of the section (see docs/architecture.md):

- point data with 2 components is an (r, z) vector; cell data with 4 components is a symmetric
  tensor in the order (rr, zz, thetatheta, rz), e.g. ``"stress"``; anything else is a set of
  scalars. :mod:`powdercompact.io.revolve` relies on this when it mirrors and rotates fields.
- ``time`` is -Ez of the increment (the compressive axial strain, so that the series' time runs
  forward as the compaction proceeds), written to the file as the field-data array
  ``TimeValue`` that ParaView reads as the frame's time.
- ``measures`` holds the unit-cell quantities of the increment (:data:`FRAME_MEASURES`: Ez,
  Er, density), written as field-data arrays of those names, so a frame read back says where
  it lies on the path (the pictures' titles).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import meshio
import numpy as np

from powdercompact.io.atomic import atomic_path

CELL_TYPES = ("triangle", "triangle6", "quad", "quad8", "quad9")
FRAME_MEASURES = ("Ez", "Er", "density")


@dataclass
class Frame:
    """State of the axisymmetric section at one converged increment.

    Attributes:
        nodes: (n, 2) reference coordinates (r, z), length units of the scene.
        displacement: (n, 2) nodal displacement (u_r, u_z).
        cells: (n_cells, k) int node indices, meshio/VTK node order, counter-clockwise in (r, z).
        cell_type: meshio cell name, one of :data:`CELL_TYPES`.
        time: -Ez of the increment (the series' time in ParaView).
        point_data: name -> (n,) or (n, c) nodal fields (``"contact_status"``, ...).
        cell_data: name -> (n_cells,) or (n_cells, c) element fields (``"stress"`` as
            (rr, zz, thetatheta, rz), ``"von_mises"``, ``"eff_plastic_strain"``, ...).
        walls: rigid walls as (normal, position): normal ``"r"`` is the wall r = position,
            ``"z"`` is the wall z = position (current positions, for drawing).
        outlines: label -> (k, 2) points (r, z) along a wall that is not normal to an axis
            (a sphere or cylinder punch), where it is at this increment (for drawing).
        measures: the increment's :data:`FRAME_MEASURES` (Ez, Er, density), where known.
    """

    nodes: np.ndarray
    displacement: np.ndarray
    cells: np.ndarray
    cell_type: str
    time: float = 0.0
    point_data: dict[str, np.ndarray] = field(default_factory=dict)
    cell_data: dict[str, np.ndarray] = field(default_factory=dict)
    walls: list[tuple[str, float]] = field(default_factory=list)
    measures: dict[str, float] = field(default_factory=dict)
    outlines: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        if self.cell_type not in CELL_TYPES:
            raise ValueError(f"cell_type {self.cell_type!r} not in {CELL_TYPES}")
        self.nodes = np.asarray(self.nodes, dtype=float)
        self.displacement = np.asarray(self.displacement, dtype=float)
        self.cells = np.asarray(self.cells, dtype=np.int64)
        if self.nodes.shape != self.displacement.shape or self.nodes.shape[1:] != (2,):
            raise ValueError("nodes and displacement must both be (n, 2)")

    def coordinates(self, deformed: bool = True) -> np.ndarray:
        """(n, 2) current (deformed) or reference coordinates (r, z)."""
        return self.nodes + self.displacement if deformed else self.nodes.copy()


def walls_field_data(walls) -> dict[str, np.ndarray]:
    """Wall positions as field data ``wall_r``, ``wall_z``: a frame read back can draw them."""
    return {
        f"wall_{normal}": np.array([pos for n, pos in walls if n == normal], dtype=float)
        for normal in ("r", "z")
    }


def walls_from_field_data(field_data) -> list[tuple[str, float]]:
    """Inverse of :func:`walls_field_data`."""
    return [
        (normal, float(pos))
        for normal in ("r", "z")
        for pos in np.ravel(field_data.get(f"wall_{normal}", []))
    ]


OUTLINE = "wall_outline_"  # field data of a drawn wall: r0, z0, r1, z1, ... (field data is flat)


def outlines_field_data(outlines) -> dict[str, np.ndarray]:
    """Each wall outline as field data ``wall_outline_<label>``, its (r, z) pairs in a row."""
    return {OUTLINE + label: np.ravel(np.asarray(points, dtype=float))
            for label, points in outlines.items()}


def outlines_from_field_data(field_data) -> dict[str, np.ndarray]:
    """Inverse of :func:`outlines_field_data`."""
    return {name[len(OUTLINE):]: np.ravel(value).astype(float).reshape(-1, 2)
            for name, value in field_data.items() if name.startswith(OUTLINE)}


def measures_field_data(measures) -> dict[str, np.ndarray]:
    """The frame's measures as one-value field-data arrays (only :data:`FRAME_MEASURES`)."""
    return {k: np.array([float(measures[k])]) for k in FRAME_MEASURES if k in measures}


def measures_from_field_data(field_data) -> dict[str, float]:
    """Inverse of :func:`measures_field_data`."""
    return {k: float(np.ravel(field_data[k])[0]) for k in FRAME_MEASURES if k in field_data}


def frame_to_meshio(frame: Frame, *, deformed: bool = True) -> meshio.Mesh:
    """The section as a meshio mesh: points (r, z, 0), fields unchanged, displacement in 3D."""
    n = len(frame.nodes)
    points = np.column_stack([frame.coordinates(deformed), np.zeros(n)])  # (n, 3)
    point_data = {"displacement": np.column_stack([frame.displacement, np.zeros(n)])}
    point_data.update({k: np.asarray(v) for k, v in frame.point_data.items()})
    cell_data = {k: [np.asarray(v)] for k, v in frame.cell_data.items()}
    field_data = {
        "TimeValue": np.array([frame.time], dtype=float),
        "deformed": np.array([int(deformed)], dtype=np.int64),
    }
    field_data.update(walls_field_data(frame.walls))
    field_data.update(outlines_field_data(frame.outlines))
    field_data.update(measures_field_data(frame.measures))
    return meshio.Mesh(
        points,
        [(frame.cell_type, frame.cells)],
        point_data=point_data,
        cell_data=cell_data,
        field_data=field_data,
    )


def write_vtu(frame: Frame, path: str | os.PathLike, *, deformed: bool = True) -> Path:
    """Write ``frame`` to ``path`` as a VTK unstructured grid and return the path.

    ``deformed`` places the points at X + u (else at X; the displacement is written either way,
    so ParaView's "Warp By Vector" works from the reference configuration). Quadratic section
    cells keep their VTK quadratic type (quad8 -> VTK_QUADRATIC_QUAD, quad9 ->
    VTK_BIQUADRATIC_QUAD, triangle6 -> VTK_QUADRATIC_TRIANGLE). The revolved solid is
    :func:`powdercompact.io.revolve.write_revolved`.
    """
    return write_mesh(frame_to_meshio(frame, deformed=deformed), path)


def write_mesh(mesh: meshio.Mesh, path: str | os.PathLike) -> Path:
    """Write a meshio mesh as .vtu with its field data; the file appears only once complete."""
    path = Path(path)
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
        _insert_field_data(tmp, mesh.field_data)
    return path


def _insert_field_data(path: Path, field_data: dict[str, np.ndarray]) -> None:
    """Add a ``<FieldData>`` block before the first ``<Piece>`` of a .vtu file.

    meshio 5.3 reads field data from .vtu but does not write it; the block is small ASCII
    (``repr`` of each float, so it round-trips exactly). Empty arrays are left out.
    """
    arrays = []
    for name, value in field_data.items():
        value = np.ravel(value)
        if value.size:
            kind = "Int64" if np.issubdtype(value.dtype, np.integer) else "Float64"
            text = " ".join(repr(v.item()) for v in value.astype(kind.lower()))
            arrays.append(
                f'<DataArray type="{kind}" Name="{name}" NumberOfTuples="{value.size}" '
                f'format="ascii">{text}</DataArray>'
            )
    if not arrays:
        return
    xml = path.read_text(encoding="utf-8")
    at = xml.index("<Piece")
    block = "<FieldData>\n" + "\n".join(arrays) + "\n</FieldData>\n"
    path.write_text(xml[:at] + block + xml[at:], encoding="utf-8")


def read_frame(path: str | os.PathLike) -> Frame:
    """Read a section frame written by :func:`write_vtu` back into a Frame."""
    return frame_from_meshio(meshio.read(path, file_format="vtu"))


def frame_from_meshio(mesh: meshio.Mesh) -> Frame:
    """Inverse of :func:`frame_to_meshio`.

    The field-data flag ``deformed`` says whether the points are X + u or X, so the reference
    coordinates come back to round-off either way.
    """
    block = mesh.cells[0]
    u = np.asarray(mesh.point_data["displacement"])[:, :2]
    xy = np.asarray(mesh.points)[:, :2]
    deformed = bool(np.ravel(mesh.field_data.get("deformed", [1]))[0])
    return Frame(
        nodes=xy - u if deformed else xy,
        displacement=u,
        cells=block.data,
        cell_type=block.type,
        time=float(np.ravel(mesh.field_data.get("TimeValue", [0.0]))[0]),
        point_data={k: v for k, v in mesh.point_data.items() if k != "displacement"},
        cell_data={k: v[0] for k, v in mesh.cell_data.items()},
        walls=walls_from_field_data(mesh.field_data),
        measures=measures_from_field_data(mesh.field_data),
        outlines=outlines_from_field_data(mesh.field_data),
    )
