"""Many independent runs: local processes by default, a Dask cluster when given one.

Yield probes, isodensity paths and convergence studies are sets of independent runs (DESIGN,
"Scale"). :func:`run_many` runs a list of :class:`RunSpec` and returns their histories:

- every run writes ``out_dir/runs/<name>/`` (history.csv, run.json, checkpoints, as
  :func:`powdercompact.runner.run_scene` writes them) plus ``spec.json`` (the spec as given);
- runs without a parent go at once; a run with ``resume_from`` starts from its parent's last
  checkpoint as soon as the parent has completed (the parent's scene is made to write
  checkpoints if it did not ask for them);
- the engine is :class:`concurrent.futures.ProcessPoolExecutor` (``scheduler=None``), a Dask
  cluster (``scheduler="tcp://HOST:PORT"``, a ``distributed.Client`` or a ``LocalCluster``),
  or this process (``scheduler="serial"``: for debugging); every engine calls the same task
  function, :func:`execute`, so the numbers do not depend on where a run ran. A Dask cluster
  must see ``out_dir`` (a shared file system) and have powdercompact installed;
- ``reuse=True`` skips a run whose run.json says "completed" for the identical scene (and, for
  a resumed run, the same parent checkpoint, which must not have been re-made in this call);
  its History is read back from disk (:func:`load_history`);
- a failed run (a :class:`~powdercompact.errors.SolverFailure` or any other error) does not stop
  the others: its History holds the rows converged before the failure, ``status`` "failed" and
  the message in ``info["message"]``; the runs that resume from it are not run (status
  "failed", ``info["skipped"]`` True).

Relative probe targets: a :class:`RunSpec` with ``relative=True`` gives the ``to_Ez`` /
``to_Er`` target of its first stage as an offset from the state it resumes from (a probe of
strain 0.01 from a precompact whose end strains are known only once it has run). The target is
resolved when the parent has finished: a ``radial`` or ``uniaxial`` stage gets the absolute
``to_Er`` / ``to_Ez``; a proportional stage (``proportional``, ``isostatic``, ``closed_die``)
gets the ``to_density`` that the same path length reaches, density = (2/3) exp(-(2 Er + Ez)),
because the scene validator checks an absolute strain target as if the stage started from the
undeformed cell and could refuse a reachable one. run.json holds the resolved scene.
"""

from __future__ import annotations

import concurrent.futures as cf
import copy
import json
import logging
import math
import multiprocessing
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from powdercompact.io.atomic import atomic_open
from powdercompact.io.history import read_history
from powdercompact.runner import History

log = logging.getLogger("powdercompact.studies")

RUNS = "runs"
SPEC_FILE = "spec.json"
_STRAIN_KEYS = ("to_Ez", "to_Er")
_PROPORTIONAL_PSI = {"isostatic": 1.25, "closed_die": 1.5}


@dataclass(frozen=True)
class RunSpec:
    """One run of a study.

    ``name``: its folder, ``out_dir/runs/<name>``; ``scene``: a scene dict (validated with
    :meth:`Scene.model_validate`); ``resume_from``: the name of another spec (or of a completed
    run already under ``out_dir/runs``) whose last checkpoint this run continues from;
    ``relative``: the first stage's ``to_Ez`` / ``to_Er`` is an offset from the parent's end
    state (module docstring).
    """

    name: str
    scene: dict
    resume_from: str | None = None
    relative: bool = False

    def __post_init__(self):
        if not self.name or "/" in self.name or self.name in (".", ".."):
            raise ValueError(f"run name {self.name!r}: must be a plain, non-empty folder name")
        if self.relative and self.resume_from is None:
            raise ValueError(f"run {self.name!r}: relative targets need resume_from")


# -- files -------------------------------------------------------------------------------------

def run_dir(out_dir, name: str) -> Path:
    """Where run ``name`` of a study in ``out_dir`` writes."""
    return Path(out_dir) / RUNS / name


def load_history(directory) -> History:
    """The History of a run from its folder (history.csv, or the .part of a failed run, and
    run.json); ``stages`` is rebuilt from run.json's per-stage increment counts."""
    from powdercompact.io.runinfo import read_run_json

    directory = Path(directory)
    info = read_run_json(directory / "run.json")
    path = directory / "history.csv"
    if not path.exists():
        path = directory / "history.csv.part"
    columns = (read_history(path) if path.exists()
               else {c: np.zeros(0) for c in info.get("history_columns", [])})
    n = len(next(iter(columns.values()))) if columns else 0
    stages = np.concatenate([np.full(int(s.get("increments", 0)), int(s["stage"]), np.int64)
                             for s in info.get("stages", [])] or [np.zeros(0, np.int64)])
    if len(stages) != n:  # a run killed mid-stage: its rows after the last summary
        last = int(stages[-1]) + 1 if len(stages) else 1
        stages = np.concatenate([stages[:n], np.full(max(n - len(stages), 0), last, np.int64)])
    return History(columns, stages, info, directory)


def last_checkpoint(directory) -> Path:
    """The checkpoint a completed run wrote after its last stage."""
    from powdercompact.io.runinfo import read_run_json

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
    for pattern in ("checkpoint_stage*.npz", "history.csv", "history.csv.part", "run.json",
                    SPEC_FILE):
        for p in directory.glob(pattern):
            p.unlink()


# -- scenes ------------------------------------------------------------------------------------

def validated(scene: dict) -> dict:
    """The scene with every default filled in (what run.json stores)."""
    from powdercompact.scene import Scene

    return Scene.model_validate(scene).to_dict()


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
    kind = stage["kind"]
    psi_pi = stage.get("psi_pi", _PROPORTIONAL_PSI.get(kind))
    if psi_pi is None:  # radial, uniaxial: one driven wall, the strain target is exact
        stage[key] = (Er0 if key == "to_Er" else Ez0) + delta
        return scene
    c, s = math.cos(psi_pi * math.pi), math.sin(psi_pi * math.pi)
    length = delta / (c if key == "to_Er" else s)
    del stage[key]
    stage["to_density"] = (2.0 / 3.0) * math.exp(-(2 * Er0 + Ez0) - (2 * c + s) * length)
    return scene


def _with_checkpoints(scene: dict) -> dict:
    out = scene.get("output", {})
    if out.get("checkpoint"):
        return scene
    scene = copy.deepcopy(scene)
    scene.setdefault("output", {})["checkpoint"] = True
    return scene


# -- the task ----------------------------------------------------------------------------------

def execute(name: str, scene: dict, directory: str, checkpoint: str | None = None) -> History:
    """Run one scene into ``directory`` (from ``checkpoint`` if given); never raises for a
    failed run: the History then says "failed" and holds the rows converged before it.

    This is the one task function every engine runs (local processes, Dask workers, serial).
    """
    from powdercompact.runner import resume, run_scene
    from powdercompact.scene import Scene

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


# -- engines -----------------------------------------------------------------------------------

class _Serial:
    """Runs each task when it is submitted, in this process."""

    def submit(self, fn, *args):
        f = cf.Future()
        try:
            f.set_result(fn(*args))
        except BaseException as exc:  # noqa: B036 - handed to the caller through the future
            f.set_exception(exc)
        return f

    def wait(self, futures):
        return set(futures)

    def close(self):
        pass


class _Processes:
    def __init__(self, max_workers):
        # The platform's default start method (fork on Linux before Python 3.14, where a
        # script needs no ``if __name__ == "__main__":`` guard; spawn/forkserver elsewhere,
        # where it does). POWDERCOMPACT_MP_START (fork, forkserver, spawn) overrides it.
        method = os.environ.get("POWDERCOMPACT_MP_START") or None
        self.pool = cf.ProcessPoolExecutor(max_workers=max_workers,
                                           mp_context=multiprocessing.get_context(method))

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def wait(self, futures):
        done, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
        return done

    def close(self):
        self.pool.shutdown(wait=True, cancel_futures=True)


class _Dask:
    def __init__(self, scheduler):
        from distributed import Client

        if isinstance(scheduler, Client):
            self.client, self.own = scheduler, False
        else:  # an address or a cluster object (LocalCluster, ...)
            self.client, self.own = Client(scheduler), True

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def wait(self, futures):
        from distributed import wait

        done, _ = wait(list(futures), return_when="FIRST_COMPLETED")
        return set(done)

    def close(self):
        if self.own:
            self.client.close()


def _engine(scheduler, max_workers, n_runs):
    if scheduler == "serial":
        return _Serial()
    if scheduler is None:
        workers = max_workers or os.cpu_count() or 1
        return _Processes(max(1, min(workers, n_runs)))
    return _Dask(scheduler)


# -- run_many ----------------------------------------------------------------------------------

def _order(specs, out_dir) -> dict[str, RunSpec]:
    by_name: dict[str, RunSpec] = {}
    for s in specs:
        if not isinstance(s, RunSpec):
            raise TypeError(f"run_many takes RunSpec objects (got {type(s).__name__})")
        if s.name in by_name:
            raise ValueError(f"two runs named {s.name!r}")
        by_name[s.name] = s
    for s in by_name.values():
        parent, seen = s.resume_from, {s.name}
        while parent is not None:
            if parent in seen:
                raise ValueError(f"runs {sorted(seen)}: resume_from makes a cycle")
            if parent not in by_name:
                if not (run_dir(out_dir, parent) / "run.json").exists():
                    raise ValueError(f"run {s.name!r}: resume_from {parent!r} is neither a "
                                     f"spec nor a run under {Path(out_dir) / RUNS}")
                break
            seen.add(parent)
            parent = by_name[parent].resume_from
    return by_name


def _completed(directory: Path, scene: dict, checkpoint: str | None) -> bool:
    from powdercompact.io.runinfo import read_run_json

    try:
        info = read_run_json(directory / "run.json")
    except (OSError, ValueError):
        return False
    if info.get("status") != "completed" or info.get("scene") != scene:
        return False
    if checkpoint is not None and info.get("resumed_from") != str(checkpoint):
        return False
    return (directory / "history.csv").exists() or not scene.get("output", {}).get("history",
                                                                                   True)


def _write_spec(directory: Path, spec: RunSpec, scene: dict, checkpoint) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    with atomic_open(directory / SPEC_FILE, "w", encoding="utf-8") as fh:
        json.dump({"name": spec.name, "scene": spec.scene, "resume_from": spec.resume_from,
                   "relative": spec.relative, "scene_as_run": scene,
                   "checkpoint": None if checkpoint is None else str(checkpoint)},
                  fh, indent=2)
        fh.write("\n")


def _failed(name, directory, message, **extra) -> History:
    return History({}, np.zeros(0, np.int64),
                   {"status": "failed", "message": message, "name": name, **extra}, directory)


def run_many(specs, out_dir, *, scheduler=None, reuse=True, progress=True,
             max_workers=None) -> dict[str, History]:
    """Run every spec (module docstring); returns {name: History} in the order of ``specs``.

    ``scheduler``: None (local processes, ``max_workers`` of them, default os.cpu_count()),
    "serial" (this process), a Dask scheduler address "tcp://HOST:PORT", a
    ``distributed.Client`` or a cluster object such as ``LocalCluster``.
    """
    out_dir = Path(out_dir).absolute()  # workers (and reuse checks) see the same paths
    by_name = _order(list(specs), out_dir)
    parents = {s.resume_from for s in by_name.values() if s.resume_from is not None}
    results: dict[str, History] = {}
    fresh: set[str] = set()  # runs made in this call (their children cannot be reused)
    waiting = dict(by_name)
    running: dict[object, str] = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(by_name), desc="runs", unit="run", file=sys.stderr,
                   dynamic_ncols=True)
    engine = None

    def finish(name, h, reused=False):
        results[name] = h
        if h.status == "completed":
            log.info("run %s: %s (%d increments, %.1f s)", name,
                     "reused" if reused else "completed", len(h), h.info.get("wall_time_s", 0))
        else:
            log.warning("run %s failed: %s", name, h.info.get("message", "?"))
        if bar is not None:
            bar.set_postfix_str(f"{name}: {'reused' if reused else h.status}", refresh=False)
            bar.update(1)

    def ready(spec):
        p = spec.resume_from
        return p is None or p in results or p not in by_name

    def start(spec):
        nonlocal engine
        directory = run_dir(out_dir, spec.name)
        scene, checkpoint = spec.scene, None
        if spec.name in parents:
            scene = _with_checkpoints(scene)
        if spec.resume_from is not None:
            p = spec.resume_from
            parent = results.get(p)
            if parent is None:  # a run on disk, not in this call
                parent = load_history(run_dir(out_dir, p))
            if parent.status != "completed":
                finish(spec.name, _failed(spec.name, directory, f"parent run {p!r} did not "
                                          f"complete ({parent.info.get('message', '')})",
                                          skipped=True))
                return
            try:
                checkpoint = last_checkpoint(run_dir(out_dir, p))
                if spec.relative:
                    from powdercompact.observers.checkpoint import load_checkpoint

                    scene = resolve_relative(scene, load_checkpoint(checkpoint).measures)
            except Exception as exc:
                finish(spec.name, _failed(spec.name, directory, f"{type(exc).__name__}: {exc}"))
                return
        try:
            scene = validated(scene)
        except Exception as exc:  # a SceneError: this run cannot start, the others can
            finish(spec.name, _failed(spec.name, directory, str(exc)))
            return
        fresh_parent = spec.resume_from in fresh
        if reuse and not fresh_parent and _completed(directory, scene, checkpoint):
            h = load_history(directory)
            h.info = {**h.info, "name": spec.name, "reused": True}
            finish(spec.name, h, reused=True)
            return
        _clear(directory)
        _write_spec(directory, spec, scene, checkpoint)
        fresh.add(spec.name)
        if engine is None:
            engine = _engine(scheduler, max_workers, len(by_name))
        fut = engine.submit(execute, spec.name, scene, str(directory),
                            None if checkpoint is None else str(checkpoint))
        running[fut] = spec.name

    try:
        while waiting or running:
            progressed = True
            while progressed:  # start all that can start (reused runs free their children)
                progressed = False
                for name in [n for n, s in waiting.items() if ready(s)]:
                    start(waiting.pop(name))
                    progressed = True
            if not running:
                if waiting:  # cannot happen after _order's checks
                    raise RuntimeError(f"runs {sorted(waiting)} wait for nothing")
                break
            for fut in engine.wait(list(running)):
                name = running.pop(fut)
                try:
                    h = fut.result()
                except Exception as exc:  # the task itself died (a killed worker)
                    h = _failed(name, run_dir(out_dir, name), f"{type(exc).__name__}: {exc}")
                finish(name, h)
    finally:
        if engine is not None:
            engine.close()
        if bar is not None:
            bar.close()
    return {name: results[name] for name in by_name}
