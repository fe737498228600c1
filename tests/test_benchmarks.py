"""Benchmarks (run with `make bench`): whole runs timed by pytest-benchmark, not asserted.

The speed target of issue 4: the default uniaxial scene to H/R0 = 0.6 in under 20 s on this
2-core machine; the figure, increments and Newton iterations go into the benchmark's extra_info.
"""

from pathlib import Path

import numpy as np
import pytest

import powdercompact
from powdercompact.scene import Scene, load_scene

SCENES = Path(__file__).parents[1] / "examples" / "scenes"


def _uniaxial(level, H_R0=0.6):
    data = load_scene(SCENES / "uniaxial.toml").to_dict()
    data["output"] = {"vtk_at_Ez": []}
    data["mesh"]["level"] = level
    data["load"]["stage"][0]["to_Ez"] = float(np.log(H_R0))
    return Scene.model_validate(data)


@pytest.mark.benchmark
@pytest.mark.parametrize("level", [2, 3])
def test_uniaxial_to_H_06(benchmark, level):
    scene = _uniaxial(level)
    history = benchmark.pedantic(powdercompact.run, args=(scene,), rounds=1, iterations=1)
    info = history.info
    benchmark.extra_info.update(level=level, increments=info.get("increments"),
                                newton_iterations=info.get("iterations"),
                                pz_sy_final=float(history.columns["pz_sy"][-1]))
    assert history.columns["H_R0"][-1] == pytest.approx(0.6, rel=1e-9)
