"""The paper's numbers that the saw-tooth disputed, re-measured with smooth contact measures
(issue 11): the example scenes with ``[mesh] surface_refinement = 8`` and ``[stepping]
contact_events = "implicit"``, where every wobble target of tests/test_contact_scenes.py is met
(slow; the runs are shared with those tests within one process).

Paper (Ogbonna & Fleck 1995): 4.3.1, isostatic minimum pz_bar/sigma_y = 1.92 at about
-Ez = 0.10, closed die about 13 % lower at about -Ez = 0.30; 4.1.2, the plane-strain cylinder
settles to almost 2/sqrt(3) at about -Ez = 0.3. Bounds as for the plain mesh
(tests/test_validation_paths.py, tests/test_validation_yield.py): 5 %, +-0.03, 13 +- 4 points,
+-0.07, 3 %. The minimum is the running median of 5 increments, as the report takes it.
docs/validation.md ("The minima and the plane-strain plateau with the surface refined") gives
the values against the surface refinement.
"""

import math

import pytest
from example_runs import example_history

from powdercompact.paper.report import pz_minimum

pytestmark = pytest.mark.slow


def _smooth(name, tmp_path_factory):
    return example_history(name, tmp_path_factory, 8, events="implicit")


def test_isostatic_minimum_is_1_92(tmp_path_factory):
    """Met: 1.893 at -Ez = 0.108 (-1.4 %); the plain mesh's 1.798 (-6.3 %) is not."""
    pz, at, turned = pz_minimum(_smooth("isostatic", tmp_path_factory))
    assert turned
    assert pz == pytest.approx(1.92, rel=0.05), f"minimum {pz:.4f} at -Ez = {at:.3f}"
    assert at == pytest.approx(0.10, abs=0.03), f"minimum {pz:.4f} at -Ez = {at:.3f}"


def test_closed_die_minimum_is_13_percent_lower(tmp_path_factory):
    """Met: 1.679 at -Ez = 0.315, 11.3 % below the isostatic minimum."""
    iso = pz_minimum(_smooth("isostatic", tmp_path_factory))[0]
    pz, at, turned = pz_minimum(_smooth("closed_die", tmp_path_factory))
    assert turned
    drop = 1 - pz / iso
    assert drop == pytest.approx(0.13, abs=0.04), f"{pz:.4f} / {iso:.4f}: {drop:.1%} lower"
    assert at == pytest.approx(0.30, abs=0.07), f"minimum {pz:.4f} at -Ez = {at:.3f}"


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="1.191 at -Ez = 0.3 (+3.1 %) with the smooth measures: the plateau "
                   "(minimum 1.184 at 0.259) lies above 2/sqrt(3); docs/validation.md")
def test_plane_strain_cylinder_settles_near_2_over_sqrt3(tmp_path_factory):
    h = _smooth("cylinder_plane_strain", tmp_path_factory)
    assert -h["Ez"][-1] == pytest.approx(0.3, abs=1e-9)
    pz = float(h["pz_sy"][-1])
    assert pz == pytest.approx(2 / math.sqrt(3), rel=0.03), f"pz at -Ez = 0.3: {pz:.4f}"
