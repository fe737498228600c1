"""Validation against the paper's sections 4.2-4.3: isostatic and closed-die compaction.

Paper (Ogbonna & Fleck 1995, 4.3.1): isostatic straining has its minimum pz_bar/sigma_y = 1.92
at about -Ez = 0.10; closed die about 13 % lower at about -Ez = 0.30; (4.2.1) isostatic Ar > Az
throughout, closed die Ar < Az below density 0.8 and Ar > Az above. Bounds from issue 5: 1.92
within 5 % at -Ez = 0.10 +- 0.03; 13 % within 4 points at -Ez = 0.30 +- 0.07; crossing at
0.8 +- 0.03. Runs at the default mesh (level 3, Q4/P0, finite strain).

The minimum is taken on the running median of 5 increments (studies.report.pz_minimum): the
node-by-node contact growth puts a saw-tooth on pz_bar (docs/theory.md, section 9). Where we
disagree with the paper the test says so with a strict xfail, so that it fails loudly if the
disagreement ever goes away; docs/validation.md gives the evidence.
"""

from pathlib import Path

import numpy as np
import pytest

import powdercompact
from powdercompact.scene import Scene, load_scene
from powdercompact.studies.report import pz_minimum

SCENES = Path(__file__).parents[1] / "examples" / "scenes"


def _run(name, to_Ez):
    data = load_scene(SCENES / f"{name}.toml").to_dict()
    data["output"] = {"vtk_at_Ez": [], "vtk_at_density": []}
    data["load"]["stage"] = [{"kind": name, "to_Ez": to_Ez}]
    return powdercompact.run(Scene.model_validate(data)).columns


@pytest.fixture(scope="module")
def isostatic():
    return _run("isostatic", -0.13)  # density 0.985: past the minimum


@pytest.fixture(scope="module")
def closed_die():
    return _run("closed_die", -0.40)  # density 0.995


def test_isostatic_minimum_lies_at_ten_percent_strain(isostatic):
    pz, at, turned = pz_minimum(isostatic)
    assert turned, "pz_bar must turn up again (geometric hardening, sec. 4.3.1)"
    assert at == pytest.approx(0.10, abs=0.03)


@pytest.mark.xfail(strict=True, reason="we get 1.80 at level 3 (6 % below 1.92) with a measured "
                   "between nodes from the gap; 1.93 with a snapped to the last node in "
                   "contact (docs/validation.md)")
def test_isostatic_minimum_is_1_92(isostatic):
    pz, _, _ = pz_minimum(isostatic)
    assert pz == pytest.approx(1.92, rel=0.05)


def test_closed_die_minimum_lies_at_thirty_percent_strain(closed_die):
    pz, at, turned = pz_minimum(closed_die)
    assert turned
    assert at == pytest.approx(0.30, abs=0.07)


def test_closed_die_minimum_is_below_the_isostatic_one(isostatic, closed_die):
    assert pz_minimum(closed_die)[0] < pz_minimum(isostatic)[0]


def test_closed_die_minimum_is_13_percent_lower(isostatic, closed_die):
    """10.9 % measured at level 3 (1.60 against 1.80)."""
    drop = 1 - pz_minimum(closed_die)[0] / pz_minimum(isostatic)[0]
    assert drop == pytest.approx(0.13, abs=0.04)


def test_isostatic_radial_contact_exceeds_the_axial_one_throughout(isostatic):
    started = isostatic["density"] > 0.68
    assert np.all(isostatic["Ar_A0"][started] > isostatic["Az_A0"][started])


def test_closed_die_contact_areas_cross_at_density_0_8(closed_die):
    d, ratio = closed_die["density"], closed_die["Ar_A0"] / closed_die["Az_A0"]
    started = d > 0.68
    crossing = d[started][np.argmax(ratio[started] > 1.0)]
    assert np.all(ratio[started][d[started] < crossing] <= 1.0)
    assert crossing == pytest.approx(0.80, abs=0.03)
