"""Cost of the 3D simple cubic cell's uniaxial run by solver path, as ratios measured in one run.

Each variant runs the same scene (the sphere octant, H8/P0 at ``--level``, uniaxial with free
lateral walls to ``--to-Ez``) in its own process, the variants interleaved round by round:

- ``before``: the 3D path as it was: the material's numpy 3x3 update and Jacobian, the LDL^T
  (qdldl) for every factorisation;
- ``cholesky``: the same evaluation, the supernodal Cholesky (solver.linear.SupernodalCholesky);
- ``compiled``: the compiled 3D update and Jacobian, the LDL^T;
- ``now``: both (the default).

Prints one JSON line per run (whole-process CPU seconds: user + system of the child, counters,
pz/sigma_y at the end) and a table with each variant's median and its ratio to ``before``. The
histories of the variants agree to round-off (same increments; the table's last column).

    python benchmarks/cubic_cost.py --level 1 --rounds 1
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from bench import _children_cpu

VARIANTS = ("before", "cholesky", "compiled", "now")


def child(variant, level, to_Ez, out):
    """Run the scene in this process with ``variant``'s solver path; write the history."""
    from powdercompact.assembly import kinematics
    from powdercompact.solver import linear

    if variant in ("before", "compiled"):  # the LDL^T for every section
        import powdercompact.driver as driver

        driver.default_solver = lambda section=None: linear.SymmetricLDL()
    if variant in ("before", "cholesky"):  # the numpy 3x3 path in 3D
        init = kinematics.FiniteStrain.__init__

        def numpy_3d(self, *a, **k):
            init(self, *a, **k)
            self.fast = False

        kinematics.FiniteStrain.__init__ = numpy_3d
    from powdercompact.runner import run_scene
    from powdercompact.scene import Scene

    scene = Scene.model_validate({
        "geometry": {"kind": "sphere3d"}, "mesh": {"element": "H8", "level": level},
        "material": {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0},
        "load": {"stage": [{"kind": "uniaxial", "to_Ez": to_Ez}]}})
    result = run_scene(scene)
    np.savez(out, **{k: np.asarray(v) for k, v in result.columns.items()})
    return result


def run_variant(variant, level, to_Ez):
    """(CPU seconds of the child, its JSON summary, its history) for one variant."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "history.npz"
        cpu0 = _children_cpu()
        proc = subprocess.run([sys.executable, __file__, "--child", variant, "--level",
                               str(level), "--to-Ez", str(to_Ez), "--out", str(out)],
                              capture_output=True, text=True, env=os.environ)
        cpu = _children_cpu() - cpu0
        if proc.returncode:
            raise RuntimeError(f"{variant} failed:\n{proc.stderr[-2000:]}")
        h = dict(np.load(out))
    counts = {k: int(h[k].sum()) for k in ("attempts", "newton_runs", "factorisations",
                                           "evaluations") if k in h}
    return cpu, {"variant": variant, "level": level, "cpu_s": round(cpu, 2), **counts,
                 "Ez_end": float(h["Ez"][-1]), "pz_sy_end": float(h["pz_sy"][-1])}, h


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--level", type=int, default=1)
    ap.add_argument("--to-Ez", type=float, default=-0.3)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--child", choices=VARIANTS)
    ap.add_argument("--out")
    args = ap.parse_args(argv)
    if args.child:
        child(args.child, args.level, args.to_Ez, args.out)
        return 0
    variants = args.variants.split(",")
    times = {v: [] for v in variants}
    hist = {}
    for _ in range(args.rounds):
        for v in variants:
            cpu, row, hist[v] = run_variant(v, args.level, args.to_Ez)
            times[v].append(cpu)
            print(json.dumps(row), flush=True)
    base = variants[0]
    print(f"\n3D simple cubic, uniaxial to Ez = {args.to_Ez}, octant level {args.level} "
          f"(whole-process CPU s, median of {args.rounds})")
    print(f"{'variant':10s} {'CPU s':>8s} {f'{base}/this':>12s} {'history vs ' + base:>18s}")
    for v in variants:
        t = float(np.median(times[v]))
        a, b = hist[base], hist[v]
        same = len(a["Ez"]) == len(b["Ez"])
        diff = max(float(np.abs(a[k] - b[k]).max() / max(np.abs(a[k]).max(), 1e-300))
                   for k in ("pz_sy", "Sz_sy", "a_R0")) if same else float("nan")
        print(f"{v:10s} {t:8.1f} {float(np.median(times[base])) / t:12.2f} "
              f"{diff if same else 'other increments':>18}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
