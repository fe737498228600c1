"""report.md: the table of numbers, the disagreements, the figures and the runs."""

from __future__ import annotations

import os
from pathlib import Path

from powdercompact.io.atomic import atomic_open

# -- the report ------------------------------------------------------------------------------------

_VERDICT = {True: "yes", False: "**no**", None: "not checked"}


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(rows) -> list[str]:
    lines = ["| quantity | paper (section) | ours | difference | bound | within? |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        ours = r["ours"] if r["within"] is not None or r["ours"] != "-" else r["note"] or "-"
        lines.append("| " + " | ".join(_cell(x) for x in (
            r["quantity"], f"{r['paper']} (sec. {r['section']})", ours, r["difference"],
            r["bound"], _VERDICT[r["within"]])) + " |")
    return lines


def _rel(path, base: Path) -> str:
    return Path(os.path.relpath(Path(path), base)).as_posix()


def _figures(figures, base: Path) -> list[str]:
    lines = []
    for f in figures:
        lines += [f"### {f.name}", "", f.caption, ""]
        if Path(f.png).exists():
            lines += [f"![{f.name}]({_rel(f.png, base)})", ""]
        if f.csv is not None:
            lines += [f"Data: [{Path(f.csv).name}]({_rel(f.csv, base)})", ""]
        if f.missing:
            lines += [f"Missing: {'; '.join(f.missing)}.", ""]
    return lines


def _runs(info) -> list[str]:
    runs = info.get("runs", [])
    if not runs:
        return []
    lines = ["## Runs", "", "| run | status | increments | wall time (s) | note |",
             "|---|---|---|---|---|"]
    for r in runs:
        note = "reused" if r.get("reused") else _cell(r.get("message", ""))[:120]
        lines.append(f"| {r['name']} | {r['status']} | {r['increments']} | "
                     f"{r['wall_time_s']:.1f} | {note} |")
    return lines + [""]


def write_report(path, rows, figures, run_info) -> Path:
    """report.md: what was run, the table of numbers, where we disagree, the figures."""
    path = Path(path)
    base = path.parent
    bad = [r for r in rows if r["within"] is False]
    good = [r for r in rows if r["within"] is True]
    unchecked = [r for r in rows if r["within"] is None]
    missing = [f for f in figures if f.missing]
    failed = [r for r in run_info.get("runs", []) if r.get("status") != "completed"]
    lines = ["# Ogbonna & Fleck (1995) reproduced by powdercompact", "",
             f"Mode: {run_info.get('mode', '?')}; mesh level {run_info.get('mesh_level', '?')}; "
             f"{len(run_info.get('runs', []))} runs ({len(failed)} not completed); "
             f"wall time {run_info.get('wall_time_s', 0):.0f} s.", "",
             f"Of {len(rows)} numbers the paper states: {len(good)} agree within their bound, "
             f"{len(bad)} do not, {len(unchecked)} could not be checked with these runs.", "",
             "Sign conventions: Figs. 4-11 and the history files give stresses as compressive "
             "magnitudes (positive in compression); Figs. 12 and 14-16 negate them "
             "(compression negative) to lie beside eqs. 15 and 16, and their CSV columns end "
             "in `_signed`.", "", "## Where we disagree with the paper", ""]
    lines += [f"- {r['quantity']}: the paper says {r['paper']} (sec. {r['section']}); we get "
              f"{r['ours']} (bound: {r['bound']})." + (f" {r['note']}." if r["note"] else "")
              for r in bad] or ["- Nowhere, among the numbers that could be checked."]
    if unchecked:
        lines += ["", "Not checked (the runs needed are missing or too short):", ""]
        lines += [f"- {r['quantity']}: {r['note'] or 'no data'}." for r in unchecked]
    lines += ["", "## Numbers the paper states", "", *_table(rows), ""]
    if missing:
        lines += ["## Figures with missing data", ""]
        lines += [f"- {f.name}: {'; '.join(f.missing)}" for f in missing] + [""]
    lines += ["## Figures", "", *_figures(figures, base), *_runs(run_info)]
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines).rstrip() + "\n")
    return path
