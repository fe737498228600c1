"""Meshes: the Mesh base and its checks, the built-in generators and meshio input/output."""

from powdercompact.mesh.annulus import QuarterAnnulus
from powdercompact.mesh.base import Mesh, MeshError
from powdercompact.mesh.meshio_io import MeshFile, read_mesh, to_meshio, write_mesh
from powdercompact.mesh.quarter_disk import QuarterDisk
from powdercompact.mesh.rectangle import Rectangle

__all__ = [
    "Mesh",
    "MeshError",
    "MeshFile",
    "QuarterAnnulus",
    "QuarterDisk",
    "Rectangle",
    "read_mesh",
    "to_meshio",
    "write_mesh",
]
