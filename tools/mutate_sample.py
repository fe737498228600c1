"""Sampled mutation run over the whole package with cosmic-ray (`make mutate-sample`, slow).

Where tools/mutate.py applies hand-picked slips, this one lets cosmic-ray generate every
mutant of its operators over powdercompact/ and runs a seeded random sample of them: PER_MODULE
from each module named in MODULE_TESTS (the code written since the first release, issue 29)
and REST from all the other modules together. Each mutant runs the tests of the file it
mutates: the small set MODULE_TESTS names for it, else the default-run test files that import
that module (the SMALLEST_OTHERS smallest), so the score of the rest is a lower bound.

The operators are cosmic-ray's core set less those whose mutants cannot be numerical slips in
this code: the binary operators' bit, shift, floor-division and modulo targets (on floats they
only raise TypeError), the `is`/`in` comparisons, and the decorator, variable-inserting and
variable-replacing operators. Everything runs in a temporary copy of the tree (the working
tree is never written to); the survivors and the score go to out/mutate-sample/
(survivors.md with each survivor's diff, results.json), which docs/testing.md summarises.

    python tools/mutate_sample.py                       # the sample (about an hour)
    python tools/mutate_sample.py --per-module 2 --rest 0 --only powdercompact/studies/
    python tools/mutate_sample.py --count               # mutants per module, nothing run
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mutate import ROOT, _copy_tree, _env  # noqa: E402

SEED = 29
PER_MODULE = 8
REST = 24
SMALLEST_OTHERS = 2
TIMEOUT_S = 600.0

T = "tests/"
MODULE_TESTS = {
    "powdercompact/contact/wall.py": (f"{T}test_wall_laws.py", f"{T}test_contact_3d.py"),
    "powdercompact/studies/sweeps.py": (f"{T}test_sweep.py", f"{T}test_study_laws.py"),
    "powdercompact/studies/richardson.py": (f"{T}test_study_laws.py",
                                            f"{T}test_convergence.py"),
    "powdercompact/studies/convergence.py": (f"{T}test_study_laws.py",
                                             f"{T}test_convergence.py"),
    "powdercompact/cells/measures_3d.py": (f"{T}test_cubic_closed_form.py",
                                           f"{T}test_cubic_cell.py",
                                           f"{T}test_contact_quantities.py"),
    "powdercompact/mesh/surface_layer.py": (f"{T}test_mesh_surface_layer.py",),
    "powdercompact/materials/j2_section_compiled.py": (f"{T}test_materials_section.py",
                                                       f"{T}test_compiled_kernels.py"),
    "powdercompact/assembly/compiled.py": (f"{T}test_compiled_kernels.py",),
    "powdercompact/observers/checkpoint.py": (f"{T}test_resume.py",
                                              f"{T}test_runner.py::"
                                              "test_probe_may_drop_an_unloaded_wall"),
    "powdercompact/runner/restart.py": (f"{T}test_resume.py",),
    "powdercompact/solver/active_set.py": (f"{T}test_contact_implicit.py",
                                           f"{T}test_contact_rules.py",
                                           f"{T}test_contact_walls.py"),
}

EXCLUDED_OPERATORS = re.compile(
    r"core/ReplaceBinaryOperator_\w+_(BitOr|BitAnd|BitXor|LShift|RShift|FloorDiv|Mod)$"
    r"|core/ReplaceComparisonOperator_\w*(Is|In)\w*"
    r"|core/(RemoveDecorator|VariableInserter|VariableReplacer)$")

# compiled helpers called by the compiled functions of other modules: numba's cache of a caller
# is keyed on the caller's own source only, so a mutant here needs a cache of its own
NUMBA_CALLEES = ("powdercompact/materials/small_compiled.py",)
RESULTS = "out/mutate-sample"
PRISTINE = ".pristine"  # the copy's unmutated package, to find the mutated file


def _module_name(path: str) -> str:
    return path.removesuffix(".py").removesuffix("/__init__").replace("/", ".")


def tests_for(path: str, tests_dir: Path = ROOT / "tests") -> tuple[str, ...]:
    """The named test set of a module, else the SMALLEST_OTHERS smallest test files that
    import it."""
    if path in MODULE_TESTS:
        return MODULE_TESTS[path]
    name = _module_name(path)
    pattern = re.compile(rf"\b{re.escape(name)}\b(?!\.)|from {re.escape(name.rpartition('.')[0])}"
                         rf" import [^\n]*\b{re.escape(name.rpartition('.')[2])}\b")
    found = [f for f in sorted(tests_dir.glob("test_*.py")) if pattern.search(f.read_text())]
    found.sort(key=lambda f: f.stat().st_size)
    return tuple(f"{T}{f.name}" for f in found[:SMALLEST_OTHERS])


def run_tests_of_mutated_file() -> int:
    """cosmic-ray's test command (run in the copy): find the one file that differs from the
    working tree and run its tests; 1 (killed) if they fail, 0 if they pass."""
    copy = Path.cwd()
    pristine = copy / PRISTINE
    changed = [p for p in (copy / "powdercompact").rglob("*.py")
               if p.read_bytes() != (pristine / p.relative_to(copy)).read_bytes()]
    if len(changed) != 1:
        print(f"mutate-sample: {len(changed)} files differ from the tree, expected 1")
        return 3
    rel = str(changed[0].relative_to(copy))
    tests = [t for t in tests_for(rel, copy / "tests") if (copy / t).exists()]
    if not tests:
        print(f"mutate-sample: no test imports {rel}")
        return 0
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
           "-p", "no:randomly", "--rootdir", str(copy), *tests]
    env = dict(os.environ)
    if rel in NUMBA_CALLEES:  # the callers' cached machine code would hide the mutant
        env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="numba-", dir=copy)
    rc = subprocess.run(cmd, cwd=copy, env=env).returncode
    return 1 if rc != 0 else 0


def _config(copy: Path, paths: list[str]) -> Path:
    cfg = copy / "cosmic-ray.toml"
    runner = f"{sys.executable} {ROOT / 'tools' / 'mutate_sample.py'} --run-tests"
    cfg.write_text(
        "[cosmic-ray]\n"
        f"module-path = {json.dumps(paths)}\n"
        f"timeout = {TIMEOUT_S}\n"
        "excluded-modules = []\n"
        f'test-command = "{runner}"\n'
        "[cosmic-ray.distributor]\n"
        'name = "local"\n')
    return cfg


def _sample(db: Path, per_module: int, rest: int, seed: int, recheck=frozenset()
            ) -> dict[str, int]:
    """Keep a seeded sample of the work items: per_module from each named module, ``rest``
    from the others together; returns {module: mutants generated} (after the operator
    filter)."""
    con = sqlite3.connect(db)
    rows = con.execute("SELECT job_id, module_path, operator_name, occurrence "
                       "FROM mutation_specs ORDER BY module_path, operator_name, occurrence"
                       ).fetchall()
    rows = [r for r in rows if not EXCLUDED_OPERATORS.match(r[2])]
    by_module: dict[str, list[str]] = {}
    for job, module, _, _ in rows:
        by_module.setdefault(module, []).append(job)
    rng = random.Random(seed)
    keep = []
    others = []
    for module, jobs in sorted(by_module.items()):
        if module in MODULE_TESTS:
            keep += rng.sample(jobs, min(per_module, len(jobs)))
        else:
            others += jobs
    keep += rng.sample(others, min(rest, len(others)))
    if recheck:  # only the mutants a previous run left alive
        keep = [job for job, module, op, occ in rows if (module, op, occ) in recheck]
    con.execute("CREATE TEMP TABLE keep (job_id TEXT PRIMARY KEY)")
    con.executemany("INSERT INTO keep VALUES (?)", [(k,) for k in keep])
    for table in ("mutation_specs", "work_items"):
        con.execute(f"DELETE FROM {table} WHERE job_id NOT IN (SELECT job_id FROM keep)")
    con.commit()
    con.close()
    return {m: len(j) for m, j in by_module.items()}


def _dump(copy: Path, cfg: Path, db: Path) -> list[dict]:
    out = subprocess.run([_tool("cosmic-ray"), "dump", str(db)], cwd=copy, check=True,
                         capture_output=True, text=True).stdout
    items = []
    for line in out.splitlines():
        work, result = json.loads(line)
        spec = work["mutations"][0]
        items.append({"module": spec["module_path"], "operator": spec["operator_name"],
                      "occurrence": spec["occurrence"],
                      "line": spec["start_pos"][0], "function": spec.get("definition_name"),
                      "outcome": _outcome(result),
                      "worker": (result or {}).get("worker_outcome"),
                      "diff": (result or {}).get("diff", "")})
    return items


def _outcome(result) -> str | None:
    """killed, survived, or error: a kill with no test output at all is the test command
    failing to start (pytest always prints), not a test failing, and is run again by
    --recheck."""
    if not result:
        return None
    outcome = result.get("test_outcome")
    if outcome == "killed" and not (result.get("output") or "").strip():
        return "error"
    return outcome


def _tool(name: str) -> str:
    return str(Path(sys.executable).parent / name)


def _report(items: list[dict], generated: dict[str, int], seconds: float, out: Path,
            seed: int) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps({"seed": seed, "generated": generated,
                                                  "seconds": seconds, "mutants": items},
                                                 indent=1))
    lines = ["# Sampled mutation run: survivors", ""]
    groups = {"named": [i for i in items if i["module"] in MODULE_TESTS],
              "rest": [i for i in items if i["module"] not in MODULE_TESTS]}
    for group, its in groups.items():
        done = [i for i in its if i["outcome"] in ("killed", "survived")]
        killed = sum(i["outcome"] == "killed" for i in done)
        errors = sum(i["outcome"] not in ("killed", "survived") for i in its)
        lines.append(f"- {group}: {killed} of {len(done)} killed ({errors} not run)")
    lines.append("")
    for i in items:
        if i["outcome"] == "survived":
            lines += [f"## {i['module']}:{i['line']} ({i['function']}, {i['operator']})", "",
                      "```diff", i["diff"].strip(), "```", ""]
    (out / "survivors.md").write_text("\n".join(lines))
    print("\n".join(lines[:5]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run-tests", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--per-module", type=int, default=PER_MODULE)
    ap.add_argument("--rest", type=int, default=REST)
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--only", default="", help="a file or folder to mutate instead of the package")
    ap.add_argument("--count", action="store_true", help="count the mutants and exit")
    ap.add_argument("--out", default=RESULTS)
    ap.add_argument("--recheck", metavar="RESULTS_JSON",
                    help="run only the survivors (and the mutants not run) of a previous "
                         "results.json")
    args = ap.parse_args(argv)
    if args.run_tests:
        return run_tests_of_mutated_file()
    if shutil.which("cosmic-ray", path=str(Path(sys.executable).parent)) is None:
        sys.exit("mutate-sample: cosmic-ray is not installed (make install: the test extra)")
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="powdercompact-mutate-sample-") as tmp:
        copy = Path(tmp)
        _copy_tree(copy)
        for pyc in list(copy.rglob("__pycache__")):
            shutil.rmtree(pyc)
        shutil.copytree(copy / "powdercompact", copy / PRISTINE / "powdercompact")
        env = _env(copy)
        env["NUMBA_CACHE_DIR"] = str(copy / ".numba")
        recheck = frozenset()
        paths = [args.only or "powdercompact"]
        if args.recheck:
            old = json.loads(Path(args.recheck).read_text())["mutants"]
            recheck = frozenset((i["module"], i["operator"], i["occurrence"]) for i in old
                                if i["outcome"] in ("survived", "error"))
            paths = sorted({m for m, _, _ in recheck})  # only their modules: a faster init
        cfg = _config(copy, paths)
        db = copy / "session.sqlite"
        subprocess.run([_tool("cosmic-ray"), "init", str(cfg), str(db)], cwd=copy, env=env,
                       check=True)
        generated = _sample(db, args.per_module, args.rest, args.seed, recheck)
        if args.count:
            for m, n in sorted(generated.items()):
                print(f"{n:6d}  {m}{'  (named)' if m in MODULE_TESTS else ''}")
            print(f"{sum(generated.values()):6d}  in all")
            return 0
        # the unmutated copy must pass every test set the sample will use
        modules = {json.loads(line)[0]["mutations"][0]["module_path"] for line in
                   subprocess.run([_tool("cosmic-ray"), "dump", str(db)], cwd=copy,
                                  check=True, capture_output=True, text=True).stdout.split("\n")
                   if line}
        tests = sorted({t for m in modules for t in tests_for(m, copy / "tests")
                        if (copy / t).exists()})
        rc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                             "--rootdir", str(copy), *tests], cwd=copy, env=env,
                            stdout=subprocess.DEVNULL).returncode
        if rc != 0:
            print(f"the unmutated copy fails the sample's tests (exit {rc}): {tests}")
            return 1
        print(f"{len(modules)} modules, tests pass unmutated; running the sample", flush=True)
        subprocess.run([_tool("cosmic-ray"), "exec", str(cfg), str(db)], cwd=copy, env=env,
                       check=True)
        items = _dump(copy, cfg, db)
    _report(items, generated, time.monotonic() - t0, ROOT / args.out, args.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
