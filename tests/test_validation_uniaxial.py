"""Validation against the paper's section 4.1: uniaxial compression (Sr = 0) of the sphere.

Paper (Ogbonna & Fleck 1995, 4.1.1-4.1.2): for -Ez > 0.003 pz/sigma_y falls from about 3
towards 1; Sz/sigma_y rises from 0 towards 1; R/R0 ~ 1 for -Ez < 0.1. Run at the default mesh of
examples/scenes/uniaxial.toml (level 3, Q4/P0, finite strain) to Ez = -0.5.

The node-by-node growth of the contact (docs/theory.md, section 9) puts a saw-tooth of about
+-10 % on pz at the increment level, so "falls monotonically" is checked on the strains the
paper's figure is read at (0.05, 0.1, 0.2, 0.3, 0.4, 0.5), not increment by increment.
"""

from pathlib import Path

import numpy as np
import pytest

import powdercompact
from powdercompact.scene import load_scene

SCENE = Path(__file__).parents[1] / "examples" / "scenes" / "uniaxial.toml"


@pytest.fixture(scope="module")
def history():
    scene = load_scene(SCENE)
    data = scene.to_dict()
    data["output"] = {"vtk_at_Ez": []}  # the columns only: nothing written
    from powdercompact.scene import Scene

    return powdercompact.run(Scene.model_validate(data)).columns


def _at(h, strain, key):
    """The value at -Ez = strain, interpolated linearly between the two increments around it."""
    return float(np.interp(strain, -h["Ez"], h[key]))


def test_reaches_the_target_strain(history):
    assert history["Ez"][-1] == pytest.approx(-0.5, abs=1e-12)


def test_contact_pressure_near_3_at_one_percent(history):
    """pz/sigma_y ~ 3 at -Ez = 0.01 (paper 4.1.2)."""
    assert _at(history, 0.01, "pz_sy") == pytest.approx(3.0, rel=0.10)
    window = (-history["Ez"] >= 0.005) & (-history["Ez"] <= 0.015)
    assert history["pz_sy"][window].min() > 2.0  # the saw-tooth band measured: 2.04-3.21
    assert history["pz_sy"][window].max() < 3.4


def test_contact_pressure_falls_towards_one(history):
    """pz/sigma_y falls beyond -Ez = 0.05 towards 1 (paper 4.1.2)."""
    strains = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5]
    pz = [_at(history, s, "pz_sy") for s in strains]
    assert all(b < a for a, b in zip(pz, pz[1:], strict=False)), pz
    assert 1.0 < pz[-1] < 1.5  # 1.39 measured at -Ez = 0.5: still above 1, as in Fig. 6a


def test_macroscopic_stress_rises_towards_one(history):
    """Sz/sigma_y rises from 0 towards 1 (paper 4.1.2): 0.745 measured at -Ez = 0.5."""
    sz = [_at(history, s, "Sz_sy") for s in (0.01, 0.05, 0.1, 0.2, 0.3, 0.5)]
    assert all(b > a for a, b in zip(sz, sz[1:], strict=False)), sz
    assert 0.6 < sz[-1] < 1.0


def test_mid_section_radius_stays_at_r0_below_ten_percent(history):
    """R/R0 stays within 1 % of 1 for -Ez < 0.1 (paper 4.1.1); 0.17 % measured."""
    small = -history["Ez"] < 0.1
    assert np.abs(history["R_R0"][small] - 1.0).max() < 0.01
    assert history["R_R0"][-1] > 1.05  # and bulges beyond (1.13 at -Ez = 0.5)
