"""Meshes: the Mesh (2D) and SolidMesh (3D) bases and their checks, the built-in generators and
meshio input/output."""

from powdercompact.mesh.annulus import QuarterAnnulus
from powdercompact.mesh.base import Mesh, MeshError
from powdercompact.mesh.box import Box
from powdercompact.mesh.meshio_io import MeshFile, read_mesh, to_meshio, write_mesh
from powdercompact.mesh.octant import ShellOctant, SphereOctant
from powdercompact.mesh.octant_layer import SurfaceLayerOctant
from powdercompact.mesh.quarter_disk import QuarterDisk
from powdercompact.mesh.rectangle import Rectangle
from powdercompact.mesh.solid import SolidMesh, SolidMeshFile
from powdercompact.mesh.surface_layer import SurfaceLayerDisk

__all__ = [
    "Box",
    "Mesh",
    "MeshError",
    "MeshFile",
    "QuarterAnnulus",
    "QuarterDisk",
    "Rectangle",
    "ShellOctant",
    "SolidMesh",
    "SolidMeshFile",
    "SphereOctant",
    "SurfaceLayerDisk",
    "SurfaceLayerOctant",
    "read_mesh",
    "to_meshio",
    "write_mesh",
]
