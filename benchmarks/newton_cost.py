"""Cost of one Newton iteration and of its parts at one mesh level, printed as one JSON line.

Run by benchmarks/bench.py in the working tree and in the baseline release alike, so it uses only
APIs both have: the uniaxial scene at ``--level``, a plastic state (the sphere compressed 5 %
along z, every point yielding), and the parts of one iteration of solver.newton: the residual and
tangent evaluation, the free-dof slice and the tree's linear solve. "factorisation" is SuperLU's
LU of the same matrix as v0.1.0 makes it (the yardstick of the issue's target); "solve" is the
tree's own solver (a numeric refactorisation for the LDL^T). Times are medians of
``--repeat`` in-process repetitions (seconds of wall time, or with ``--clock cpu`` of the
process's CPU time).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

CLOCK = time.perf_counter


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = CLOCK()
        fn()
        times.append(CLOCK() - t)
    return float(np.median(times))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--level", type=int, required=True)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scene", type=Path, required=True)
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="cpu: this process's CPU time (time.process_time), for a loaded machine")
    args = ap.parse_args(argv)
    global CLOCK
    CLOCK = time.process_time if args.clock == "cpu" else time.perf_counter

    import scipy.sparse.linalg as spla

    from powdercompact.runner.build import build_model
    from powdercompact.scene import Scene, load_scene
    from powdercompact.solver import linear

    data = load_scene(args.scene).to_dict()
    data["mesh"]["level"] = args.level
    model = build_model(Scene.model_validate(data))
    system = model.system
    u = np.zeros(system.n_dofs)
    u[1::2] = -0.05 * model.mesh.nodes[:, 1]
    state = system.initial_state()
    free = np.ones(system.n_dofs, dtype=bool)
    free[model.base.dofs] = False
    f, K, _ = system.evaluate(u, state)
    Kf = K[free][:, free]
    # The tree's own solver (v0.1.0: SuperLU; later: LDL^T reusing its symbolic factorisation).
    solver = linear.default_solver() if hasattr(linear, "default_solver") else linear.SuperLU()
    solver.solve(Kf, -f[free])

    def iteration():
        f, K, _ = system.evaluate(u, state)
        solver.solve(K[free][:, free], -f[free])

    out = {
        "level": args.level,
        "unknowns": int(free.sum()),
        "evaluation": median_time(lambda: system.evaluate(u, state), args.repeat),
        "factorisation": median_time(
            lambda: spla.splu(Kf.tocsc(), permc_spec="MMD_AT_PLUS_A"), args.repeat),
        "iteration": median_time(iteration, args.repeat),
        "solver": type(solver).__name__,
        "solve": median_time(lambda: solver.solve(Kf, -f[free]), args.repeat),
        "asymmetry": float(abs(Kf - Kf.T).max() / abs(Kf).max()),
        "clock": args.clock,
        "pid": os.getpid(),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
