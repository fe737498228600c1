"""Checkpoints: the converged cell in one .npz file, verified when read, and restoring a Driver.

A checkpoint holds a Driver's :class:`~powdercompact.driver.Snapshot` (``Driver.snapshot()``
writes it, ``Driver.restore()`` takes it back; nothing else of the Driver is read or set), that
is everything the next increment reads: the displacement ``u``, the material state, the active
contact sets, the wall positions, the step and stage counters and, for walls with friction, the
slip history (:class:`~powdercompact.driver.CellState`; a frictionless cell writes none, so its
file is the one it was before friction existed), the internal forces, the predictor tangent and
the unit-cell measures of the last converged increment, the Driver's counters (Newton
iterations, cut-backs), and the scene it was made by (``Scene.to_dict()``, as JSON). Arrays are
stored bit for bit, so a run restarted from a checkpoint repeats the run that went straight
through.

Two kinds, one format: ``checkpoint_stage<n>.npz`` after stage n (``[output] checkpoint``: the
states studies start their probes from), and the restart file ``checkpoint.npz``, rewritten
every ``checkpoint_every`` increments and every ``checkpoint_seconds`` of wall time
(:class:`RestartWriter`). A restart taken inside a stage also holds the stepper's state (the
control t, the next step, the stage's cut-backs and start strains), and both hold the run's
own state (history rows written, VTK frames and targets, stage summaries), so
``powdercompact run --resume`` continues exactly where the checkpoint was taken.

Every file carries its format version, the digest of the model it was made with
(:func:`model_digest`: the scene's model tables, the material class, the mesh's nodes and
cells) and a SHA-256 digest of its own content; a file that is truncated, empty, altered, not
a checkpoint, of another format or of another model is refused with one
:class:`CheckpointError` line. Files are written atomically (a killed run leaves the previous
checkpoint or none) and read without pickle.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from powdercompact.cells.model_2d import WALL_NORMALS
from powdercompact.driver import CellState, Snapshot
from powdercompact.errors import PowderCompactError
from powdercompact.io.atomic import atomic_open

FORMAT = 2
_GROUPS = ("material", "active", "positions", "measures", "friction")
_REQUIRED = ("format", "digest", "model_digest", "u", "f_int", "step", "stage", "scene",
             "counters")
RESTART_NAME = "checkpoint.npz"
MODEL_TABLES = ("geometry", "mesh", "material", "kinematics")


class CheckpointError(PowderCompactError):
    """A checkpoint that cannot be read, or does not fit the model it is restored into."""


@dataclass
class Checkpoint:
    """What a checkpoint file holds (see the module docstring)."""

    cell: CellState
    f_int: np.ndarray
    measures: dict
    iterations: int
    scene: dict
    path: Path | None = None
    tangent: np.ndarray | None = None  # CSR data of the predictor tangent (fixed pattern)
    model_digest: str = ""
    counters: dict = field(default_factory=dict)
    stage_state: dict | None = None  # the stepper inside a stage (None: between stages)
    run_state: dict | None = None  # the run's own state (history rows, VTK, summaries)

    @property
    def stages_done(self) -> int:
        """How many stages of ``scene`` had run when the checkpoint was taken."""
        return int(self.cell.stage)


def checkpoint_name(stage: int) -> str:
    """File name of the checkpoint taken after (1-based) stage ``stage``."""
    return f"checkpoint_stage{stage}.npz"


def model_digest(model, scene_dict: dict) -> str:
    """SHA-256 of what makes a model: the scene's model tables, the material class, the mesh."""
    h = hashlib.sha256()
    tables = {t: scene_dict.get(t) for t in MODEL_TABLES}
    mat = type(model.material)
    h.update(json.dumps([tables, f"{mat.__module__}.{mat.__qualname__}", model.section,
                         float(model.R0), int(model.system.n_dofs)], sort_keys=True).encode())
    h.update(np.ascontiguousarray(model.mesh.nodes, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(model.mesh.cells, dtype=np.int64).tobytes())
    return h.hexdigest()


def _content_digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for key in sorted(k for k in arrays if k != "digest"):
        a = np.ascontiguousarray(arrays[key])
        h.update(f"{key}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def save_checkpoint(path: str | os.PathLike, driver, scene_dict: dict, *, digest: str = "",
                    stage_state: dict | None = None, run_state: dict | None = None) -> Path:
    """Write the Driver's committed state to ``path`` atomically (module docstring).

    ``digest``: the :func:`model_digest` of the driver's model (computed when not given);
    ``stage_state``: the stepper's state when taken inside a stage; ``run_state``: the run's own
    state, for ``run --resume``."""
    snap = driver.snapshot()
    c = snap.cell
    if snap.f_int is None:
        raise CheckpointError("nothing to checkpoint: no increment has converged yet")
    arrays = {
        "format": np.array(FORMAT),
        "model_digest": np.array(digest or model_digest(driver.model, scene_dict)),
        "u": np.asarray(c.u),
        "f_int": np.asarray(snap.f_int),
        "step": np.array(int(c.step)),
        "stage": np.array(int(c.stage)),
        "iterations": np.array(int(snap.iterations)),
        "scene": np.array(json.dumps(scene_dict)),
        "counters": np.array(json.dumps(snap.counters)),
    }
    if stage_state is not None:
        arrays["stage_state"] = np.array(json.dumps(stage_state))
    if run_state is not None:
        arrays["run_state"] = np.array(json.dumps(run_state))
    if snap.tangent is not None:
        # The next increment's predictor: without it a restart would not repeat the run exactly.
        arrays["tangent"] = np.asarray(snap.tangent)
    for group, values in zip(_GROUPS, (c.material, c.active, c.positions, snap.measures,
                                       c.friction), strict=True):
        for key, value in values.items():
            if "/" in key:
                raise CheckpointError(f"{group} key {key!r} contains '/'")
            arrays[f"{group}/{key}"] = np.asarray(value)
    arrays["digest"] = np.array(_content_digest(arrays))
    path = Path(path)
    with atomic_open(path, "wb") as fh:
        np.savez(fh, **arrays)  # a file object: numpy adds no second .npz suffix
    return path


def _read_arrays(path: Path) -> dict:
    """Every member of the .npz at ``path``; any damage is a CheckpointError, one line."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise CheckpointError(f"no such checkpoint: {path}") from None
    except AttributeError:  # np.load of a file that is no .npz archive (e.g. a bare .npy)
        raise CheckpointError(f"{path}: not a checkpoint (not an .npz archive)") from None
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, RuntimeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CheckpointError(f"{path}: not a readable checkpoint ({reason})") from None


def _json(files: dict, key: str, path: Path):
    try:
        return json.loads(str(files[key]))
    except (ValueError, TypeError) as exc:
        raise CheckpointError(f"{path}: checkpoint member {key!r} is not valid JSON "
                              f"({exc})") from None


def load_checkpoint(path: str | os.PathLike) -> Checkpoint:
    """Read and verify a checkpoint written by :func:`save_checkpoint` (module docstring)."""
    path = Path(path)
    files = _read_arrays(path)
    if "format" in files and files["format"].shape == () and int(files["format"]) != FORMAT:
        raise CheckpointError(f"{path}: checkpoint format {int(files['format'])}, "
                              f"this version reads {FORMAT}")
    missing = [k for k in _REQUIRED if k not in files]
    if missing:
        raise CheckpointError(f"{path}: not a checkpoint (missing {', '.join(missing)})")
    if str(files["digest"]) != _content_digest(files):
        raise CheckpointError(f"{path}: checkpoint damaged (its content does not match its "
                              "digest)")
    groups = {g: {} for g in _GROUPS}
    for key, value in files.items():
        group, _, name = key.partition("/")
        if name and group in groups:
            groups[group][name] = value
    cell = CellState(
        u=files["u"].astype(np.float64),
        material={k: v.copy() for k, v in groups["material"].items()},
        active={k: v.astype(np.int64) for k, v in groups["active"].items()},
        positions={k: float(v) if v.ndim == 0 else v.astype(np.float64)  # a lattice wall: L
                   for k, v in groups["positions"].items()},
        step=int(files["step"]),
        stage=int(files["stage"]),
        friction={k: v.copy() for k, v in groups["friction"].items()},
    )
    measures = {k: (v.item() if v.ndim == 0 else v) for k, v in groups["measures"].items()}
    return Checkpoint(cell, files["f_int"].astype(np.float64), measures,
                      int(files.get("iterations", 0)), _json(files, "scene", path), path,
                      files.get("tangent"), str(files["model_digest"]),
                      _json(files, "counters", path),
                      _json(files, "stage_state", path) if "stage_state" in files else None,
                      _json(files, "run_state", path) if "run_state" in files else None)


def verify_model(checkpoint: Checkpoint, model, scene_dict: dict) -> None:
    """Refuse a checkpoint made with another model (module docstring)."""
    if checkpoint.model_digest != model_digest(model, scene_dict):
        raise CheckpointError(f"{checkpoint.path}: checkpoint of another model (its model "
                              "digest differs from this scene's: mesh, material, geometry or "
                              "kinematics changed)")
    mine, theirs = _wall_shapes(scene_dict), _wall_shapes(checkpoint.scene)
    changed = [w for w in sorted(model.walls) if w in checkpoint.cell.positions
               and mine.get(w, PLANE) != theirs.get(w, PLANE)]
    if changed:
        w = changed[0]
        raise CheckpointError(f"{checkpoint.path}: [walls.{w}] differs from the checkpoint's "
                              f"({mine.get(w, PLANE)} against {theirs.get(w, PLANE)}): a wall "
                              "keeps its shape through a run")


PLANE = {"shape": "plane"}  # a wall given as true is the unit cell's plane


def _wall_shapes(scene_dict: dict) -> dict[str, dict]:
    """label -> its [walls.<label>] table, for the walls a scene gives a shape."""
    walls = scene_dict.get("walls") or {}
    return {w: v for w, v in walls.items() if isinstance(v, dict)}


def restore(driver, checkpoint: Checkpoint, counters: bool = False) -> None:
    """Put the Driver in the state the checkpoint was taken in, for the walls its model has
    (through ``Driver.restore``); ``counters``: the run's totals too (a restart).

    The model must be the one the checkpoint was made with (same mesh, hence the same number of
    dofs) except that it may lack a wall of the checkpoint, provided that wall carried no load
    (a precompact unloaded to zero stress and then probed along Sr = 0 or Sz = 0). A wall the
    checkpoint does not know cannot be added.
    """
    model, ck = driver.model, checkpoint
    if ck.cell.u.shape != (model.system.n_dofs,):
        raise CheckpointError(f"checkpoint has {ck.cell.u.size} dofs, the model "
                              f"{model.system.n_dofs}: not the same mesh")
    new = sorted(set(model.walls) - set(ck.cell.positions))
    if new:
        raise CheckpointError(f"the model has walls {new} that the checkpoint does not have")
    for label in set(ck.cell.positions) - set(model.walls):
        nodes = ck.cell.active.get(label, np.zeros(0, np.int64))
        comp = 0 if WALL_NORMALS[label] == "r" else 1
        load = float(-ck.f_int[2 * nodes + comp].sum())
        if abs(load) > 1e-2 * model.force_floor:
            raise CheckpointError(f"the {label} wall carries a load {load:.3g} at the checkpoint; "
                                  "it can be left out only once unloaded")
    cell = replace(ck.cell, active={k: v for k, v in ck.cell.active.items() if k in model.walls},
                   positions={k: v for k, v in ck.cell.positions.items() if k in model.walls},
                   friction={k: v for k, v in ck.cell.friction.items()
                             if k.rpartition(".")[0] in model.walls})
    driver.restore(Snapshot(cell, ck.f_int, ck.measures, ck.iterations, ck.tangent,
                            ck.counters if counters else {}))


class CheckpointWriter:
    """Writes ``checkpoint_stage<n>.npz`` into ``directory`` after each stage (not an
    increment observer: the runner calls :meth:`stage_done`). ``run_state`` (a callable) gives
    the run's own state to store with it."""

    def __init__(self, directory: str | os.PathLike, scene_dict: dict, digest: str = "",
                 run_state=None):
        self.directory = Path(directory)
        self.scene_dict = scene_dict
        self.digest = digest
        self.run_state = run_state
        self.written: list[Path] = []

    def stage_done(self, driver) -> Path:
        path = self.directory / checkpoint_name(int(driver.snapshot().cell.stage))
        state = self.run_state() if self.run_state is not None else None
        self.written.append(save_checkpoint(path, driver, self.scene_dict, digest=self.digest,
                                            run_state=state))
        return path


class RestartWriter:
    """Rewrites ``checkpoint.npz`` every ``every`` increments and every ``seconds`` of wall
    time (0 turns either off): after an increment inside a stage (:meth:`increment`, with the
    stepper's state) and at the end of a stage (:meth:`stage_done`)."""

    def __init__(self, directory, scene_dict: dict, digest: str, run_state, *, every: int = 0,
                 seconds: float = 0.0, start_step: int = 0):
        self.path = Path(directory) / RESTART_NAME
        self.scene_dict, self.digest, self.run_state = scene_dict, digest, run_state
        self.every, self.seconds = int(every), float(seconds)
        self.last_step = int(start_step)
        self.last_time = time.monotonic()
        self.written = 0

    @property
    def active(self) -> bool:
        return self.every > 0 or self.seconds > 0

    def due(self, driver) -> bool:
        step = int(driver.snapshot().cell.step)
        by_count = self.every > 0 and step - self.last_step >= self.every
        by_time = self.seconds > 0 and time.monotonic() - self.last_time >= self.seconds
        return by_count or by_time

    def increment(self, driver, stage_state: dict) -> None:
        if self.due(driver):
            self._write(driver, stage_state)

    def stage_done(self, driver) -> None:
        if self.due(driver):
            self._write(driver, None)

    def _write(self, driver, stage_state) -> None:
        save_checkpoint(self.path, driver, self.scene_dict, digest=self.digest,
                        stage_state=stage_state, run_state=self.run_state())
        self.last_step, self.last_time = int(driver.snapshot().cell.step), time.monotonic()
        self.written += 1
