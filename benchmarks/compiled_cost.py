"""Cost of one residual-and-tangent evaluation: compiled point loops against the numpy forms.

Both systems are built on the same mesh of the uniaxial scene at ``--level`` and evaluated at
the same plastic state (5 % compression along z, every point yielding), interleaved round by
round; prints CPU milliseconds per evaluation (medians) and their ratio as one JSON line, and the
largest relative difference of f and K between the two (round-off: docs/performance.md).

    python benchmarks/compiled_cost.py --level 3 --repeat 21
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.runner.build import build_model
from powdercompact.scene import Scene
from powdercompact.scene.loading import load_scene

SCENE = "examples/scenes/uniaxial.toml"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--level", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=21)
    args = ap.parse_args(argv)
    scene = load_scene(SCENE).to_dict()
    scene["mesh"]["level"] = args.level
    ref = build_model(Scene.model_validate(scene)).system
    mesh = ref.mesh
    systems = {flag: MechanicalSystem(mesh, ref.material, section=ref.geom.section,
                                      strain=ref.kinematics.name, pressure=ref.formulation.name,
                                      fast=flag) for flag in (False, True)}
    u = np.zeros(systems[True].n_dofs)
    u[1::2] = -0.05 * mesh.nodes[:, 1]
    state = systems[True].initial_state()
    (f0, K0, _), (f1, K1, _) = (systems[flag].evaluate(u, state) for flag in (False, True))
    times = {False: [], True: []}
    for _ in range(args.repeat):
        for flag, system in systems.items():
            t = time.process_time()
            system.evaluate(u, state)
            times[flag].append(time.process_time() - t)
    numpy_ms, compiled_ms = (1e3 * float(np.median(times[f])) for f in (False, True))
    print(json.dumps({
        "level": args.level, "unknowns": int(systems[True].n_dofs),
        "numpy_ms": round(numpy_ms, 3), "compiled_ms": round(compiled_ms, 3),
        "ratio": round(numpy_ms / compiled_ms, 2),
        "f_rel_diff": float(np.abs(f1 - f0).max() / np.abs(f0).max()),
        "K_rel_diff": float(abs(K1 - K0).max() / abs(K0).max())}))


if __name__ == "__main__":
    main()
