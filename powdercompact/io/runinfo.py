"""run.json: what was run (the scene with every default filled in), with what, and how it went."""

from __future__ import annotations

import json
import math
import os
import platform
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy
import scipy

import powdercompact
from powdercompact.io.atomic import atomic_open

STANDARD_KEYS = ("status", "created", "wall_time_s", "increments", "iterations", "cutbacks",
                 "versions", "scene")


def library_versions() -> dict[str, str]:
    """Versions that decide the numbers: python, numpy, scipy, powdercompact."""


    return {
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "powdercompact": powdercompact.__version__,
        "platform": f"{sys.platform}-{platform.machine()}",
    }


def write_run_json(
    path: str | os.PathLike,
    scene_dict: dict[str, Any],
    *,
    status: str,
    wall_time_s: float,
    increments: int,
    iterations: int,
    cutbacks: int,
    versions: dict[str, str] | None = None,
    extra: dict[str, Any] | None = None,
) -> Path:
    """Write run.json atomically (a killed run leaves the previous file or none, never half).

    ``status`` is a word such as "success", "failed" or "interrupted"; ``versions`` adds to (or
    overrides) :func:`library_versions`; ``extra`` adds top-level keys, which must not clash
    with the standard ones. Non-finite floats are written as null (strict JSON).
    """
    if not isinstance(status, str) or not status:
        raise ValueError(f"status must be a non-empty string (got {status!r})")
    clash = sorted(set(extra or {}) & set(STANDARD_KEYS))
    if clash:
        raise ValueError(f"extra keys clash with run.json's own: {', '.join(clash)}")
    info = {
        "status": status,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "wall_time_s": float(wall_time_s),
        "increments": int(increments),
        "iterations": int(iterations),
        "cutbacks": int(cutbacks),
        "versions": {**library_versions(), **(versions or {})},
        "scene": scene_dict,
        **(extra or {}),
    }
    path = Path(path)
    with atomic_open(path, "w", encoding="utf-8") as fh:
        json.dump(_plain(info), fh, indent=2, allow_nan=False)
        fh.write("\n")
    return path


def read_run_json(path: str | os.PathLike) -> dict[str, Any]:
    """The contents of a run.json."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


def _plain(value: Any) -> Any:
    """JSON-ready copy: numpy scalars and arrays to Python, paths to str, nan/inf to None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):  # numpy scalar or array
        return _plain(value.tolist())
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
