"""The [accuracy] table (issue 13): a scene asks for a relative error and gets the cheapest
discretisation the calibration says meets it; run.json states the choice.

The selection is tested on a small calibration written here (its numbers are inputs of the
test, not results); the shipped calibration is checked for what it must hold, and the slow test
runs a scene with ``target = 0.02`` against the shipped calibration's extrapolated values.
"""

from __future__ import annotations

import json

import pytest

import powdercompact.calibration as cal
from powdercompact.scene import Scene, SceneError

KNOBS = {"grading": 4.0, "max_increment": 0.01, "tolerance": 1e-8}


def cand(element, pressure, level, error, unc, time, **kw):
    return {"element": element, "pressure": pressure, "level": level, **KNOBS, **kw,
            "status": "completed", "role": "mesh", "error": error, "error_uncertainty": unc,
            "wall_time_s": time, "factorisations": 10 * level, "cells": 12 * 4**level}


@pytest.fixture
def calibration(tmp_path, monkeypatch):
    data = {"paths": {"uniaxial": {"ladder": "test ladder", "candidates": [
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
