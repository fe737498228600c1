"""The accuracy calibration made from a convergence study (read by
:mod:`powdercompact.calibration` for a scene's ``[accuracy] target``).

``powdercompact convergence SCENE --out DIR --calibrate FILE`` adds (or replaces) the entry of
the scene's load path in FILE: every run of the study with its discretisation, status, measured
error, the uncertainty of the extrapolated values it was measured against and its cost, plus
the ladder, the points the quantities were read at and the reference values.
"""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

import powdercompact
from powdercompact.calibration import KNOBS
from powdercompact.io.atomic import atomic_open
from powdercompact.studies.convergence import _finite


def path_kind(scene: dict) -> str:
    """The one compaction kind of a scene's stages (a calibration is per load path)."""
    kinds = list(dict.fromkeys(s["kind"] for s in scene["load"]["stage"] if s["kind"] != "unload"))
    if len(kinds) != 1:
        raise ValueError(f"a calibration is made from a single load path (got {kinds})")
    return kinds[0]


def column_errors(run: dict, reference: dict) -> dict:
    """{history column: largest (measured error + reference relative uncertainty)} over the
    quantities read from that column (``pz_sy@Ez=-0.1`` -> ``pz_sy``; ``pz_min``)."""
    out = {}
    for q, err in run.get("errors", {}).items():
        ref = reference.get(q) or {}
        unc = ref.get("relative_uncertainty")
        if err is None or unc is None:
            continue
        col = q.split("@")[0]
        out[col] = max(out.get(col, 0.0), float(err) + float(unc))
    return out


def calibration_entry(record: dict, description: str) -> dict:
    """The entry of one study (its convergence.json ``record``)."""
    cands = [{**{k: r[k] for k in KNOBS}, "status": r["status"], "role": r["role"],
              "series": r.get("series", r["pair"]),
              "error": r["error"], "error_uncertainty": r["error_uncertainty"],
              "column_errors": column_errors(r, record["reference"]),
              "wall_time_s": r["wall_time_s"], "factorisations": r["factorisations"],
              "cells": r["cells"], "peak_memory_mib": r["peak_memory_mib"]}
             for r in record["runs"]]
    stage = [s for s in record["scene"]["load"]["stage"] if s["kind"] != "unload"][-1]
    stop = {k: v for k, v in stage.items() if k.startswith("to_")}
    return {"ladder": description, "stop": stop, "points": record["points"],
            "reference": record["reference"], "undefined": record.get("undefined", {}),
            "candidates": cands,
            "made": datetime.now(UTC).isoformat(timespec="seconds"),
            "powdercompact": powdercompact.__version__}


def update_calibration(path, record: dict, description: str) -> Path:
    """Write the entry of ``record``'s load path into the calibration file ``path``."""

    path = Path(path)
    data = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
    data.setdefault("about", "Made by powdercompact convergence --calibrate (docs/accuracy.md)")
    data.setdefault("paths", {})[path_kind(record["scene"])] = calibration_entry(record,
                                                                               description)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(path, "w", encoding="utf-8") as fh:
        json.dump(_finite(data), fh, indent=1, allow_nan=False)
        fh.write("\n")
    return path
