"""Validation against the paper's sections 4.2-4.3: isostatic and closed-die compaction.

Paper (Ogbonna & Fleck 1995, 4.3.1): isostatic straining has its minimum pz_bar/sigma_y = 1.92
at about -Ez = 0.10; closed die about 13 % lower at about -Ez = 0.30; (4.2.1) isostatic Ar > Az
throughout, closed die Ar < Az below density 0.8 and Ar > Az above. Bounds from issue 5: 1.92
within 5 % at -Ez = 0.10 +- 0.03; 13 % within 4 points at -Ez = 0.30 +- 0.07; crossing at
0.8 +- 0.03. Runs at the default discretisation of the example scenes (Q4/P0 level 1, surface
x 8, implicit contact events, finite strain).

The minimum is taken on the running median of 5 increments (paper.report.pz_minimum): the
node-by-node contact growth puts a saw-tooth on pz_bar (docs/theory.md, section 9). Where we
disagree with the paper the test says so with a strict xfail (raises=AssertionError, so a crash
still fails), so that it fails loudly if the disagreement ever goes away; docs/validation.md
gives the evidence. Separately, every value is pinned two-sided to a recorded value of our own
(RECORDED), so that a change of results fails whichever way it goes.
"""

from pathlib import Path

import numpy as np
import pytest

import powdercompact
from powdercompact.paper.report import pz_minimum
from powdercompact.scene import Scene, load_scene

SCENES = Path(__file__).parents[1] / "examples" / "scenes"

# Recorded values of our own (not the paper's), to catch a change of results in either
# direction: examples/scenes/isostatic.toml and closed_die.toml (Q4/P0 level 1, surface x 8,
# implicit events, finite strain) run to Ez = -0.13 and -0.40 (47 and 66 increments), re-recorded
# when the line search began to take a new contact set's step onto its targets whole (a node
# the old step left up to 0.003 R0 off its wall: docs/validation.md; before: closed die 1.694
# at 0.278, drop 0.115, crossing 0.796; level 3 unrefined with landed events before that: 1.799
# at 0.104, 1.602 at 0.320, drop 0.109, crossing 0.793). Bands, each twice a
# permitted drift: pz_bar 1 % (a change of increment sequence may move a quantity at the
# documented strains by 0.5 %); the strain of a minimum +-0.02 (it moves by whole increments,
# the step cap is 0.01); the drop 1 - a/b, with a and b each within 1 %, +-0.018 absolute; the
# Ar/Az crossing density 2 % (the density from the discretised particle volume shifts it by up
# to 1 % at coarse meshes).
BAND, STRAIN_BAND, DROP_BAND, DENSITY_BAND = 0.01, 0.02, 0.018, 0.02
RECORDED = {"isostatic_min": (1.914, 0.107), "closed_die_min": (1.696, 0.305),
            "drop": 0.114, "crossing": 0.794}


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


def test_minima_as_recorded(isostatic, closed_die):
    for name, curve in (("isostatic_min", isostatic), ("closed_die_min", closed_die)):
        pz, at, turned = pz_minimum(curve)
        assert turned, f"{name}: pz_bar must turn up again (geometric hardening, sec. 4.3.1)"
        assert pz == pytest.approx(RECORDED[name][0], rel=BAND), name
        assert at == pytest.approx(RECORDED[name][1], abs=STRAIN_BAND), name
    drop = 1 - pz_minimum(closed_die)[0] / pz_minimum(isostatic)[0]
    assert drop == pytest.approx(RECORDED["drop"], abs=DROP_BAND)


def test_contact_area_crossing_as_recorded(closed_die):
    assert _crossing(closed_die) == pytest.approx(RECORDED["crossing"], rel=DENSITY_BAND)


def test_isostatic_minimum_lies_at_ten_percent_strain(isostatic):
    """Paper 4.3.1: about -Ez = 0.10; bound +-0.03 (issue 5). Met: 0.107."""
    assert pz_minimum(isostatic)[1] == pytest.approx(0.10, abs=0.03)


def test_isostatic_minimum_is_1_92(isostatic):
    """Paper 4.3.1: 1.92; bound 5 % (issue 5). Met: 1.914 (-0.3 %; the level-3 unrefined mesh
    with landed events gave 1.799, -6.3 %: docs/validation.md)."""
    assert pz_minimum(isostatic)[0] == pytest.approx(1.92, rel=0.05)


def test_closed_die_minimum_lies_at_thirty_percent_strain(closed_die):
    """Paper 4.3.1: about -Ez = 0.30; bound +-0.07 (issue 5). Met: 0.305."""
    assert pz_minimum(closed_die)[1] == pytest.approx(0.30, abs=0.07)


def test_closed_die_minimum_is_13_percent_lower(isostatic, closed_die):
    """Paper 4.3.1: about 13 % lower; bound +-4 points (issue 5). Met: 11.4 % (1.696 / 1.914)."""
    drop = 1 - pz_minimum(closed_die)[0] / pz_minimum(isostatic)[0]
    assert drop == pytest.approx(0.13, abs=0.04)


def test_isostatic_radial_contact_exceeds_the_axial_one_throughout(isostatic):
    """Paper 4.2.1: Ar > Az throughout isostatic compaction. Met at every increment past
    density 0.68."""
    started = isostatic["density"] > 0.68
    assert np.all(isostatic["Ar_A0"][started] > isostatic["Az_A0"][started])


def _crossing(closed_die):
    """Density at which Ar/Az first exceeds 1 (closed die); Ar <= Az before it."""
    d, ratio = closed_die["density"], closed_die["Ar_A0"] / closed_die["Az_A0"]
    started = d > 0.68
    crossing = d[started][np.argmax(ratio[started] > 1.0)]
    assert np.all(ratio[started][d[started] < crossing] <= 1.0)
    return crossing


def test_closed_die_contact_areas_cross_at_density_0_8(closed_die):
    """Paper 4.2.1: Ar < Az below density 0.8, Ar > Az above; bound +-0.03 (issue 5). Met:
    0.796."""
    assert _crossing(closed_die) == pytest.approx(0.80, abs=0.03)
