"""Scenes: one TOML file that says everything a run needs, checked before any work is done.

A scene names the particle (geometry), its mesh, material and kinematics, the rigid walls,
the sequence of load stages, the step control and the outputs. Every table is a pydantic model
with ``extra="forbid"`` and strict types, so a misspelt key or a string where a number belongs
is refused rather than silently defaulted. Problems are reported one a line in TOML terms,
``[stepping] max_increment: must be > 0 (got -1.0)``, through :class:`SceneError`.

Targets that no run could reach (a closed-die stage past full density, a density target below
the density the stage starts at) are refused here too, from the kinematics of the unit cell
alone: density = (2/3) exp(-(2 Er + Ez)) (eq. 1; docs/theory.md section 9). The key reference with
units, defaults and ranges is docs/scene.md.
"""

from powdercompact.loadpaths.paths import STOP_KEYS
from powdercompact.scene.base import INITIAL_DENSITY
from powdercompact.scene.errors import SceneError, describe
from powdercompact.scene.geometry import (
    DEFAULT_PRESSURE,
    ELEMENT_PRESSURE,
    MESH_KEYS_USED,
    MIXED_PAIRS,
    Geometry,
    MeshSpec,
)
from powdercompact.scene.loading import load_scene
from powdercompact.scene.material import Kinematics, MaterialSpec
from powdercompact.scene.model import Scene, SceneInfo, keys_by_table
from powdercompact.scene.output import VTK_FIELDS, Output
from powdercompact.scene.stages import Load, Stage
from powdercompact.scene.stepping import Stepping
from powdercompact.scene.walls import Walls, WallShape

__all__ = [
    "DEFAULT_PRESSURE", "ELEMENT_PRESSURE", "INITIAL_DENSITY", "MESH_KEYS_USED", "MIXED_PAIRS",
    "STOP_KEYS", "VTK_FIELDS", "Geometry", "Kinematics", "Load", "MaterialSpec", "MeshSpec",
    "Output", "Scene", "SceneError", "SceneInfo", "Stage", "Stepping", "WallShape", "Walls",
    "describe",
    "keys_by_table", "load_scene",
]
