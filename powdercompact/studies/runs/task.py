"""The task every engine runs: one scene into its folder, a failure reported, not raised."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from powdercompact.runner import History, resume, run_scene
from powdercompact.scene import Scene

# -- the task ----------------------------------------------------------------------------------

def execute(name: str, scene: dict, directory: str, checkpoint: str | None = None) -> History:
    """Run one scene into ``directory`` (from ``checkpoint`` if given); never raises for a
    failed run: the History then says "failed" and holds the rows converged before it.

    This is the one task function every engine runs (local processes, Dask workers, serial).
    """

    t0 = time.perf_counter()
    directory = Path(directory)
    try:
        sc = Scene.model_validate(scene)
        if checkpoint is None:
            h = run_scene(sc, directory, progress=False)
        else:
            h = resume(sc, checkpoint, directory, progress=False)
    except Exception as exc:  # a failed run is reported, not raised (module docstring)
        h = getattr(exc, "history", None)
        if not isinstance(h, History):
            h = History({}, np.zeros(0, np.int64), {}, directory)
        h.info = {**h.info, "status": "failed",
                  "message": f"{type(exc).__name__}: {exc}",
                  "wall_time_s": time.perf_counter() - t0}
    h.info = {**h.info, "name": name}
    return h
