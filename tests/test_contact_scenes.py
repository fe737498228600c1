"""The contact-measure targets of issue 11 on the example scenes (slow): the wobble, and the
accuracy of pz, Sz and a against their mesh-converged values.

Wobble (powdercompact.studies.wobble; docs/theory.md section 9, "The wobble, measured"): the
largest relative deviation of a history value from a local quadratic fit over -Ez +- 0.025.
Targets (issue 11): uniaxial pz_sy <= 2 %, Sz_sy <= 1 %, a_R0 <= 1 %; isostatic and closed die
Sz_sy and Sm_sy <= 1 % (closed die: a strict xfail since the semi-smooth Newton, NOT_MET).
Each target is checked on the example scene as it stands
(examples/scenes/*.toml, level 3, Q4/P0, its VTK frames landed on) with ``[stepping]
contact_events = "implicit"`` and ``[mesh] surface_refinement`` set to the cheapest refinement
that met it in the measurements of docs/theory.md section 9 ("The wobble against surface
refinement"; made with ``nice python benchmarks/wobble.py --implicit --scene NAME --run K
DIR``), the coarser refinement's measured value saying why it is not cheaper.

Accuracy (powdercompact.studies.contact_accuracy; docs/theory.md section 9, "Accuracy against
the mesh-converged values"): uniaxial pz, Sz and a at -Ez = 0.05, 0.1, 0.2, 0.3, 0.5 on levels
1, 2, 3 at one surface refinement, extrapolated; the target (issue 11) is the level-3 value
within 1 % of the mesh-converged one, asserted on its error band (the grid convergence index),
under a strict xfail where the measured band was wider.
"""

import pytest
from example_runs import example_history

from powdercompact.studies.contact_accuracy import STRAINS, accuracy
from powdercompact.studies.wobble import contact_wobble

# (scene, measure, target, surface refinement run, value measured there, why this refinement);
# every run with [stepping] contact_events = "implicit" (docs/theory.md section 8), which meets
# them at about a quarter of the landed runs' factorisations (x8 uniaxial: 2032 against 7917).
MET = [
    ("uniaxial", "pz_sy", 0.02, 8, 0.0157, "x4: 2.70 %"),
    ("uniaxial", "Sz_sy", 0.01, 8, 0.0065, "x4: 1.22 %"),
    ("uniaxial", "a_R0", 0.01, 4, 0.0093, "x2: 1.78 %"),
    ("isostatic", "Sm_sy", 0.01, 8, 0.0099, "x4: 1.19 %"),
    ("closed_die", "Sz_sy", 0.01, 8, 0.0058, "before the line search's whole step: 1.29 %"),
    ("closed_die", "Sm_sy", 0.01, 8, 0.0071, "before the line search's whole step: 1.11 %"),
]
# The line search takes a new contact set's step onto its targets whole (docs/theory.md,
# "Solver criteria"): the closed die's holds are met and its teeth at x 8 are below 1 % again
# (above); the isostatic Sz's rose from 0.97 % to 1.07 %, over the target. A strict xfail until
# the contact edge moves continuously (issue 27).
NOT_MET = [
    ("isostatic", "Sz_sy", 0.01, 8, 0.0107, "0.97 % before the line search's whole step"),
]


def _not_met(m):
    return pytest.mark.xfail(strict=True, reason=f"measured {m[4]:.2%} against {m[2]:.0%} "
                             f"({m[5]})")


@pytest.mark.slow
@pytest.mark.parametrize("name, measure, target, refinement, measured, why",
                         [pytest.param(*m, id=f"{m[0]}-{m[1]}-x{m[3]}") for m in MET]
                         + [pytest.param(*m, id=f"{m[0]}-{m[1]}-x{m[3]}", marks=_not_met(m))
                            for m in NOT_MET])
def test_wobble_target(name, measure, target, refinement, measured, why, tmp_path_factory):
    columns = example_history(name, tmp_path_factory, refinement, events="implicit")
    w = contact_wobble(columns)[measure]
    assert w <= target, (f"{name} {measure} wobbles by {w:.2%} at surface x{refinement}, "
                         f"events implicit (target {target:.0%}; measured {measured:.2%}; "
                         f"cheaper: {why})")


# The level-3 bands measured on levels 1-3 (same runs as the test makes), per surface
# refinement, column and -Ez; those <= 1 % are asserted, the others under a strict xfail.
BANDS = {
    1: {"pz_sy": (37.6, 19.4, 7.86, 16.0, 0.78), "Sz_sy": (15.5, 20.6, 5.50, 13.7, 4.78),
        "a_R0": (10.4, 6.73, 1.92, 1.29, 2.68)},
    8: {"pz_sy": (0.99, 0.07, 0.88, 1.59, 3.93), "Sz_sy": (0.16, 3.35, 0.48, 1.29, 2.16),
        "a_R0": (0.24, 0.75, 0.34, 0.24, 0.89)},
}


def _cases():
    for k, columns in BANDS.items():
        for column, bands in columns.items():
            for strain, band in zip(STRAINS, bands, strict=True):
                marks = () if band <= 1.0 else pytest.mark.xfail(
                    strict=True, raises=AssertionError,
                    reason=f"band {band:.2f} % measured at level 3, surface x{k}")
                yield pytest.param(k, column, strain, band, marks=marks,
                                   id=f"x{k}-{column}-{strain:g}")


_ladders: dict = {}


def _ladder(k, tmp_path_factory):
    if k not in _ladders:
        _ladders[k] = accuracy([example_history("uniaxial", tmp_path_factory, k, level)
                                for level in (1, 2, 3)])
    return _ladders[k]


@pytest.mark.slow
@pytest.mark.parametrize("refinement, column, strain, measured", list(_cases()))
def test_level_3_within_1_percent_of_the_mesh_converged_value(refinement, column, strain,
                                                              measured, tmp_path_factory):
    row = next(r for r in _ladder(refinement, tmp_path_factory)
               if r["column"] == column and r["strain"] == strain)
    assert row["band"] <= 0.01, (
        f"{column} at -Ez = {strain:g}, surface x{refinement}: levels 1-3 "
        f"{', '.join(f'{v:.4f}' for v in row['values'])} ({row['behaviour']}), extrapolated "
        f"{row['extrapolated']:.4f}; level 3 is {row['distance']:.2%} from it, band "
        f"{row['band']:.2%} (measured {measured:.2f} %)")


# Issue 27's wobble targets on the default scenes as they stand (examples/scenes/*.toml: level
# 1, surface x 8, implicit events), each a strict xfail carrying the value measured with
# `python benchmarks/wobble.py --implicit --scene NAME --level 1 --run 8 DIR` (docs/theory.md
# section 9, "The default's wobble"): no affordable discretisation meets them until the contact
# edge moves continuously (docs/accuracy.md, "The contact edge: what has been measured").
DEFAULT_TARGETS = [
    ("uniaxial", "pz_sy", 0.01, 0.0507), ("uniaxial", "Sz_sy", 0.005, 0.0242),
    ("uniaxial", "a_R0", 0.005, 0.0162),
    ("closed_die", "pz_sy", 0.01, 0.0536), ("closed_die", "Sz_sy", 0.005, 0.0263),
    ("closed_die", "Sm_sy", 0.005, 0.0321), ("closed_die", "a_R0", 0.005, 0.0172),
    ("isostatic", "pz_sy", 0.01, 0.0507), ("isostatic", "Sz_sy", 0.005, 0.0217),
    ("isostatic", "Sm_sy", 0.005, 0.0191), ("isostatic", "a_R0", 0.005, 0.0312),
]


@pytest.mark.slow
@pytest.mark.parametrize("name, measure, target, measured", [
    pytest.param(*t, id=f"{t[0]}-{t[1]}", marks=pytest.mark.xfail(
        strict=True, raises=AssertionError,
        reason=f"measured {t[3]:.2%} against {t[2]:.1%} on the default discretisation"))
    for t in DEFAULT_TARGETS])
def test_the_default_scene_meets_the_wobble_target(name, measure, target, measured,
                                                   tmp_path_factory):
    columns = example_history(name, tmp_path_factory, 8, level=1, events="implicit")
    w = contact_wobble(columns)[measure]
    assert w <= target, (f"{name} {measure} wobbles by {w:.2%} on the default discretisation "
                         f"(target {target:.1%}; measured {measured:.2%})")
