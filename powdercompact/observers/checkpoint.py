"""Checkpoints: the converged cell after a stage, in one .npz file, and restoring a Driver.

A checkpoint holds everything the next stage reads from a Driver: the displacement ``u``, the
material state, the active contact sets, the wall positions, the step and stage counters
(:class:`~powdercompact.driver.CellState`), plus the internal forces and unit-cell measures of
the last converged increment (an unload stage starts from its wall loads, a strain-driven stage
from its Er, Ez) and the scene it was made by (``Scene.to_dict()``, as JSON). Arrays are stored
bit for bit, so a run restarted from a checkpoint repeats the run that went straight through.

Files are written atomically (a killed run leaves the previous checkpoint or none) and read
without pickle.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from powdercompact.driver import CellState, Increment
from powdercompact.errors import PowderCompactError
from powdercompact.io.atomic import atomic_path
from powdercompact.model import WALL_NORMALS

FORMAT = 1
_GROUPS = ("material", "active", "positions", "measures")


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

    @property
    def stages_done(self) -> int:
        """How many stages of ``scene`` had run when the checkpoint was taken."""
        return int(self.cell.stage)


def checkpoint_name(stage: int) -> str:
    """File name of the checkpoint taken after (1-based) stage ``stage``."""
    return f"checkpoint_stage{stage}.npz"


def save_checkpoint(path: str | os.PathLike, driver, scene_dict: dict) -> Path:
    """Write the Driver's committed state (after a stage) to ``path`` atomically."""
    c, last = driver.cell, driver.last
    if last is None:
        raise CheckpointError("nothing to checkpoint: no increment has converged yet")
    arrays = {
        "format": np.array(FORMAT),
        "u": np.asarray(c.u),
        "f_int": np.asarray(last.f_int),
        "step": np.array(int(c.step)),
        "stage": np.array(int(c.stage)),
        "iterations": np.array(int(last.iterations)),
        "scene": np.array(json.dumps(scene_dict)),
    }
    if driver.predictor is not None:
        # The next increment's predictor: without it a restart would not repeat the run exactly.
        arrays["tangent"] = np.asarray(driver.predictor[1].data)
    for group, values in zip(_GROUPS, (c.material, c.active, c.positions, last.measures),
                             strict=True):
        for key, value in values.items():
            if "/" in key:
                raise CheckpointError(f"{group} key {key!r} contains '/'")
            arrays[f"{group}/{key}"] = np.asarray(value)
    path = Path(path)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)  # a file object: numpy adds no second .npz suffix
    return path


def load_checkpoint(path: str | os.PathLike) -> Checkpoint:
    """Read a checkpoint written by :func:`save_checkpoint`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            files = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise CheckpointError(f"no such checkpoint: {path}") from None
    except (OSError, ValueError) as exc:
        raise CheckpointError(f"{path}: not a checkpoint ({exc})") from None
    missing = [k for k in ("format", "u", "f_int", "step", "stage", "scene") if k not in files]
    if missing:
        raise CheckpointError(f"{path}: not a checkpoint (missing {', '.join(missing)})")
    if int(files["format"]) != FORMAT:
        raise CheckpointError(f"{path}: checkpoint format {int(files['format'])}, "
                              f"this version reads {FORMAT}")
    groups = {g: {} for g in _GROUPS}
    for key, value in files.items():
        group, _, name = key.partition("/")
        if name and group in groups:
            groups[group][name] = value
    cell = CellState(
        u=files["u"].astype(np.float64),
        material={k: v.copy() for k, v in groups["material"].items()},
        active={k: v.astype(np.int64) for k, v in groups["active"].items()},
        positions={k: float(v) for k, v in groups["positions"].items()},
        step=int(files["step"]),
        stage=int(files["stage"]),
    )
    measures = {k: (v.item() if v.ndim == 0 else v) for k, v in groups["measures"].items()}
    return Checkpoint(cell, files["f_int"].astype(np.float64), measures,
                      int(files.get("iterations", 0)), json.loads(str(files["scene"])), path,
                      files.get("tangent"))


def restore(driver, checkpoint: Checkpoint) -> None:
    """Put the Driver in the state the checkpoint was taken in, for the walls its model has.

    The model must be the one the checkpoint was made with (same mesh, hence the same number of
    dofs) except that it may lack a wall of the checkpoint, provided that wall carried no load
    (a precompact unloaded to zero stress and then probed along Sr = 0 or Sz = 0). A wall the
    checkpoint does not know cannot be added. ``driver.last`` becomes an Increment with the
    stored measures and internal forces (``response`` is None: no element response is stored).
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
    cell = ck.cell.copy()
    cell.active = {k: v for k, v in cell.active.items() if k in model.walls}
    cell.positions = {k: v for k, v in cell.positions.items() if k in model.walls}
    for label, wall in model.walls.items():
        wall.position = cell.positions[label]
    driver.cell = cell
    driver.last = Increment(model, cell, dict(ck.measures), None, ck.f_int.copy(),
                            ck.iterations, [])
    pattern = model.system.pattern
    if ck.tangent is not None and ck.tangent.shape == pattern.indices.shape:
        K = sp.csr_matrix((ck.tangent, pattern.indices, pattern.indptr), shape=pattern.shape)
        driver.predictor = (ck.f_int.copy(), K)


class CheckpointWriter:
    """Writes ``checkpoint_stage<n>.npz`` into ``directory`` after each stage (not an
    increment observer: the runner calls :meth:`stage_done`)."""

    def __init__(self, directory: str | os.PathLike, scene_dict: dict):
        self.directory = Path(directory)
        self.scene_dict = scene_dict
        self.written: list[Path] = []

    def stage_done(self, driver) -> Path:
        path = self.directory / checkpoint_name(int(driver.cell.stage))
        self.written.append(save_checkpoint(path, driver, self.scene_dict))
        return path
