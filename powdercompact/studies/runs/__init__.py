"""Many independent runs: local processes by default, a Dask cluster when given one.

Yield probes, isodensity paths and convergence studies are sets of independent runs
(docs/architecture.md). :func:`run_many` runs a list of :class:`RunSpec` and returns their
histories:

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

from powdercompact.runner import History
from powdercompact.studies.runs.engines import _Dask, _engine, _Processes, _Serial
from powdercompact.studies.runs.scenes import (
    _STRAIN_KEYS,
    _with_checkpoints,
    resolve_relative,
    validated,
)
from powdercompact.studies.runs.schedule import _failed, _order, log, run_many
from powdercompact.studies.runs.spec import RunSpec
from powdercompact.studies.runs.storage import (
    RUNS,
    SPEC_FILE,
    _clear,
    _completed,
    _write_spec,
    last_checkpoint,
    load_history,
    run_dir,
)
from powdercompact.studies.runs.task import execute

__all__ = [
    "RUNS", "SPEC_FILE", "_STRAIN_KEYS", "History", "RunSpec", "_Dask",
    "_Processes", "_Serial", "_clear", "_completed", "_engine", "_failed", "_order",
    "_with_checkpoints", "_write_spec", "execute", "last_checkpoint", "load_history", "log",
    "resolve_relative", "run_dir", "run_many", "validated",
]
