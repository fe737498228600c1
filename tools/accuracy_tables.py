"""The tables of docs/accuracy.md from a convergence study's convergence.json.

    python tools/accuracy_tables.py out/cal_uniaxial/convergence.json

prints the runs (error, wall time, factorisations, peak memory, Pareto front, default) and the
estimates of every quantity of the reference series (a pair at one surface refinement,
"Q4/P0:s8"), as Markdown.
"""

from __future__ import annotations

import json
import math
import sys


def _f(v, fmt=".3g"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def _series(r: dict) -> str:
    """The pair and its surface refinement ("Q4/P0:s8"); studies made before the knob: the pair."""
    return r.get("series") or r["pair"]


def runs_table(record: dict) -> str:
    lines = ["| run | varied | status | cells | increments | factorisations | wall time, s | "
             "peak memory, MiB | error | reference band | Pareto | default |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = sorted(record["runs"], key=lambda r: (r["role"] != "mesh", _series(r), r["level"],
                                                r["run"]))
    for r in rows:
        varied = (f"level {r['level']}" if r["role"] == "mesh"
                  else f"{r['role']} = {r[r['role']]:g}")
        lines.append(f"| {_series(r)} | {varied} | {r['status']} | {r['cells']} | "
                     f"{r['increments']} | {r['factorisations']} | {_f(r['wall_time_s'], '.0f')}"
                     f" | {_f(r['peak_memory_mib'], '.0f')} | {_f(r['error'])} | "
                     f"{_f(r['error_uncertainty'])} | {'yes' if r['pareto'] else ''} | "
                     f"{'yes' if r['default'] else ''} |")
    return "\n".join(lines)


def reference_table(record: dict) -> str:
    lines = ["| quantity | series | observed order | behaviour | extrapolated | band (relative) |",
             "|---|---|---|---|---|---|"]
    for q, e in sorted(record["reference"].items()):
        lines.append(f"| {q} | {_series(e)} | {_f(e['order'], '.2f')} | {e['behaviour']} | "
                     f"{_f(e['extrapolated'], '.4g')} | {_f(e['relative_uncertainty'], '.2%')} |")
    return "\n".join(lines)


def front(record: dict) -> str:
    pts = sorted((r for r in record["runs"] if r["pareto"]), key=lambda r: r["wall_time_s"])
    return "; ".join(f"{r['run']} ({_f(r['error'])}, {r['wall_time_s']:.0f} s)" for r in pts)


if __name__ == "__main__":
    rec = json.load(open(sys.argv[1], encoding="utf-8"))
    print(runs_table(rec), "", reference_table(rec), "", "Pareto front: " + front(rec), sep="\n")
