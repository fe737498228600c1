"""The [accuracy] table (issue 13): a scene asks for a relative error and gets the cheapest
discretisation the calibration says meets it; run.json states the choice.

The selection is tested on a small calibration written here (its numbers are inputs of the
test, not results); the shipped calibration is checked for what it must hold, and the slow test
runs a scene with ``target = 0.02`` against the shipped calibration's extrapolated values.
"""

from __future__ import annotations

import json
import math

import pytest

import powdercompact.calibration as cal
from powdercompact.scene import Scene, SceneError

KNOBS = {"grading": 4.0, "max_increment": 0.01, "tolerance": 1e-8}


# where the test calibrations hold: the default material (E/sigma_y = 1000, nu = 0.3, no
# hardening), finite strain, the plane top wall, read at -Ez = 0.01 and 0.3 (docs/accuracy.md)
DOMAIN = {"geometry": {"kind": "sphere", "section": "axisymmetric"},
          "material": {"model": "j2", "E_sy": [1000.0, 1000.0], "nu": [0.3, 0.3],
                       "hardening_sy": [0.0, 0.0]},
          "kinematics": ["finite"], "walls": {"top": ["plane"]},
          "points": {"Ez=-0.01": {"Ez": -0.01, "density": 0.67, "overlap": 0.01},
                     "Ez=-0.3": {"Ez": -0.3, "density": 0.8, "overlap": 0.26}}}


def cand(element, pressure, level, error, unc, time, **kw):
    return {"element": element, "pressure": pressure, "level": level, **KNOBS, **kw,
            "status": "completed", "role": "mesh", "error": error, "error_uncertainty": unc,
            "wall_time_s": time, "factorisations": 10 * level, "cells": 12 * 4**level}


@pytest.fixture
def calibration(tmp_path, monkeypatch):
    data = {"paths": {"uniaxial": {"ladder": "test ladder", "domain": DOMAIN, "candidates": [
        cand("Q4", "P0", 1, 0.20, 0.01, 2.0), cand("Q4", "P0", 2, 0.05, 0.01, 8.0),
        cand("Q4", "P0", 3, 0.012, 0.005, 40.0), cand("Q9", "P1", 1, 0.030, 0.005, 6.0),
        cand("Q4", "P0", 3, 0.011, 0.005, 30.0, max_increment=0.02),
        {**cand("Q9", "P1", 3, 0.001, 0.001, 1.0), "status": "failed"}]}}}
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(data))
    monkeypatch.setattr(cal, "CALIBRATION_FILE", path)
    return path


def scene(**tables):
    return {"load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.3}]}, **tables}


def test_the_cheapest_discretisation_meeting_the_target_is_chosen(calibration):
    """0.05 (error + uncertainty at most): Q9/P1 level 1 (0.035, 6 s) beats Q4/P0 level 2
    (0.06: misses) and level 3 (slower); a failed run is never chosen however fast."""
    sc = Scene.model_validate(scene(accuracy={"target": 0.05}))
    assert (sc.mesh.element, sc.mesh.pressure, sc.mesh.level) == ("Q9", "P1", 1)
    assert sc.accuracy.choice["estimated_error"] == pytest.approx(0.035)
    tight = Scene.model_validate(scene(accuracy={"target": 0.02}))
    assert (tight.mesh.level, tight.stepping.max_increment) == (3, 0.02)  # 30 s beats 40 s


def test_the_scene_as_run_states_the_choice_and_reads_back_unchanged(calibration):
    sc = Scene.model_validate(scene(accuracy={"target": 0.05}))
    data = sc.to_dict()
    assert data["accuracy"]["choice"]["chosen_element"] == "Q9"
    assert data["accuracy"]["choice"]["calibration"] == "test ladder"
    assert data["mesh"]["element"] == "Q9"
    assert Scene.model_validate(data).to_dict() == data


def test_run_json_states_the_choice_and_the_estimated_error(calibration, tmp_path):
    from powdercompact.runner import run_scene

    data = scene(accuracy={"target": 0.25})  # Q4/P0 level 1: 0.21, the cheapest
    data["load"]["stage"][0]["to_Ez"] = -0.01
    run_scene(Scene.model_validate(data), tmp_path / "run")
    info = json.loads((tmp_path / "run" / "run.json").read_text())
    assert info["accuracy"]["target"] == 0.25
    assert info["accuracy"]["chosen_level"] == 1
    assert info["accuracy"]["estimated_error"] == pytest.approx(0.21)
    assert info["scene"]["mesh"]["level"] == 1


def test_asking_for_both_a_mesh_and_an_accuracy_is_refused_by_name(calibration):
    with pytest.raises(SceneError) as exc:
        Scene.model_validate(scene(accuracy={"target": 0.05}, mesh={"level": 2}))
    assert "[accuracy] target: give either [accuracy] or [mesh], not both" in str(exc.value)


def test_a_target_nothing_meets_names_the_best_there_is(calibration):
    with pytest.raises(SceneError) as exc:
        Scene.model_validate(scene(accuracy={"target": 0.005}))
    msg = str(exc.value)
    assert "[accuracy] target: no calibrated uniaxial discretisation meets 0.005" in msg
    assert "Q4/P0 level 3" in msg and "0.016" in msg


def test_a_chosen_surface_refinement_is_written_into_the_mesh_and_the_choice(tmp_path,
                                                                           monkeypatch):
    """A candidate refined at the surface (``surface_refinement`` 8) is chosen like any other;
    the scene as run has ``[mesh] surface_refinement = 8`` and the choice says so; a candidate
    that does not list the knob (calibrations made before it) is unrefined."""
    data = {"paths": {"uniaxial": {"ladder": "test ladder", "domain": DOMAIN, "candidates": [
        cand("Q4", "P0", 3, 0.05, 0.01, 40.0),
        cand("Q4", "P0", 2, 0.008, 0.004, 90.0, surface_refinement=8)]}}}
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(data))
    monkeypatch.setattr(cal, "CALIBRATION_FILE", path)
    sc = Scene.model_validate(scene(accuracy={"target": 0.02}))
    assert (sc.mesh.level, sc.mesh.surface_refinement) == (2, 8)
    assert sc.to_dict()["mesh"]["surface_refinement"] == 8
    assert sc.accuracy.choice["chosen_surface_refinement"] == 8
    loose = Scene.model_validate(scene(accuracy={"target": 0.1}))
    assert (loose.mesh.level, loose.mesh.surface_refinement) == (3, 1)
    assert loose.accuracy.choice["chosen_surface_refinement"] == 1
    with pytest.raises(SceneError, match="Q4/P0 level 2, surface_refinement 8"):
        Scene.model_validate(scene(accuracy={"target": 0.01}))


def test_a_chosen_implicit_candidate_sets_the_contact_events(tmp_path, monkeypatch):
    """A candidate calibrated with contact events held implicitly is chosen like any other and
    runs so: the scene as run has ``[stepping] contact_events = "implicit"``, the choice says
    so; a scene that fixes the events itself is chosen among those candidates only; a
    candidate that does not list the knob (calibrations made before it) was landed."""
    data = {"paths": {"uniaxial": {"ladder": "test ladder", "domain": DOMAIN, "candidates": [
        cand("Q4", "P0", 3, 0.05, 0.01, 40.0),
        cand("Q4", "P0", 3, 0.008, 0.004, 60.0, surface_refinement=8,
             contact_events="implicit")]}}}
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(data))
    monkeypatch.setattr(cal, "CALIBRATION_FILE", path)
    sc = Scene.model_validate(scene(accuracy={"target": 0.02}))
    assert sc.stepping.contact_events == "implicit"
    assert sc.to_dict()["stepping"]["contact_events"] == "implicit"
    assert sc.accuracy.choice["chosen_contact_events"] == "implicit"
    assert Scene.model_validate(sc.to_dict()).to_dict() == sc.to_dict()
    landed = Scene.model_validate(scene(accuracy={"target": 0.1},
                                        stepping={"contact_events": "land"}))
    assert (landed.mesh.surface_refinement, landed.stepping.contact_events) == (1, "land")
    with pytest.raises(SceneError, match="contact_events implicit"):
        Scene.model_validate(scene(accuracy={"target": 0.005}))


def test_an_explicit_step_cap_restricts_the_choice(calibration):
    sc = Scene.model_validate(scene(accuracy={"target": 0.02},
                                    stepping={"max_increment": 0.01}))
    assert (sc.mesh.level, sc.stepping.max_increment) == (3, 0.01)


@pytest.mark.parametrize(("tables", "words"), [
    ({"accuracy": {"target": 0.0}}, "[accuracy] target"),
    ({"accuracy": {"target": 0.01, "digits": 2}}, "digits"),
])
def test_bad_accuracy_tables_are_refused(calibration, tables, words):
    with pytest.raises(SceneError) as exc:
        Scene.model_validate(scene(**tables))
    assert words in str(exc.value)


def test_an_uncalibrated_path_is_refused(calibration):
    data = {"load": {"stage": [{"kind": "closed_die", "to_Ez": -0.2}]},
            "accuracy": {"target": 0.05}}
    with pytest.raises(SceneError, match=r"no calibration for a closed_die path"):
        Scene.model_validate(data)


# -- the shipped calibration -------------------------------------------------------------------

def shipped():
    return json.loads(cal.CALIBRATION_FILE.read_text(encoding="utf-8"))


def test_the_shipped_calibration_comes_from_a_convergence_study():
    """It names the study's command, holds completed runs of at least two pairs over at least
    four mesh levels of Q4/P0, each with an error and the reference uncertainty."""
    entry = shipped()["paths"]["uniaxial"]
    assert entry["ladder"].startswith("powdercompact convergence examples/scenes/uniaxial.toml")
    done = [c for c in entry["candidates"] if c["status"] == "completed"]
    assert {(c["element"], c["pressure"]) for c in done} >= {("Q4", "P0"), ("Q9", "P1")}
    assert len({c["level"] for c in done if c["pressure"] == "P0"}) >= 4
    assert all(c["error"] >= 0 and c["error_uncertainty"] >= 0 for c in done)
    assert entry["reference"] and entry["points"]


# The shipped calibration (uniaxial to -Ez 0.3 on the compiled core: Q4/P0 levels 1-4 landed and
# implicit, Q4/P0 with surface x8 levels 1-3 landed and implicit, Q9/P1 1-2; docs/accuracy.md)
# has no discretisation estimated within 0.02: per quantity at its point, error plus that
# reference's band, the most accurate, Q4/P0 level 3 with surface x8 (landed), is at 0.0417 at
# pz at -Ez 0.225, whose reference band is 0.0417 (a divergent sequence on the x8 ladder, its
# band three times the last change: the remaining tooth of the contact growing node by node).
# 0.0417 > 0.02, so the scene is refused with that message; strict, so a calibration that
# meets 0.02 makes this test pass and the mark must go.
@pytest.mark.xfail(strict=True, raises=SceneError,
                   reason="no calibrated uniaxial discretisation meets 0.02: the best, Q4/P0 "
                   "level 3 with surface x8, is estimated at 0.0417 (pz at -Ez 0.225)")
@pytest.mark.slow  # one uniaxial run on the chosen mesh: minutes on two shared cores
def test_a_target_of_002_gives_quantities_within_002_of_the_converged_values(tmp_path):
    """The scene asks for 0.02 on the calibrated path and range; every quantity the study
    reads from its history is within 0.02 (relative) of the calibration's Richardson
    extrapolation."""
    _within_target(0.02, tmp_path)


def test_a_target_of_006_gives_quantities_within_006_of_the_converged_values(tmp_path):
    """What the shipped calibration can meet, end to end in the default run: 0.06 picks Q4/P0
    level 1 with surface x4 and implicit events (estimated 0.0474 at pz at -Ez 0.3: its error
    there plus that reference's band, 0.0159; calibrated at 0.58 s, 256 factorisations, where
    the default surface x8 is estimated at 0.0618); run from the scene,
    every quantity is within 0.06 of the extrapolated values, and the largest distance is the
    calibration's measured error (the run is deterministic)."""
    choice, worst = _within_target(0.06, tmp_path)
    assert (choice["chosen_level"], choice["chosen_surface_refinement"],
            choice["chosen_contact_events"]) == (1, 4, "implicit")
    assert max(worst.values()) == pytest.approx(choice["measured_error"], rel=1e-3)


def _within_target(target, tmp_path):
    """(choice, {quantity: relative distance from the calibration's extrapolation}) of a
    uniaxial scene asking for ``target``, its run asserted within it."""
    from powdercompact.runner import run_scene
    from powdercompact.studies.convergence import quantities

    entry = shipped()["paths"]["uniaxial"]
    data = {"load": {"stage": [{"kind": "uniaxial", **entry["stop"]}]},
            "accuracy": {"target": target}}
    sc = Scene.model_validate(data)
    assert sc.accuracy.choice["estimated_error"] <= target
    h = run_scene(sc, tmp_path / "run")
    got = quantities(h.columns, entry["points"])
    worst = {}
    for q, ref in entry["reference"].items():
        worst[q] = abs(got[q] - ref["extrapolated"]) / abs(ref["extrapolated"])
    print(sc.accuracy.choice, worst)
    # a quantity the run did not produce (nan) fails as surely as one too far off
    assert all(math.isfinite(v) and v <= target for v in worst.values()), worst
    return sc.accuracy.choice, worst


def test_the_shipped_calibration_refuses_002_naming_the_best():
    """What the slow test above meets today, checked in the default run: the refusal names
    Q4/P0 level 3 with surface x8 (landed) and its estimated error (0.0417, the shipped
    calibration: comment above)."""
    with pytest.raises(SceneError) as exc:
        Scene.model_validate({"load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.3}]},
                              "accuracy": {"target": 0.02}})
    msg = str(exc.value)
    assert "no calibrated uniaxial discretisation meets 0.02" in msg
    assert "Q4/P0 level 3, surface_refinement 8, grading 4" in msg
    assert "estimated at 0.0417 " in msg


def test_the_shipped_calibration_gives_a_mesh_for_a_loose_target():
    sc = Scene.model_validate({"load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.3}]},
                               "accuracy": {"target": 0.3}})
    assert (sc.mesh.element, sc.mesh.pressure) == ("Q4", "P0")
    assert sc.accuracy.choice["estimated_error"] <= 0.3


# What `check` says the shipped calibration picks for a scene to -Ez 0.3 (every calibrated
# point): 0.3 gives Q4/P0 level 1 with implicit events (0.207 = its error of Sz at -Ez 0.075,
# 0.1974, plus that reference's band, 0.0096; 0.100 s against 0.101 s for the same mesh with
# landed events, estimated 0.205: the cheapest by a millisecond of the machine that made the
# calibration); 0.05 gives level 1 with surface x4 and implicit events (0.0474, 0.58 s), a
# knob run about the default level 1 with surface x8 (estimated 0.0618).
@pytest.mark.parametrize("target, told", [
    ("0.3", "Q4/P0, level 1, grading 4 (chosen for [accuracy] target 0.3: estimated error "
            "0.207, step cap 0.01, tolerance 1e-08, contact events implicit)"),
    ("0.05", "Q4/P0, level 1, grading 4, surface x4 (chosen for [accuracy] target 0.05: "
             "estimated error 0.0474, step cap 0.01, tolerance 1e-08, contact events implicit)")])
def test_check_says_what_the_accuracy_chose(tmp_path, capsys, target, told):
    from powdercompact.cli import main

    path = tmp_path / "acc.toml"
    path.write_text(f'[accuracy]\ntarget = {target}\n[[load.stage]]\nkind = "uniaxial"\n'
                    'to_Ez = -0.3\n')
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert f"mesh       {told}" in out
    assert ("; contact events held implicitly" in out) == ("implicit" in told)
