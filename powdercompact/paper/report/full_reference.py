"""The full reproduction's numbers, stored in the package: what a quick run is compared with.

``powdercompact/data/paper_full_values.json`` holds, for every number the paper states, the
full run's text, value(s) and verdict, with the mode, mesh, version, wall time and command of
the run that wrote it. Every full ``powdercompact paper`` rewrites it (:func:`store_full_values`;
regenerate it with ``powdercompact paper --out out/paper``, ``make paper``); a quick run's report
puts each of its numbers beside the stored one (:func:`compare`) and says in its first lines
how far they are (:func:`largest_relative`, :func:`median_relative`).
"""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path

from powdercompact import __version__
from powdercompact.io.atomic import atomic_open

log = logging.getLogger("powdercompact.paper.report")

FULL_VALUES = Path(__file__).parents[2] / "data" / "paper_full_values.json"
FORMAT = 1
COMMAND = "powdercompact paper --out out/paper"  # the full run that writes the table


def full_values_table(rows, info: dict) -> dict:
    """The table a full run stores: its header (what ran) and one entry per row."""

    return {"format": FORMAT, "version": __version__, "mode": info.get("mode", "full"),
            "mesh_level": info.get("mesh_level"), "mesh": info.get("mesh"),
            "n_runs": len(info.get("runs", [])), "wall_time_s": info.get("wall_time_s"),
            "n_reused": sum(bool(r.get("reused")) for r in info.get("runs", [])),
            "runs_wall_time_s": sum(float(r.get("wall_time_s") or 0.0)
                                    for r in info.get("runs", [])),
            "command": COMMAND, "created": info.get("created"),
            "source": f"written by `{COMMAND}` (full, mesh level "
                      f"{info.get('mesh_level')}), powdercompact {__version__}",
            "rows": {r["quantity"]: {"ours": r["ours"], "value": _listed(r.get("value")),
                                     "within": r["within"]} for r in rows}}


def cost_text(table: dict) -> str:
    """What the stored full run cost, in words: its whole-process wall time when it made
    every run, else the sum of its runs' wall times (some were reused from an earlier call)."""
    if not table.get("n_reused") and table.get("wall_time_s"):
        return f"{table['wall_time_s']:.0f} s whole-process for the stored full run"
    if table.get("runs_wall_time_s"):
        return (f"the stored full run's {table.get('n_runs', '?')} runs took "
                f"{table['runs_wall_time_s']:.0f} s of wall time, summed over the runs")
    return "the stored full run's time is not recorded"


def _listed(value):
    return None if value is None else [float(v) for v in value]


def load_full_values(path=FULL_VALUES) -> dict | None:
    """The stored table, or None (with a warning) if it is missing or unreadable."""
    try:
        with open(path, encoding="utf-8") as fh:
            table = json.load(fh)
    except (OSError, ValueError) as exc:
        log.warning("no stored full-run values (%s): %s", path, exc)
        return None
    if table.get("format") != FORMAT or not isinstance(table.get("rows"), dict):
        log.warning("%s: not a full-run table of format %d", path, FORMAT)
        return None
    return table


def store_full_values(table: dict, paths) -> list[Path]:
    """Write ``table`` to each of ``paths`` that can be written (the package's copy may sit in
    a read-only install); returns the paths written."""
    written = []
    for path in paths:
        path = Path(path)
        try:
            with atomic_open(path, "w", encoding="utf-8") as fh:
                json.dump(table, fh, indent=1)
                fh.write("\n")
        except OSError as exc:
            log.warning("full-run values not written to %s: %s", path, exc)
            continue
        written.append(path)
    return written


def compare(row: dict, ref: dict | None) -> str:
    """'quick - full' for one row: the difference of each value, relative where it means
    something (the reference not near zero); '-' without two values to compare."""
    if ref is None:
        return "no full-run value"
    q, f = row.get("value"), ref.get("value")
    if not q or not f or len(q) != len(f):
        return "-"
    return "; ".join(_difference(a, b) for a, b in zip(q, f, strict=True))


def _difference(quick: float, full: float) -> str:
    if not (math.isfinite(quick) and math.isfinite(full)):
        return "-"
    d = quick - full
    if abs(full) > 1e-2:
        return f"{d:+.3g} ({d / abs(full):+.1%})"
    return f"{d:+.2g}"


def relative_differences(rows, table: dict | None) -> list[tuple[float, str]]:
    """Every |quick - full| / |full| of the rows' values with its quantity, references near
    zero (|full| <= 0.01) left out."""
    if table is None:
        return []
    out = []
    for r in rows:
        ref = table["rows"].get(r["quantity"])
        q, f = r.get("value"), (ref or {}).get("value")
        if not q or not f or len(q) != len(f):
            continue
        out += [(abs(a - b) / abs(b), r["quantity"]) for a, b in zip(q, f, strict=True)
                if abs(b) > 1e-2 and math.isfinite(a) and math.isfinite(b)]
    return out


def largest_relative(rows, table: dict | None) -> tuple[float, str] | None:
    """(largest |quick - full| / |full| over the rows' values, its quantity)."""
    diffs = relative_differences(rows, table)
    return max(diffs) if diffs else None


def median_relative(rows, table: dict | None) -> float | None:
    """The median |quick - full| / |full| over the rows' values: the typical distance of a
    quick number from the full run's."""
    diffs = sorted(d for d, _ in relative_differences(rows, table))
    if not diffs:
        return None
    mid = len(diffs) // 2
    return diffs[mid] if len(diffs) % 2 else 0.5 * (diffs[mid - 1] + diffs[mid])
