"""Load stages built and checked in Python, for a study's scenes (instead of raw dicts).

Each function returns one ``[[load.stage]]`` as the dict a scene holds (what a
:class:`~powdercompact.studies.runs.RunSpec` takes), validated at once against the load path it
names: a bad key or value is a :class:`~powdercompact.scene.SceneError` naming it, before any
run starts. :func:`stage` takes any registered kind (a plugin's too); the others are the
built-in paths with their stop keys as keyword arguments. :func:`with_stages` puts stages into
a scene::

    from powdercompact.studies.loading import closed_die, proportional, unload, with_stages
    scene = with_stages(base, closed_die(to_density=0.8), unload(),
                        proportional(1.15, to_density=0.81))
"""

from __future__ import annotations

import copy

from pydantic import ValidationError

from powdercompact.scene import SceneError, Stage, describe


def stage(kind: str, **keys) -> dict:
    """One stage of load path ``kind`` with ``keys`` (its stop key and declared parameters)."""
    data = {"kind": kind, **{k: v for k, v in keys.items() if v is not None}}
    try:
        checked = Stage.model_validate(data)
    except ValidationError as exc:
        raise SceneError([f"[load.stage] {line}" for line in describe(exc, Stage,
                                                                      tables=False)]) from None
    dumped = checked.model_dump(mode="json", exclude_none=True)
    return {**data, **{k: v for k, v in dumped.items() if k not in data}}  # the caller's order


def uniaxial(*, to_Ez=None, to_density=None, to_Sz_sy=None) -> dict:
    """Uniaxial compression (Sr = 0) to one target."""
    return stage("uniaxial", to_Ez=to_Ez, to_density=to_density, to_Sz_sy=to_Sz_sy)


def closed_die(*, to_Ez=None, to_density=None, to_Sz_sy=None) -> dict:
    """Closed-die compaction (Er = 0) to one target."""
    return stage("closed_die", to_Ez=to_Ez, to_density=to_density, to_Sz_sy=to_Sz_sy)


def isostatic(*, to_Ez=None, to_density=None, to_Sz_sy=None) -> dict:
    """Isostatic straining (Er = Ez) to one target."""
    return stage("isostatic", to_Ez=to_Ez, to_density=to_density, to_Sz_sy=to_Sz_sy)


def proportional(psi_pi: float, *, to_Ez=None, to_Er=None, to_density=None,
                 to_Sz_sy=None) -> dict:
    """Proportional straining dEz = dEr tan(psi_pi pi) to one target."""
    return stage("proportional", psi_pi=psi_pi, to_Ez=to_Ez, to_Er=to_Er,
                 to_density=to_density, to_Sz_sy=to_Sz_sy)


def radial(*, to_Er=None, to_density=None) -> dict:
    """Radial compression (Sz = 0) to one target."""
    return stage("radial", to_Er=to_Er, to_density=to_density)


def unload() -> dict:
    """Both walls back until their loads vanish."""
    return stage("unload")


def with_stages(scene: dict, *stages: dict) -> dict:
    """A copy of ``scene`` whose load stages are ``stages``, in order."""
    out = copy.deepcopy(scene)
    out["load"] = {"stage": [dict(s) for s in stages]}
    return out
