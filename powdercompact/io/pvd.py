"""A time series of ``.vtu`` frames and its ParaView collection file (``.pvd``).

ParaView opens ``name.pvd`` and scrubs through the frames by their ``timestep`` (here the load
parameter of the increment). The collection is rewritten atomically after every frame, so
whenever a run stops it lists exactly the frames that are complete on disk.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

from powdercompact.io.atomic import atomic_open
from powdercompact.io.revolve import write_revolved
from powdercompact.io.vtk_frames import Frame, write_mesh, write_vtu


def write_pvd(path: str | os.PathLike, entries: list[tuple[float, str]]) -> Path:
    """Write the collection ``path`` listing (time, file) entries; files relative to it."""
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    collection = ET.SubElement(root, "Collection")
    for time, file in entries:
        ET.SubElement(
            collection, "DataSet", timestep=repr(float(time)), group="", part="0", file=file
        )
    ET.indent(root)
    path = Path(path)
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write('<?xml version="1.0"?>\n')
        fh.write(ET.tostring(root, encoding="unicode") + "\n")
    return path


def _entries(path: Path) -> list[tuple[float, str]]:
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def read_pvd(path: str | os.PathLike) -> list[tuple[float, Path]]:
    """The (time, frame file) entries of a collection in file order, paths resolved beside it."""
    path = Path(path)
    return [(t, path.parent / f) for t, f in _entries(path)]


class PvdSeries:
    """Frames ``name_000000.vtu``, ``name_000001.vtu``, ... in ``directory`` and ``name.pvd``.

    ``deformed`` goes to :func:`write_vtu` for every frame; ``revolve`` (a number of sectors)
    writes each as the revolved solid instead (:func:`write_revolved`; a run that wants both the
    section and the 3D solid keeps two series with different names).
    ``resume=True`` continues an existing collection (a run restarted from a checkpoint);
    otherwise the first frame starts a new one.
    """

    def __init__(
        self,
        directory: str | os.PathLike,
        name: str,
        *,
        deformed: bool = True,
        revolve: int | None = None,
        resume: bool = False,
    ):
        self.directory = Path(directory)
        self.name = name
        self.deformed, self.revolve = deformed, revolve
        self.pvd_path = self.directory / f"{name}.pvd"
        self.entries: list[tuple[float, str]] = []
        if resume and self.pvd_path.exists():
            self.entries = _entries(self.pvd_path)

    def __len__(self) -> int:
        return len(self.entries)

    def write(self, frame: Frame) -> Path:
        """Write the next frame, then the collection that lists it; return the frame's path."""
        file = f"{self.name}_{len(self.entries):06d}.vtu"
        path = (write_vtu(frame, self.directory / file, deformed=self.deformed)
                if self.revolve is None else
                write_revolved(frame, self.directory / file, self.revolve, deformed=self.deformed))
        self.entries.append((float(frame.time), file))
        write_pvd(self.pvd_path, self.entries)
        return path

    def write_mesh(self, mesh, time: float) -> Path:
        """Write the next frame given as a meshio mesh (a 3D cell's), then the collection."""
        file = f"{self.name}_{len(self.entries):06d}.vtu"
        path = write_mesh(mesh, self.directory / file)
        self.entries.append((float(time), file))
        write_pvd(self.pvd_path, self.entries)
        return path
