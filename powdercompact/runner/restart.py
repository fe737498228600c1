"""``run --resume``: continue a killed or interrupted run in its folder from its last checkpoint.

The folder's run.json must name the same scene; the newest checkpoint in it (the restart file
``checkpoint.npz`` or a ``checkpoint_stage<n>.npz``, by step) must read back whole and belong
to this scene's model, else the resume is refused with one line. The history rows written
after that checkpoint are dropped and computed again, so the finished history.csv is, bit for
bit, the one the run would have written without stopping. A folder with no checkpoint yet
starts the run again from its first increment.
"""

from __future__ import annotations

import logging
from pathlib import Path

from powdercompact.io.history import HistoryMismatch
from powdercompact.io.outdir import OutputError, clear
from powdercompact.io.runinfo import read_run_json
from powdercompact.observers.checkpoint import (
    RESTART_NAME,
    CheckpointError,
    load_checkpoint,
    verify_model,
)
from powdercompact.runner.build import build_model
from powdercompact.runner.execute import _run, run_scene
from powdercompact.runner.history import History, load_history

log = logging.getLogger("powdercompact.run")


class ResumeError(OutputError):
    """A run folder that cannot be continued (another scene, a damaged or foreign checkpoint):
    a folder that cannot be used as asked, exit 2 from the command line."""


def checkpoints_in(out: Path) -> list[Path]:
    """The checkpoint files of a run folder."""
    return sorted([*out.glob("checkpoint_stage*.npz"), *out.glob(RESTART_NAME)])


def latest_checkpoint(out: Path):
    """The verified checkpoint with the highest step among the folder's, or None."""
    found = [load_checkpoint(p) for p in checkpoints_in(out)]  # any damaged one is refused
    found = [c for c in found if c.run_state is not None]
    return max(found, key=lambda c: (c.cell.step, c.stage_state is None), default=None)


def continue_run(scene, out_dir, progress=False) -> History:
    """Continue the run of ``scene`` in ``out_dir`` (module docstring)."""

    out = Path(out_dir)
    try:
        info = read_run_json(out / "run.json")
    except (OSError, ValueError) as exc:
        raise ResumeError(f"{out / 'run.json'}: cannot be read ({exc}); --overwrite starts "
                          "the run again") from None
    here = scene.to_dict()
    if info.get("scene") != here:
        differ = sorted(k for k in set(here) | set(info.get("scene") or {})
                        if here.get(k) != (info.get("scene") or {}).get(k))
        raise ResumeError(f"--resume: the scene differs from the run in {out} (in "
                          f"{', '.join(f'[{k}]' for k in differ)}); --overwrite starts anew")
    if info.get("status") == "completed":
        log.info("the run in %s has completed already: nothing to resume", out)
        return load_history(out)
    try:
        ck = latest_checkpoint(out)
    except CheckpointError as exc:
        raise ResumeError(f"--resume refused: {exc}") from None
    if ck is None:
        log.info("no checkpoint in %s yet: the run starts again from its first increment", out)
        clear(out)
        return run_scene(scene, out, progress=progress)
    model = build_model(scene)
    try:
        verify_model(ck, model, here)
    except CheckpointError as exc:
        raise ResumeError(f"--resume refused: {exc}") from None
    # temporaries of a killed write, in the run folder and below it (a VTK frame being written)
    for stale in [*out.rglob(".*.part"), *out.rglob(".*.new")]:
        stale.unlink(missing_ok=True)
    done = ck.stages_done
    numbered = list(enumerate(scene.stages, 1))[done:]
    where = (f"stage {done + 1}, step {ck.cell.step}" if ck.stage_state is not None
             else f"the end of stage {done}, step {ck.cell.step}")
    log.info("resuming from %s (%s)", ck.path.name, where)
    try:
        return _run(scene, model, numbered, out, progress, None, restart=ck)
    except HistoryMismatch as exc:
        raise ResumeError(f"--resume refused: {exc}") from None
