"""The scenes runs are given: defaults filled in, relative targets resolved, checkpoints on."""

from __future__ import annotations

import copy
import math

from powdercompact.cells.measures_2d import density_at, density_rate
from powdercompact.loadpaths import LOADPATHS, LoadPath
from powdercompact.scene import Geometry, Scene

_STRAIN_KEYS = ("to_Ez", "to_Er")


# -- scenes ------------------------------------------------------------------------------------

def validated(scene: dict) -> dict:
    """The scene with every default filled in (what run.json stores)."""
    return Scene.model_validate(scene).to_dict()


def stage_path(stage: dict) -> LoadPath:
    """The LoadPath a [[load.stage]] dict names, built from the keys its class declares."""
    cls = LOADPATHS.get(stage["kind"])
    declared = {k: v for k, v in stage.items() if k in cls.Parameters.model_fields}
    return cls.from_parameters(cls.Parameters.model_validate(declared))


def _section(scene: dict) -> str:
    try:
        return Geometry.model_validate(scene.get("geometry", {})).section
    except ValueError:  # the scene's own validation reports it, with its key
        return "axisymmetric"


def resolve_relative(scene: dict, start: dict) -> dict:
    """``scene`` with its first stage's offset target made absolute from ``start`` (the
    parent's end measures Er, Ez, density); see the module docstring."""
    scene = copy.deepcopy(scene)
    stage = scene["load"]["stage"][0]
    keys = [k for k in _STRAIN_KEYS if k in stage]
    if not keys:
        return scene
    key = keys[0]
    delta = float(stage[key])
    Er0, Ez0 = float(start["Er"]), float(start["Ez"])
    path = stage_path(stage)
    if path.psi is None:  # radial, uniaxial: one driven wall, the strain target is exact
        stage[key] = (Er0 if key == "to_Er" else Ez0) + delta
        return scene
    start0 = (Er0, Ez0)
    target = (Er0 if key == "to_Er" else Ez0) + delta
    length = path.length_to(key[3:], target, start0)
    del stage[key]
    # the parent's density scaled along the path (eq. 1), so the meshed volume carries over
    ratio = math.exp(length * density_rate(*path.direction(), _section(scene)))
    stage["to_density"] = float(start.get("density", density_at(Er0, Ez0))) * ratio
    return scene


def _with_checkpoints(scene: dict) -> dict:
    out = scene.get("output", {})
    if out.get("checkpoint"):
        return scene
    scene = copy.deepcopy(scene)
    scene.setdefault("output", {})["checkpoint"] = True
    return scene
