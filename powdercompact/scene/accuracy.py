"""The [accuracy] table: ask for a relative error instead of a mesh (docs/accuracy.md).

The discretisation (element pair, mesh level, grading, surface refinement, step cap, Newton
tolerance) is then the cheapest one the shipped calibration says meets ``target`` on the
quantities of the scene's load path (:func:`powdercompact.calibration.choose`). Validation
writes what it chose into ``choice`` (and into [mesh] and [stepping]), so the scene as run, in
run.json, states the choice and its estimated error; a scene read back with its ``choice``
must get the same choice again.
"""

from __future__ import annotations

from typing import Any

from pydantic import Field

from powdercompact.calibration import CalibrationError, choose
from powdercompact.scene.base import _given, _Table
from powdercompact.scene.geometry import MeshSpec


class Accuracy(_Table):
    target: float = Field(ge=1e-4, le=0.5)
    choice: dict[str, Any] | None = None


def accuracy_problems(scene) -> list[str]:
    """Resolve ``scene.accuracy`` into [mesh] and [stepping]; the problems, one a line."""
    acc = scene.accuracy
    if acc is None:
        return []
    if "mesh" in scene.model_fields_set and acc.choice is None:
        return ["[accuracy] target: give either [accuracy] or [mesh], not both (an explicit "
                "[mesh] fixes the discretisation itself; remove one of the two tables)"]
    if scene.geometry.kind != "sphere":
        return [f"[accuracy] target: calibrated for the sphere only (geometry kind = "
                f"{scene.geometry.kind!r}); give a [mesh] instead"]
    kinds = list(dict.fromkeys(s.kind for s in scene.stages if s.kind != "unload"))
    if len(kinds) != 1:
        return [f"[accuracy] target: calibrated for a single load path, the scene has "
                f"{', '.join(kinds)}; give a [mesh] instead"]
    st = scene.stepping
    fixed = {k: getattr(st, k) for k in ("max_increment", "tolerance", "contact_events")
             if _given(st, k)}
    try:
        choice = choose(kinds[0], acc.target, fixed)
    except CalibrationError as exc:
        return [f"[accuracy] target: {exc}"]
    record = choice.as_dict()
    if acc.choice is not None and acc.choice != record:
        return ["[accuracy] choice: differs from what the calibration now picks for this "
                "target (a scene written by an older calibration); remove the choice key"]
    k = choice.knobs
    scene.mesh = MeshSpec(element=k["element"], pressure=k["pressure"], level=k["level"],
                          grading=float(k["grading"]),
                          surface_refinement=int(k["surface_refinement"]))
    st.max_increment = float(k["max_increment"])
    st.tolerance = float(k["tolerance"])
    st.contact_events = k["contact_events"]
    st.initial_increment = min(st.initial_increment, st.max_increment)
    acc.choice = record
    return []
