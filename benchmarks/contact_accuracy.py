"""pz, Sz and a of the uniaxial example scene at -Ez = 0.05, 0.1, 0.2, 0.3, 0.5 against their
mesh-converged values (docs/theory.md section 9, "Accuracy against the mesh-converged values").

    python benchmarks/contact_accuracy.py RUN_L1 RUN_L2 RUN_L3     # measure finished runs
    python benchmarks/contact_accuracy.py --run K OUT_DIR          # run levels 1-3 first
    python benchmarks/contact_accuracy.py --implicit --levels 2,3,4 --run K OUT_DIR
    python benchmarks/contact_accuracy.py --trend RUN_L1 RUN_L2 RUN_L3   # on the local fits

``--run`` runs examples/scenes/uniaxial.toml at levels 1, 2, 3 (or ``--levels``) with ``[mesh]
surface_refinement = K`` into OUT_DIR/L1, L2, L3 (as benchmarks/wobble.py --run does, with
``--implicit`` as its flag of that name), then measures them. Prints one Markdown row per
quantity: the values coarse to fine, the estimate's behaviour and observed order, the
extrapolated value, the finest value's distance to it and its error band. ``--trend`` reads
each value from the history's local quadratic fit (``studies.wobble.trend_at``) instead of its
rows.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from wobble import run

from powdercompact.io.history import read_history
from powdercompact.studies.contact_accuracy import accuracy


def history(run_dir: Path) -> dict:
    inner = run_dir / "run" if (run_dir / "run").is_dir() else run_dir
    return read_history(inner / "history.csv")


def main(argv: list[str]) -> None:
    events, levels, trend = "land", (1, 2, 3), False
    if argv[:1] == ["--trend"]:
        trend, argv = True, argv[1:]
    if argv[:1] == ["--implicit"]:
        events, argv = "implicit", argv[1:]
    if argv[:1] == ["--levels"]:
        levels, argv = tuple(int(v) for v in argv[1].split(",")), argv[2:]
    if argv[:1] == ["--run"]:
        k, out = int(argv[1]), Path(argv[2])
        argv = []
        for level in levels:
            run(k, out / f"L{level}", "uniaxial", level, events)
            argv.append(str(out / f"L{level}"))
    rows = accuracy([history(Path(d)) for d in argv], trend=trend)
    names = ", ".join(str(v) for v in levels)
    print(f"| quantity | -Ez | levels {names} | behaviour | order | extrapolated | "
          "finest off it | band |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        order = "-" if math.isnan(r["order"]) else f"{r['order']:.2f}"
        print(f"| {r['column']} | {r['strain']:g} | "
              f"{', '.join(f'{v:.4f}' for v in r['values'])} | {r['behaviour']} | {order} | "
              f"{r['extrapolated']:.4f} | {r['distance']:.2%} | {r['band']:.2%} |")


if __name__ == "__main__":
    main(sys.argv[1:])
