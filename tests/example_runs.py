"""Runs of the example scenes with their mesh level and surface refinement set, made once per
test process (the slow wobble and accuracy tests share them)."""

from pathlib import Path

import powdercompact
from powdercompact.scene import Scene, load_scene

SCENES = Path(__file__).parents[1] / "examples" / "scenes"
_done: dict = {}


def example_history(name: str, tmp_path_factory, refinement: int = 1, level: int = 3,
                    events: str = "land") -> dict:
    """The columns of examples/scenes/NAME.toml at ``[mesh] level`` and ``surface_refinement``
    with ``[stepping] contact_events = events``, run into a temporary folder as `powdercompact
    run` writes (so its VTK frames are landed on, as in the runs of benchmarks/wobble.py)."""
    key = (name, refinement, level, events)
    if key not in _done:
        data = load_scene(SCENES / f"{name}.toml").to_dict()
        data["mesh"]["surface_refinement"] = refinement
        data["mesh"]["level"] = level
        data.setdefault("stepping", {})["contact_events"] = events
        out = tmp_path_factory.mktemp(f"{name}_L{level}_x{refinement}_{events}")
        _done[key] = powdercompact.run(Scene.model_validate(data), out_dir=out / "run").columns
    return _done[key]
