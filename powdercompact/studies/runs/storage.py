"""A study's files: run folders, histories read back, checkpoints, reuse checks, spec.json."""

from __future__ import annotations

import json
from pathlib import Path

from powdercompact.io.atomic import atomic_open
from powdercompact.io.runinfo import read_run_json
from powdercompact.observers.checkpoint import CheckpointError, load_checkpoint
from powdercompact.runner.history import load_history as load_history
from powdercompact.studies.runs.spec import RunSpec

RUNS = "runs"
SPEC_FILE = "spec.json"


# -- files -------------------------------------------------------------------------------------

def run_dir(out_dir, name: str) -> Path:
    """Where run ``name`` of a study in ``out_dir`` writes."""
    return Path(out_dir) / RUNS / name


def last_checkpoint(directory) -> Path:
    """The checkpoint a completed run wrote after its last stage."""

    directory = Path(directory)
    info = read_run_json(directory / "run.json")
    names = [s["checkpoint"] for s in info.get("stages", []) if s.get("checkpoint")]
    if info.get("status") != "completed" or not names:
        raise FileNotFoundError(f"{directory}: no completed run with checkpoints")
    return directory / names[-1]


def _clear(directory: Path) -> None:
    """Remove the files of an earlier run (a stale checkpoint must not pass for this run's)."""
    if not directory.is_dir():
        return
    for pattern in ("checkpoint_stage*.npz", "checkpoint.npz", "history.csv", "history.csv.part",
                    "run.json", SPEC_FILE):
        for p in directory.glob(pattern):
            p.unlink()



def _completed(directory: Path, scene: dict, checkpoint: str | None,
               parent: bool = False) -> bool:
    """Whether the run in ``directory`` can be reused: completed, the same scene (and parent
    checkpoint), and, for a ``parent`` of other runs, a last checkpoint that verifies (format,
    content digest): a damaged one makes the run run again, never fail its children."""

    try:
        info = read_run_json(directory / "run.json")
    except (OSError, ValueError):
        return False
    if info.get("status") != "completed" or info.get("scene") != scene:
        return False
    if checkpoint is not None and info.get("resumed_from") != str(checkpoint):
        return False
    if parent and not _verifies(directory):
        return False
    return (directory / "history.csv").exists() or not scene.get("output", {}).get("history",
                                                                                   True)


def _verifies(directory: Path) -> bool:
    try:
        load_checkpoint(last_checkpoint(directory))
    except (CheckpointError, FileNotFoundError, OSError, ValueError):
        return False
    return True


def _write_spec(directory: Path, spec: RunSpec, scene: dict, checkpoint) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    with atomic_open(directory / SPEC_FILE, "w", encoding="utf-8") as fh:
        json.dump({"name": spec.name, "scene": spec.scene, "resume_from": spec.resume_from,
                   "relative": spec.relative, "scene_as_run": scene,
                   "checkpoint": None if checkpoint is None else str(checkpoint)},
                  fh, indent=2)
        fh.write("\n")
