"""Compare a uniaxial history.csv with a reference one (docs/performance.md, "Accuracy").

Where the increment sequence is the same (equal Ez rows), every float column must agree to
1e-8 relative; where it differs, pz, Sz and a at -Ez = 0.05, 0.1, 0.2, 0.3, 0.5 (linear
interpolation in -Ez) must agree within 0.5 %.

    python benchmarks/accuracy.py NEW_RUN_DIR REFERENCE_RUN_DIR
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

STRAINS = (0.05, 0.1, 0.2, 0.3, 0.5)
SAME_TOL, STRAIN_TOL = 1e-8, 0.005
COST_COLUMNS = ("newton_iterations", "attempts", "newton_runs", "factorisations", "evaluations")


def read_history(path: Path) -> dict:
    lines = path.read_text().splitlines()
    cols = lines[0].split(",")
    data = np.array([[float(x) if x else math.nan for x in line.split(",")]
                     for line in lines[1:]])
    return {c: data[:, i] for i, c in enumerate(cols)}


def median5(y: np.ndarray) -> np.ndarray:
    """Running median of 5, as docs/performance.md and the paper report quote pz (the contact
    grows node by node and pz has a saw-tooth of that period); paper.report.common."""
    if len(y) < 5:
        return y
    pad = np.r_[y[0], y[0], y, y[-1], y[-1]]
    return np.median(np.lib.stride_tricks.sliding_window_view(pad, 5), axis=1)


def at_strains(h: dict) -> dict:
    """pz (running median of 5), Sz, a at -Ez in STRAINS, linear interpolation in -Ez."""
    x = -h["Ez"]
    out = {}
    for key in ("pz_sy", "Sz_sy", "a_R0"):
        ok = np.isfinite(h[key])
        y = median5(h[key][ok]) if key == "pz_sy" else h[key][ok]
        out[key] = [float(np.interp(s, x[ok], y)) for s in STRAINS]
    return out


def compare_histories(new: Path, base: Path) -> dict:
    """Accuracy of the run in ``new`` against the one in ``base`` (directories)."""
    a, b = read_history(new / "history.csv"), read_history(base / "history.csv")
    same = len(a["Ez"]) == len(b["Ez"]) and np.allclose(a["Ez"], b["Ez"], rtol=1e-12, atol=0)
    out = {"same_increments": bool(same), "increments": [len(a["Ez"]), len(b["Ez"])]}
    if same:
        keys = [k for k in b if k in a and k not in ("step",) and b[k].dtype.kind == "f"
                and k not in COST_COLUMNS]
        rel = {}
        for k in keys:  # relative to the column's scale (Er, Sr are 0 or round-off)
            ok = np.isfinite(b[k])
            scale = np.abs(b[k][ok]).max(initial=0.0)
            if scale > 0:
                rel[k] = float(np.max(np.abs(a[k][ok] - b[k][ok])) / scale)
        out["rel_difference"] = rel
        out["max_rel_difference"] = max(rel.values(), default=0.0)
    va, vb = at_strains(a), at_strains(b)
    out["at_strains"] = {k: {"new": va[k], "base": vb[k],
                             "rel": [x / y - 1 for x, y in zip(va[k], vb[k], strict=True)]}
                         for k in va}
    out["max_rel_at_strains"] = max(abs(r) for v in out["at_strains"].values()
                                    for r in v["rel"])
    return out


def main(argv=None) -> int:
    new, ref = (Path(a) for a in (argv or sys.argv[1:]))
    out = compare_histories(new, ref)
    print(json.dumps(out, indent=1))
    ok = (out["max_rel_difference"] <= SAME_TOL if out["same_increments"]
          else out["max_rel_at_strains"] <= STRAIN_TOL)
    print("accuracy:", "holds" if ok else "DOES NOT HOLD")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
