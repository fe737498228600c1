"""Run a validated scene: build the model and its stages, drive them, write what was asked for.

``run_scene(scene, out_dir)`` is the whole of ``powdercompact run``: it builds the unit-cell
model (:func:`build_model`), the load stages (:func:`build_stages`) and the solver options
(:func:`solver_options`), runs every stage with the observers the scene asks for and returns a
:class:`History`. With ``out_dir`` it writes there

- ``history.csv``: one row per converged increment (columns: see
  :mod:`powdercompact.observers.history`); streamed to ``history.csv.part``, renamed only when
  the run completes;
- ``run.json``: status ("running" while it runs, then "completed", "failed" or "interrupted"),
  the scene as run, versions, wall time, increments, Newton iterations, cut-backs, and one
  summary per stage; a failed run adds the error message;
- ``vtk/``: .vtu frames and .pvd series when ``[output]`` asks for them;
- ``checkpoint_stage<n>.npz`` after each stage when ``output.checkpoint`` is true.

Without ``out_dir`` nothing at all is written. :func:`resume` continues from a checkpoint with
the scene's remaining stages (or with new ones): restarting from the checkpoint gives the same
history as running straight through.

A :class:`~powdercompact.errors.SolverFailure` (or any other error) ends the run: the history
rows converged so far stay in ``history.csv.part``, run.json says "failed" with the message,
the exception is re-raised with the partial History attached as ``exc.history``.
"""

from __future__ import annotations

import inspect
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from powdercompact.errors import PowderCompactError
from powdercompact.observers.checkpoint import (
    Checkpoint,
    CheckpointError,
    CheckpointWriter,
    load_checkpoint,
    restore,
)
from powdercompact.observers.history import HistoryObserver, history_columns
from powdercompact.observers.progress import Progress

log = logging.getLogger("powdercompact.run")

SURFACE_SETS = ("axis", "symmetry", "surface")
MODEL_TABLES = ("geometry", "mesh", "material", "kinematics")


class ModelBuildError(PowderCompactError, ValueError):
    """A scene that validates but cannot be made into a model (a mesh file that does not fit)."""


@dataclass
class History:
    """What a run produced: ``columns`` (history.csv's columns as arrays) and ``info`` (run.json's
    status, wall time, counts and stage summaries). ``stages`` is the 1-based stage number of each
    row; ``out_dir`` is where the files went (None: nothing was written)."""

    columns: dict[str, np.ndarray]
    stages: np.ndarray
    info: dict = field(default_factory=dict)
    out_dir: Path | None = None

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def __len__(self) -> int:
        return len(self.stages)

    @property
    def status(self) -> str:
        return self.info.get("status", "")

    def stage(self, number: int) -> dict[str, np.ndarray]:
        """The rows of (1-based) stage ``number``."""
        mask = self.stages == number
        return {k: v[mask] for k, v in self.columns.items()}


# -- model -------------------------------------------------------------------------------------

def build_mesh(scene):
    """The mesh the scene describes, with ordered node sets "axis", "symmetry", "surface"."""
    from powdercompact.mesh import QuarterDisk

    g, m = scene.geometry, scene.mesh
    if g.kind in ("sphere", "cylinder"):
        return QuarterDisk(g.radius, m.level, m.element, m.grading)
    if g.kind == "rectangle":
        return _rectangle_mesh(g, m)
    return _file_mesh(g.file, m.element)


def _with_surface(nodes, cells, element, node_sets, surface, source):
    """A MeshFile renumbered so that the surface nodes come last, in the order given.

    The model reads the surface as a sorted node set and takes its order as the order along the
    surface (from the equator to the pole), as the built-in quarter disk numbers it.
    """
    from powdercompact.mesh import MeshFile

    surface = np.asarray(surface, dtype=np.int64)
    rest = np.setdiff1d(np.arange(len(nodes)), surface)
    order = np.concatenate([rest, surface])
    new = np.empty_like(order)
    new[order] = np.arange(len(order))
    sets = {k: new[np.asarray(v, dtype=np.int64)] for k, v in node_sets.items()}
    sets["surface"] = new[surface]
    return MeshFile(np.asarray(nodes)[order], new[np.asarray(cells, dtype=np.int64)], element,
                    sets, source=source)


def _rectangle_mesh(g, m):
    """A rectangle [0, width] x [0, height]: axis = left, symmetry = bottom, and the surface
    the walls act on = the right side (bottom to top) then the top (right to left)."""
    from powdercompact.mesh import Rectangle

    if not (math.isclose(g.width, g.radius, rel_tol=1e-12)
            and math.isclose(g.height, g.radius, rel_tol=1e-12)):
        raise ModelBuildError(
            f"[geometry] rectangle {g.width:g} x {g.height:g}: the walls start at R0 = "
            f"{g.radius:g} and the load paths scale R0, so width and height must both equal "
            "radius for now")
    rect = Rectangle(g.width, g.height, m.nx, m.ny, m.element)
    X, sets = rect.nodes, rect.node_sets
    right = sets["right"][np.argsort(X[sets["right"], 1], kind="stable")]
    top = sets["top"][np.argsort(-X[sets["top"], 0], kind="stable")]
    surface = np.concatenate([right, top[~np.isin(top, right)]])
    node_sets = dict(sets, axis=sets["left"], symmetry=sets["bottom"])
    return _with_surface(X, rect.cells, rect.element, node_sets, surface, source="rectangle")


def _file_mesh(path, element):
    """A mesh file of the [mesh] element family with node sets axis, symmetry and surface."""
    from powdercompact.mesh import MeshError, read_mesh

    try:
        mesh = read_mesh(path, element=element)
    except MeshError as exc:
        raise ModelBuildError(f"[geometry] file: {exc}") from None
    missing = [s for s in SURFACE_SETS if s not in mesh.node_sets]
    if missing:
        raise ModelBuildError(f"[geometry] file: {path} lacks the node sets {', '.join(missing)} "
                              f"(has: {', '.join(sorted(mesh.node_sets)) or 'none'}); "
                              "a unit-cell mesh needs axis (r = 0), symmetry (z = 0), surface")
    surf = mesh.node_sets["surface"]
    x = mesh.nodes[surf]
    angle = np.arctan2(x[:, 1], x[:, 0])  # equator (0) to pole (pi/2)
    try:
        return _with_surface(mesh.nodes, mesh.cells, mesh.element,
                             {k: v for k, v in mesh.node_sets.items() if k != "surface"},
                             surf[np.argsort(angle, kind="stable")], source=str(path))
    except MeshError as exc:
        raise ModelBuildError(f"[geometry] file: {exc}") from None


def build_material(scene):
    """The registered material with the [material] parameters its constructor accepts."""
    from powdercompact.materials import MATERIALS

    spec = scene.material
    cls = MATERIALS.get(spec.model)
    params = inspect.signature(cls).parameters
    takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
    kwargs = {k: getattr(spec, k) for k in ("E", "nu", "sigma_y", "hardening")
              if takes_any or k in params}
    try:
        return cls(**kwargs)
    except TypeError as exc:
        raise ModelBuildError(f"[material] model {spec.model!r}: {exc}") from None


def build_model(scene):
    """The UnitCellModel of a scene: mesh, material, section, strain, pressure and walls."""
    from powdercompact.model import UnitCellModel

    return UnitCellModel(build_mesh(scene), build_material(scene), R0=scene.geometry.radius,
                         section=scene.geometry.section, strain=scene.kinematics.strain,
                         pressure=scene.mesh.pressure, walls=scene.walls())


def build_stage(stage):
    """(LoadPath, StopRule) of one [[load.stage]]; an unload stage gets an empty stop rule."""
    from powdercompact import loadpaths as lp

    paths = {"uniaxial": lp.Uniaxial, "closed_die": lp.ClosedDie, "isostatic": lp.Isostatic,
             "radial": lp.RadialCompression, "unload": lp.Unload}
    path = (lp.Proportional(stage.psi_pi * math.pi) if stage.kind == "proportional"
            else paths[stage.kind]())
    stop = stage.stop
    return path, (lp.stop_rule(**{stop[0]: stop[1]}) if stop else lp.StopRule())


def build_stages(scene):
    """[(LoadPath, StopRule)] for every stage of the scene, in order."""
    return [build_stage(s) for s in scene.stages]


def solver_options(scene, model):
    """(NewtonOptions, StepOptions) from [stepping]; the floors scale with E R0^2 and R0."""
    from powdercompact.solver.newton import NewtonOptions
    from powdercompact.solver.stepping import StepOptions

    st = scene.stepping
    newton = NewtonOptions(tol=st.tolerance, max_iterations=st.max_iterations,
                           force_floor=model.force_floor, length_floor=model.length_floor)
    stepping = StepOptions(initial=st.initial_increment, max=st.max_increment,
                           min=st.min_increment, growth=st.growth, cutback=st.cutback,
                           max_cutbacks=st.max_cutbacks)
    return newton, stepping


def wants_vtk(scene) -> bool:
    out = scene.output
    return out.vtk_every > 0 or bool(out.vtk_at_Ez) or bool(out.vtk_at_density)


# -- running -----------------------------------------------------------------------------------

def run_scene(scene, out_dir=None, progress=False) -> History:
    """Run every stage of ``scene``; write into ``out_dir`` (nothing when None)."""
    model = build_model(scene)
    numbered = list(enumerate(scene.stages, 1))
    return _run(scene, model, numbered, out_dir, progress, checkpoint=None)


def resume(scene, checkpoint, out_dir=None, progress=False) -> History:
    """Continue from a checkpoint (a path or a :class:`Checkpoint`).

    ``scene`` None: the checkpoint's own scene. If the scene's first stages are the stages the
    checkpoint had done, the remaining ones run; otherwise all of the scene's stages run as new
    stages from the checkpoint's state (a yield probe from a precompact). The model parts of the
    scene ([geometry], [mesh], [material], [kinematics]) must be those of the checkpoint; the
    scene may drop a wall that carries no load at the checkpoint. The History holds the new rows
    only; steps and stage numbers continue from the checkpoint's.
    """
    from powdercompact.scene import Scene

    ck = checkpoint if isinstance(checkpoint, Checkpoint) else load_checkpoint(checkpoint)
    if scene is None:
        scene = Scene.model_validate(ck.scene)
    here = scene.to_dict()
    differ = [t for t in MODEL_TABLES if here.get(t) != ck.scene.get(t)]
    if differ:
        raise CheckpointError(f"the scene's {', '.join(f'[{t}]' for t in differ)} differ from "
                              f"those the checkpoint {ck.path or ''} was made with")
    done = ck.stages_done
    stages = scene.stages
    same_start = (len(stages) >= done
                  and here["load"]["stage"][:done] == ck.scene["load"]["stage"][:done])
    todo = stages[done:] if same_start else stages
    numbered = list(enumerate(todo, done + 1))
    model = build_model(scene)
    return _run(scene, model, numbered, out_dir, progress, checkpoint=ck)


def _run(scene, model, numbered, out_dir, progress, checkpoint) -> History:
    from powdercompact.driver import Driver

    t0 = time.perf_counter()
    out = Path(out_dir) if out_dir is not None else None
    scene_dict = scene.to_dict()
    columns = history_columns(scene.walls(), scene.geometry.section)
    extra = {"history_columns": list(columns), "stages": []}
    if checkpoint is not None:
        extra["resumed_from"] = str(checkpoint.path) if checkpoint.path else "checkpoint"
    newton, stepping = solver_options(scene, model)
    reporter = Progress(enabled=progress)
    driver = Driver(model, newton=newton, stepping=stepping, progress=reporter.advance)
    if checkpoint is not None:
        restore(driver, checkpoint)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        _write_info(out, scene_dict, "running", t0, None, extra)
    history = HistoryObserver(
        columns, out / "history.csv" if out is not None and scene.output.history else None)
    vtk = None
    if out is not None and wants_vtk(scene):
        vtk = _vtk_observer(scene, out / "vtk", resume=checkpoint is not None)
    driver.observers.extend(o for o in (history, vtk, reporter) if o is not None)
    ckpt = (CheckpointWriter(out, scene_dict)
            if out is not None and scene.output.checkpoint else None)

    status, error = "failed", None
    try:
        for number, stage in numbered:
            path, stop = build_stage(stage)
            reporter.start_stage(number, numbered[-1][0], _label(stage), _span(driver, path, stop),
                                 driver)
            try:
                driver.run(path, stop)
            except BaseException:
                extra["stages"].append({"stage": number, "kind": stage.kind,
                                        **reporter.end_stage(driver, "failed")})
                raise
            extra["stages"].append({"stage": number, "kind": stage.kind,
                                    **reporter.end_stage(driver)})
            if ckpt is not None:
                extra["stages"][-1]["checkpoint"] = ckpt.stage_done(driver).name
        status = "completed"
    except KeyboardInterrupt as exc:
        status, error = "interrupted", exc
        raise
    except BaseException as exc:
        error = exc
        raise
    finally:
        reporter.close()
        if vtk is not None:
            vtk.close()
        history.close(success=status == "completed")
        if error is not None:
            extra["message"] = str(error) or type(error).__name__
        result = History(history.arrays(), np.array(history.stages, dtype=np.int64),
                         _info(status, t0, driver, len(history), extra), out)
        if out is not None:
            _write_info(out, scene_dict, status, t0, driver, extra, increments=len(history))
        if error is not None:
            try:
                error.history = result
            except AttributeError:  # an exception type with __slots__
                pass
    return result


def _vtk_observer(scene, directory, resume):
    from powdercompact.observers.vtk import VtkObserver

    o = scene.output
    kwargs = dict(every=o.vtk_every, at_Ez=tuple(o.vtk_at_Ez), at_density=tuple(o.vtk_at_density),
                  revolve=o.revolve, fields=tuple(o.fields))
    if resume and "resume" in inspect.signature(VtkObserver).parameters:
        kwargs["resume"] = True
    return VtkObserver(directory, **kwargs)


def _label(stage) -> str:
    what = f"proportional psi = {stage.psi_pi:g} pi" if stage.kind == "proportional" else stage.kind
    stop = stage.stop
    return what + (f" to {stop[0][3:]} = {stop[1]:g}" if stop else " to zero load")


def _span(driver, path, stop):
    """The control length of a strain-driven stage (None for an unload)."""
    if path.force_controlled:
        return None
    m = driver.last.measures if driver.last is not None else {"Er": 0.0, "Ez": 0.0}
    try:
        return float(abs(stop.t_end(path, (float(m["Er"]), float(m["Ez"])))))
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return None


def _info(status, t0, driver, increments, extra) -> dict:
    return {"status": status, "wall_time_s": time.perf_counter() - t0,
            "increments": int(increments),
            "iterations": int(driver.total_iterations) if driver else 0,
            "cutbacks": int(driver.cutbacks) if driver else 0, **extra}


def _write_info(out, scene_dict, status, t0, driver, extra, increments=0):
    from powdercompact.io.runinfo import write_run_json

    write_run_json(out / "run.json", scene_dict, status=status,
                   wall_time_s=time.perf_counter() - t0, increments=increments,
                   iterations=driver.total_iterations if driver else 0,
                   cutbacks=driver.cutbacks if driver else 0,
                   versions=_extra_versions(), extra=extra)


def _extra_versions() -> dict[str, str]:
    out = {}
    for name in ("meshio", "pydantic", "tqdm"):
        try:
            out[name] = __import__(name).__version__
        except (ImportError, AttributeError):
            pass
    return out
