"""Studies: many runs of one question, and what is read from their histories.

A study builds scene dicts, hands them to :func:`run_many` (local processes, a Dask cluster, or
serial), which runs each in its own folder ``out/runs/<name>/`` and reuses a finished run with
the identical scene; reports and figures then read the histories. The names below are the
public API (``dir(powdercompact.studies)``); each is imported on first use.

Stages, typed and checked at once
    :func:`stage` (any registered load path), :func:`uniaxial`, :func:`closed_die`,
    :func:`isostatic`, :func:`proportional`, :func:`radial`, :func:`unload`,
    :func:`with_stages` - :mod:`powdercompact.studies.loading`.
Many runs
    :class:`RunSpec` (one run: name, scene, parent), :func:`run_many`, :func:`load_history`,
    :class:`History` - :mod:`powdercompact.studies.runs`.
Parameter sweeps (``powdercompact sweep``)
    :func:`sweep`, :class:`Sweep`, :class:`SweepResult`, :func:`results_table`,
    :func:`plot_runs`, :func:`value_at`, :func:`parse_set` -
    :mod:`powdercompact.studies.sweeps`.
Yield surfaces (paper, section 4.4)
    :func:`probe_specs`, :func:`precompact_spec`, :func:`yield_surface`,
    :class:`YieldSurface` - :mod:`powdercompact.studies.probing`; the yield point of one
    history in :mod:`powdercompact.studies.yield_point`.
Isodensity curves (section 4.3.2)
    :func:`path_specs` and the loci in :mod:`powdercompact.studies.isodensity`.
The paper's own runs, figures and report live apart, in :mod:`powdercompact.paper`, built on
this API.

Example: the uniaxial response for three yield strains, pz against the wall approach::

    from powdercompact.studies import sweep
    result = sweep("examples/scenes/uniaxial.toml", {"material.E": [100, 1000, 5000]},
                   out="out/E_sweep", at={"Ez": [-0.1, -0.2]},
                   plots=[("pz_sy", "delta_z_R0")])
    print(result.table["pz_sy@Ez=-0.1"])
"""

from __future__ import annotations

import importlib

# Name -> the module defining it. A function never shares its module's name here: importing
# a submodule sets the package attribute of that name to the module.
_EXPORTS = {
    "RunSpec": "runs", "run_many": "runs", "load_history": "runs", "History": "runs",
    "sweep": "sweeps", "Sweep": "sweeps", "SweepResult": "sweeps", "SweepRun": "sweeps",
    "results_table": "sweeps", "plot_runs": "sweeps", "value_at": "sweeps",
    "parse_set": "sweeps",
    "probe_specs": "probing", "precompact_spec": "probing", "yield_surface": "probing",
    "YieldSurface": "probing", "path_specs": "isodensity",
    "stage": "loading", "uniaxial": "loading", "closed_die": "loading", "isostatic": "loading",
    "proportional": "loading", "radial": "loading", "unload": "loading",
    "with_stages": "loading",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    """Import the module that defines ``name`` on first use (the solver is not loaded by
    ``import powdercompact.studies``)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'powdercompact.studies' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"powdercompact.studies.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
