"""The 3D speed benchmark: the simple cubic cell's uniaxial path to Ez = -0.3 at a mesh whose pz
is within 3 % of the converged value, in at most 10 minutes (whole process).

Runs the octant (H8/P0, uniaxial with free lateral walls, J2 with E/sigma_y = 1000, nu = 0.3)
at each mesh of ``--levels`` in its own process, one after the other, and prints per mesh: the
whole-process CPU time (user + system of the child) and wall time, the counters, and pz, Sz,
a at Ez = -0.3. A mesh is a level ``L`` or ``L:sK``, level L with ``[mesh] surface_refinement
= K`` (mesh/octant_layer.py). The converged pz is estimated two ways:

- Richardson over the three finest unrefined levels (the octant's cell size halves per level),
  when their differences shrink monotonically (order p = log2(d1 / d2));
- the axisymmetric cell's extrapolated value (the reference of pz_sy@Ez=-0.3 in
  powdercompact/data/accuracy_calibration.json, read by ``reference()``): uniaxial compression
  with free lateral walls is the same problem in both cells (docs/theory.md section 11), and
  the axisymmetric cell's convergence study (docs/accuracy.md, "Uniaxial") gives it with its
  band.

Then it names the coarsest mesh within 3 % of each estimate and its times against 600 s.

    python benchmarks/cubic_speed.py --levels 0 1 2 1:s2 [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from bench import _children_cpu

EZ = -0.3
TOL = 0.03  # the bound on pz
LIMIT_S = 600.0  # ten minutes
CALIBRATION = Path(__file__).parents[1] / "powdercompact" / "data" / "accuracy_calibration.json"
QUANTITY = "pz_sy@Ez=-0.3"
SCENE = """[geometry]
kind = "sphere3d"
[mesh]
element = "H8"
level = {level}
surface_refinement = {refinement}
[material]
model = "j2"
E = 1000.0
nu = 0.3
sigma_y = 1.0
[[load.stage]]
kind = "uniaxial"
to_Ez = {ez}
"""


def reference() -> dict:
    """The axisymmetric cell's extrapolated pz_sy@Ez=-0.3 with its relative band and series
    (the uniaxial calibration of docs/accuracy.md)."""
    ref = json.loads(CALIBRATION.read_text())["paths"]["uniaxial"]["reference"][QUANTITY]
    return {"value": ref["extrapolated"], "band": ref["relative_uncertainty"],
            "source": f"{CALIBRATION.name}, uniaxial {QUANTITY}, series {ref['series']}"}


def parse_mesh(token: str) -> tuple[int, int]:
    """(level, surface refinement) of a mesh token ``L`` or ``L:sK``."""
    level, _, refinement = str(token).partition(":s")
    return int(level), int(refinement or 1)


def mesh_name(level: int, refinement: int = 1) -> str:
    return f"{level}" + (f":s{refinement}" if refinement > 1 else "")


def run_level(level: int, ez: float = EZ, refinement: int = 1) -> dict:
    """One mesh in a fresh process (``powdercompact run``): times, counters, end values."""
    with tempfile.TemporaryDirectory() as tmp:
        scene = Path(tmp) / "scene.toml"
        scene.write_text(SCENE.format(level=level, ez=ez, refinement=refinement))
        cpu0 = _children_cpu()
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", "from powdercompact.cli import main; "
                               "raise SystemExit(main())", "run", str(scene), "--out",
                               str(Path(tmp) / "out"), "--quiet"], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        cpu = _children_cpu() - cpu0
        run = json.loads((Path(tmp) / "out" / "run.json").read_text())
        from powdercompact.io.history import read_history

        h = read_history(Path(tmp) / "out" / "history.csv")
    ok = proc.returncode == 0 and run.get("status") == "completed"
    end = {k: float(np.interp(-ez, -np.asarray(h["Ez"]), np.asarray(h[k])))
           for k in ("pz_sy", "Sz_sy", "a_R0")} if ok else {}
    return {"level": level, "surface_refinement": refinement,
            "mesh": mesh_name(level, refinement), "completed": ok, "cpu_s": round(cpu, 1),
            "wall_s": round(wall, 1),
            "counters": {k: v for k, v in run.get("counters", {}).items()
                         if k != "uncommitted"}, **end}


def richardson(values) -> dict:
    """The limit of the last three values of a sequence whose step halves each time, if their
    differences shrink monotonically (same sign, |d2| < |d1|); else None with the reason."""
    f0, f1, f2 = values[-3:]
    d1, d2 = f1 - f0, f2 - f1
    if d1 == 0 or d2 == 0 or d1 * d2 < 0 or abs(d2) >= abs(d1):
        return {"value": None, "why": f"not monotone (differences {d1:+.4f}, {d2:+.4f})"}
    p = math.log2(d1 / d2)
    return {"value": f2 + d2 / (2.0**p - 1.0), "order": p}


def verdict(rows, reference) -> dict | None:
    """The cheapest (least CPU) completed mesh whose pz is within TOL of ``reference``."""
    for r in sorted(rows, key=lambda r: r["cpu_s"]):
        if r["completed"] and abs(r["pz_sy"] / reference - 1.0) <= TOL:
            return {"mesh": r["mesh"], "pz_sy": r["pz_sy"],
                    "deviation": r["pz_sy"] / reference - 1.0, "cpu_s": r["cpu_s"],
                    "wall_s": r["wall_s"], "within_10_min_cpu": r["cpu_s"] <= LIMIT_S,
                    "within_10_min_wall": r["wall_s"] <= LIMIT_S}
    return None


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", nargs="+", default=["0", "1", "2"],
                    help="meshes: a level L, or L:sK for surface_refinement K")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    ref = reference()
    rows = []
    for token in args.levels:
        level, refinement = parse_mesh(token)
        rows.append(run_level(level, refinement=refinement))
        print(json.dumps(rows[-1]), flush=True)
    done = [r for r in rows if r["completed"] and r["surface_refinement"] == 1]
    rich = richardson([r["pz_sy"] for r in done]) if len(done) >= 3 else \
        {"value": None, "why": "fewer than three completed unrefined levels"}
    out = {"rows": rows, "richardson": rich, "reference": ref,
           "against_reference": verdict(rows, ref["value"]),
           "against_richardson": verdict(rows, rich["value"]) if rich["value"] else None}
    print(f"\n3D simple cubic, uniaxial to Ez = {EZ}: pz/sigma_y at Ez = {EZ}")
    print(f"{'mesh':>5s} {'cpu s':>8s} {'wall s':>8s} {'factorisations':>15s} {'pz':>8s} "
          f"{'vs ' + format(ref['value'], '.4f'):>10s}")
    for r in rows:
        if r["completed"]:
            print(f"{r['mesh']:>5s} {r['cpu_s']:8.1f} {r['wall_s']:8.1f} "
                  f"{r['counters'].get('factorisations', 0):15d} {r['pz_sy']:8.4f} "
                  f"{r['pz_sy'] / ref['value'] - 1:+10.2%}")
        else:
            print(f"{r['mesh']:>5s} did not complete")
    print("Richardson:", rich)
    print("within 3 % of the axisymmetric reference:", out["against_reference"])
    print("within 3 % of the Richardson estimate:", out["against_richardson"])
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
