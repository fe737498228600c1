"""`make bench`: the speed targets of docs/performance.md, measured against release v0.1.0.

The baseline is extracted from git (``git archive``, by commit hash, so a clone without tags
works) into a temporary directory and run with the same interpreter and libraries through
PYTHONPATH. Every figure is a whole-process wall time (interpreter start, imports, the run and
its files), baseline and working tree interleaved round by round so that both see the same
machine load; medians over the rounds are reported with their ratio. On a shared machine read
the ratios, not the absolute seconds.

    python benchmarks/bench.py                 # default scene, --quick paper, Newton cost
    python benchmarks/bench.py --full          # also level 4 and the full paper (about an hour)
    python benchmarks/bench.py --json out/bench/results.json

Exit status 0 when every measured target is met, 1 otherwise (the table says which).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from accuracy import STRAIN_TOL, STRAINS, compare_histories

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "cf2ae61bcf62dd7ace47311469368a018f412b36"  # release v0.1.0
CLI = "import sys; from powdercompact.cli import main; sys.exit(main(sys.argv[1:]))"
SCALING_LEVELS = (2, 3, 4, 5)


@dataclass
class Tree:
    """A source tree to run: the working tree or the extracted baseline."""

    name: str
    src: Path

    def env(self) -> dict:
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(self.src), str(self.src / "plugins")])
        env.update(OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
        return env


@dataclass
class Measure:
    """Whole-process times of one task in both trees, one per round."""

    times: dict = field(default_factory=lambda: {"new": [], "base": []})
    cpu: dict = field(default_factory=lambda: {"new": [], "base": []})
    ok: dict = field(default_factory=lambda: {"new": True, "base": True})

    def median(self, which, kind="times"):
        values = getattr(self, kind)[which]
        return statistics.median(values) if values else math.nan


def extract_baseline(rev: str, dest: Path) -> Tree:
    """``git archive rev`` of this repository into dest."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], capture_output=True)
    if archive.returncode != 0:
        raise SystemExit(f"bench: cannot extract the baseline {rev} from git: "
                         f"{archive.stderr.decode().strip()}")
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive.stdout, check=True)
    _entry_points(dest)
    return Tree("base", dest)


def _entry_points(src: Path) -> None:
    """Put the tree's own entry points on its PYTHONPATH (a dist-info directory, which
    importlib.metadata finds there): the installed package declares today's plugin groups, and
    v0.1.0's comparators are in another (``powdercompact.models``), so without this its report
    fails for want of Gurson's and Fleck's models."""
    project = tomllib.loads((src / "pyproject.toml").read_text())["project"]
    info = src / "powdercompact_baseline.dist-info"
    info.mkdir(exist_ok=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: powdercompact-baseline\n"
                                   f"Version: {project.get('version', '0')}\n")
    (info / "entry_points.txt").write_text("".join(
        f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items()) + "\n"
        for group, eps in project.get("entry-points", {}).items()))


def timed(cmd, tree: Tree, cwd: Path) -> tuple[float, float, bool]:
    """(wall seconds, CPU seconds of the process and its children, success) of one command."""
    cpu0 = _children_cpu()
    t = time.perf_counter()
    proc = subprocess.run(cmd, env=tree.env(), cwd=cwd, capture_output=True, text=True)
    elapsed = time.perf_counter() - t
    cpu = _children_cpu() - cpu0
    if proc.returncode != 0:
        print(f"  {tree.name}: {' '.join(map(str, cmd[2:]))} failed "
              f"(exit {proc.returncode}): {proc.stderr.strip()[-400:]}", file=sys.stderr)
    return elapsed, cpu, proc.returncode == 0


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def scene_file(work: Path, name: str, level: int | None = None) -> Path:
    """The example uniaxial scene (optionally at another mesh level) written into work/."""
    text = (ROOT / "examples" / "scenes" / "uniaxial.toml").read_text()
    data = tomllib.loads(text)
    if level is not None:
        text = text.replace(f"level = {data['mesh']['level']}", f"level = {level}")
    path = work / f"{name}.toml"
    path.write_text(text)
    return path


def tasks(work: Path, full: bool, smoke: bool = False) -> dict:
    """name -> (argv for the CLI given an output directory). smoke: a check of this script
    (level 1, no paper), not a measurement."""
    uniaxial = scene_file(work, "uniaxial", level=1 if smoke else None)
    out = {"uniaxial level 3": lambda o: ["run", str(uniaxial), "--out", str(o), "--quiet"]}
    if smoke:
        return out
    out["paper --quick"] = lambda o: ["paper", "--out", str(o), "--quick", "--fresh"]
    if full:
        level4 = scene_file(work, "uniaxial4", level=4)
        out["uniaxial level 4"] = lambda o: ["run", str(level4), "--out", str(o), "--quiet"]
        out["paper"] = lambda o: ["paper", "--out", str(o), "--fresh"]
    return out


def newton_cost(tree: Tree, work: Path, levels, repeat: int) -> list[dict]:
    scene = scene_file(work, "cost")
    rows = []
    for level in levels:
        cmd = [sys.executable, str(ROOT / "benchmarks" / "newton_cost.py"), "--level",
               str(level), "--repeat", str(repeat if level < 5 else max(2, repeat // 2)),
               "--scene", str(scene)]
        proc = subprocess.run(cmd, env=tree.env(), cwd=work, capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(f"bench: newton_cost failed in {tree.name}: {proc.stderr[-800:]}")
        rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    return rows


def exponent(rows) -> float:
    """Least-squares slope of log(time per iteration) against log(unknowns)."""
    n = np.log([r["unknowns"] for r in rows])
    t = np.log([r["iteration"] for r in rows])
    return float(np.polyfit(n, t, 1)[0])


def paper_verdicts(report: Path) -> dict:
    """quantity -> "yes" / "**no**" / "not checked" of the report's table of paper numbers,
    read by its header (the first column, and the column "within?"; a quick report adds
    "(full run: ...)" after the verdict, dropped here). {} when no such table is found."""
    out = {}
    try:
        lines = report.read_text().splitlines()
    except OSError:
        return out
    col = None
    for line in lines:
        # a bar between spaces separates cells; one inside a cell (max |R/R0 - 1|) does not
        cells = [c.strip() for c in re.split(r"(?<=\s)\|(?=\s)", line.strip().strip("|"))]
        if cells and cells[0] == "quantity" and "within?" in cells:
            col = cells.index("within?")
            continue
        if col is not None and len(cells) > col:
            verdict = cells[col].split(" (")[0]
            if verdict in ("yes", "**no**", "not checked"):
                out[cells[0]] = verdict
    return out


def compare_papers(new: Path, base: Path) -> dict:
    """The paper-number tables of both --quick reports: counts, and the rows that got worse."""
    a, b = paper_verdicts(new / "report.md"), paper_verdicts(base / "report.md")
    count = {w: {v: list(t.values()).count(v) for v in ("yes", "**no**", "not checked")}
             for w, t in (("new", a), ("base", b))}
    worse = sorted(q for q in a if a[q] == "**no**" and b.get(q) == "yes")
    better = sorted(q for q in a if a[q] == "yes" and b.get(q) == "**no**")
    return {"counts": count, "worse": worse, "better": better}


def run_info(out: Path) -> dict:
    try:
        return json.loads((out / "run.json").read_text())
    except (OSError, ValueError):
        return {}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2, help="interleaved rounds (default 2)")
    ap.add_argument("--full", action="store_true", help="also level 4 and the full paper")
    ap.add_argument("--baseline", default=BASELINE, help="git revision of the baseline")
    ap.add_argument("--repeat", type=int, default=5, help="repetitions of the Newton cost")
    ap.add_argument("--json", type=Path, help="write the results here as JSON")
    ap.add_argument("--plot", type=Path, help="draw the scaling plot (PNG) here")
    ap.add_argument("--smoke", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--tree", type=Path, default=ROOT,
                    help="source tree to measure (default: this working tree)")
    args = ap.parse_args(argv)

    work = Path(tempfile.mkdtemp(prefix="powdercompact-bench-"))
    try:
        (work / "base").mkdir()
        trees = {"new": Tree("new", args.tree.resolve()),
                 "base": extract_baseline(args.baseline, work / "base")}
        results = {"baseline": args.baseline, "rounds": args.rounds, "tasks": {}, "cpus":
                   os.cpu_count()}
        measures = {name: Measure() for name in tasks(work, args.full, args.smoke)}
        last_out = {}
        for r in range(args.rounds):
            for name, argv_of in tasks(work, args.full, args.smoke).items():
                for which in ("base", "new") if r % 2 == 0 else ("new", "base"):
                    o = work / "out" / f"{which}-{name.replace(' ', '_')}-{r}"
                    t, cpu, ok = timed([sys.executable, "-c", CLI, *argv_of(o)], trees[which],
                                       work)
                    measures[name].times[which].append(t)
                    measures[name].cpu[which].append(cpu)
                    measures[name].ok[which] &= ok
                    last_out[(name, which)] = o
                    print(f"round {r + 1}/{args.rounds} {name:18s} {which:4s} {t:8.1f} s wall"
                          f" {cpu:8.1f} s CPU", file=sys.stderr)
        for name, m in measures.items():
            entry = {"new_s": m.median("new"), "base_s": m.median("base"),
                     "new_cpu_s": m.median("new", "cpu"), "base_cpu_s": m.median("base", "cpu"),
                     "new_times": m.times["new"], "base_times": m.times["base"],
                     "completed": m.ok}
            if name.startswith("uniaxial"):
                for which in ("new", "base"):
                    info = run_info(last_out[(name, which)])
                    entry[f"{which}_run"] = {k: info.get(k) for k in
                                             ("increments", "iterations", "counters")}
            results["tasks"][name] = entry
        results["accuracy"] = compare_histories(last_out[("uniaxial level 3", "new")],
                                                last_out[("uniaxial level 3", "base")])
        if ("paper --quick", "new") in last_out:
            results["paper_table"] = compare_papers(last_out[("paper --quick", "new")],
                                                    last_out[("paper --quick", "base")])
        cost = {}
        for which in ("base", "new"):
            print(f"newton cost {which} ...", file=sys.stderr)
            cost[which] = newton_cost(trees[which], work, (1, 2) if args.smoke
                                      else SCALING_LEVELS, 1 if args.smoke else args.repeat)
        results["newton_cost"] = cost
        table, met = target_table(results, args.full)
        results["targets"] = table
        print_table(table, results)
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps(results, indent=2))
        if args.plot:
            plot_scaling(results, args.plot)
        return 0 if met else 1
    finally:
        shutil.rmtree(work, ignore_errors=True)


def target_table(results, full):
    """Rows (target, limit, new, base, ratio base/new, met)."""
    T, rows = results["tasks"], []

    def wall(name, limit):
        t = T[name]
        ok = t["completed"]["new"]
        rows.append({"target": f"{name} (s, whole process, wall)", "limit": f"<= {limit:g}",
                     "new": t["new_s"], "base": t["base_s"], "ratio": t["base_s"] / t["new_s"],
                     "met": bool(ok and t["new_s"] <= limit)})
        rows.append({"target": f"{name} (s, whole process, CPU)", "limit": "",
                     "new": t["new_cpu_s"], "base": t["base_cpu_s"],
                     "ratio": t["base_cpu_s"] / t["new_cpu_s"], "met": True})

    wall("uniaxial level 3", 5.0)
    if full:
        wall("uniaxial level 4", 60.0)
        wall("paper", 240.0)
    if "paper --quick" in T:
        wall("paper --quick", 10.0)
    cost = {w: {r["level"]: r for r in results["newton_cost"][w]} for w in ("new", "base")}
    ref = 3 if all(3 in c for c in cost.values()) else max(cost["new"])
    it = {w: cost[w][ref]["iteration"] / cost[w][ref]["factorisation"] for w in cost}
    rows.append({"target": "Newton iteration / SuperLU factorisation, level 3", "limit": "<= 2",
                 "new": it["new"], "base": it["base"], "ratio": it["base"] / it["new"],
                 "met": bool(it["new"] <= 2.0)})
    own = {w: cost[w][ref]["iteration"] / cost[w][ref].get("solve", math.nan) for w in cost}
    rows.append({"target": "Newton iteration / the tree's own solve, level 3", "limit": "",
                 "new": own["new"], "base": own["base"], "ratio": math.nan, "met": True})
    ex = {w: exponent(results["newton_cost"][w]) for w in cost}
    rows.append({"target": "time per Newton iteration ~ unknowns^k, levels 2-5", "limit":
                 "k <= 1.2", "new": ex["new"], "base": ex["base"], "ratio": math.nan,
                 "met": bool(ex["new"] <= 1.2)})
    if "paper_table" in results:
        worse = results["paper_table"]["worse"]
        read = all(sum(c.values()) for c in results["paper_table"]["counts"].values())
        rows.append({"target": "paper --quick: table rows that got worse than v0.1.0",
                     "limit": "0", "new": float(len(worse)), "base": 0.0, "ratio": math.nan,
                     "met": read and not worse})  # a table not read is not a pass
    acc = results["accuracy"]
    rows.append({"target": "pz, Sz, a at -Ez 0.05-0.5 against v0.1.0 (max rel.)",
                 "limit": f"<= {STRAIN_TOL:g}", "new": acc["max_rel_at_strains"], "base": 0.0,
                 "ratio": math.nan, "met": bool(acc["max_rel_at_strains"] <= STRAIN_TOL)})
    return rows, all(r["met"] for r in rows)


def plot_scaling(results, path: Path) -> None:
    """Time per Newton iteration against unknowns, levels 2-5, both trees, fitted exponents."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for which, label, mark in (("base", "v0.1.0", "s--"), ("new", "this tree", "o-")):
        rows = results["newton_cost"][which]
        n = [r["unknowns"] for r in rows]
        t = [1e3 * r["iteration"] for r in rows]
        ax.loglog(n, t, mark, label=f"{label} (exponent {exponent(rows):.2f})")
        for r, x, y in zip(rows, n, t, strict=True):
            ax.annotate(f"L{r['level']}", (x, y), textcoords="offset points", xytext=(4, -10),
                        fontsize=8)
    ax.set_xlabel("unknowns (free dofs)")
    ax.set_ylabel("time per Newton iteration (ms)")
    ax.set_title("uniaxial unit cell, Q4/P0, finite strain")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def print_table(rows, results):
    print(f"\nbaseline v0.1.0 = {results['baseline'][:12]}, {results['rounds']} interleaved "
          f"rounds, medians; ratio = v0.1.0 / this tree\n")
    print(f"| {'target':58s} | {'limit':9s} | {'this tree':>10s} | {'v0.1.0':>10s} | "
          f"{'ratio':>6s} | met |")
    print(f"|{'-' * 60}|{'-' * 11}|{'-' * 12}|{'-' * 12}|{'-' * 8}|-----|")
    for r in rows:
        ratio = "" if not math.isfinite(r["ratio"]) else f"{r['ratio']:.2f}"
        print(f"| {r['target']:58s} | {r['limit']:9s} | {r['new']:10.3g} | {r['base']:10.3g} |"
              f" {ratio:>6s} | {'yes' if r['met'] else 'NO':3s} |")
    print()
    for w in ("new", "base"):
        cost = results["newton_cost"][w]
        print(f"{w:4s} per-iteration cost: " + ", ".join(
            f"level {r['level']} ({r['unknowns']} unknowns) {1e3 * r['iteration']:.1f} ms "
            f"[evaluation {1e3 * r['evaluation']:.1f}, SuperLU {1e3 * r['factorisation']:.1f}, "
            f"{r.get('solver', 'SuperLU')} {1e3 * r.get('solve', math.nan):.1f}]"
            for r in cost))
    if "paper_table" in results:
        paper = results["paper_table"]
        print(f"paper --quick table (yes / no / not checked): {paper['counts']}; "
              f"worse: {paper['worse']}; better: {paper['better']}")
    acc = results["accuracy"]
    print(f"uniaxial accuracy: increments (this tree, v0.1.0) = {acc['increments']}, "
          f"same sequence: {acc['same_increments']}"
          + (f", max rel. difference of the rows {acc['max_rel_difference']:.2e}"
             if "max_rel_difference" in acc else ""))
    for k, v in acc["at_strains"].items():
        print(f"  {k:6s} at -Ez {STRAINS}: " + " ".join(f"{x:+.2%}" for x in v["rel"]))
    for name, t in results["tasks"].items():
        for w in ("new", "base"):
            run = t.get(f"{w}_run")
            if run:
                print(f"{name} {w}: {run}")


if __name__ == "__main__":
    sys.exit(main())
