"""Contact events treated implicitly (``[stepping] contact_events = "implicit"``): a node that
touches a wall within a step is held at the step's end, as backward Euler treats the step,
instead of the step being shortened to land on the touch (docs/theory.md section 8).

Reference: frictionless contact of a linear elastic body is path-independent (the state at a
wall position is the unique solution of that contact problem), so both treatments must reach
the same state at the same wall position, to the Newton tolerance.
"""

import numpy as np
import pytest

import powdercompact.driver as driver_module
from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import Driver
from powdercompact.loadpaths import Uniaxial, stop_rule
from powdercompact.materials import LinearElastic
from powdercompact.mesh import QuarterDisk
from powdercompact.scene import Scene
from powdercompact.scene.stepping import Stepping
from powdercompact.solver.active_set import solve_with_contact
from powdercompact.solver.stepping import StepOptions

E, NU = 1000.0, 0.3


def _elastic_run(events):
    """An elastic sphere on a rigid flat (Hertz's problem, small strain) to Ez = -0.01."""
    model = UnitCellModel(QuarterDisk(level=3, grading=20.0), LinearElastic(E, NU),
                          walls=("top",), strain="small", pressure="none")
    driver = Driver(model, stepping=StepOptions(initial=1e-3, max=2e-3, contact_events=events))
    rows = []
    driver.observers.append(lambda inc: rows.append(inc.measures))
    driver.run(Uniaxial(), stop_rule(to_Ez=-0.01))
    return driver, rows[-1]


@pytest.fixture(scope="module")
def both():
    return {mode: _elastic_run(mode) for mode in ("land", "implicit")}


def test_an_elastic_contact_ends_where_landing_ends_it(both):
    (_, land), (_, implicit) = both["land"], both["implicit"]
    assert implicit["Ez"] == pytest.approx(land["Ez"], abs=1e-12)
    # Newton tolerance 1e-8 on the residual: the reactions agree to about that
    assert implicit["Lz"] == pytest.approx(land["Lz"], rel=1e-7), (implicit["Lz"], land["Lz"])
    assert implicit["a_R0"] == pytest.approx(land["a_R0"], rel=1e-7)


def test_implicit_events_shorten_no_step(both):
    """Landing costs each node arrival a refused step and its search; implicitly every attempt
    converges and is committed."""
    (land, _), (implicit, _) = both["land"], both["implicit"]
    assert implicit.counts.attempts == implicit.cell.step, (implicit.counts, implicit.cell.step)
    assert land.counts.attempts > land.cell.step, (land.counts, land.cell.step)
    assert implicit.counts.factorisations < land.counts.factorisations, (
        f"factorisations: implicit {implicit.counts.factorisations}, "
        f"land {land.counts.factorisations}")


def _next_step(driver, drop):
    """The converged increment of the driver's cell with its top wall ``drop`` lower, through
    the loop of Newton runs (semismooth False) and through the semi-smooth Newton (True)."""
    m, c = driver.model, driver.cell
    wall = m.walls["top"]
    wall.position = c.positions["top"] - drop
    out = {}
    for semismooth in (False, True):
        out[semismooth] = solve_with_contact(m.system, c.u, c.material, m.base, [wall],
                                             {"top": c.active["top"]},
                                             newton_options=driver.newton,
                                             start=driver.predictor, semismooth=semismooth)
        assert out[semismooth].converged, out[semismooth].message
    return out[False], out[True]


def test_the_semismooth_newton_holds_arrivals_within_one_run():
    """Semi-smooth Newton (docs/theory.md section 8): a node that a correction would put into
    the wall is held before the step is taken, so an increment with arrivals takes one Newton
    run where holding them once the run has converged takes two. Elastic, so the state at a
    wall position is unique (Hertz's problem): the same state either way, to the 1e-8 residual
    tolerance. The arrival costs the semi-smooth run one more linear solve of the predictor
    and no evaluation, the loop a second run (its predictor and an evaluation)."""
    driver, _ = _elastic_run("implicit")
    loop, semi = _next_step(driver, 2e-3)
    assert len(semi.active["top"]) > len(driver.cell.active["top"])  # the step has arrivals
    assert np.array_equal(semi.active["top"], loop.active["top"])
    assert np.abs(semi.u - loop.u).max() <= 1e-9 * np.abs(loop.u).max()
    assert (semi.counts.newton_runs, loop.counts.newton_runs) == (1, 2)
    assert (semi.counts.factorisations, semi.counts.evaluations) == (2, 1), semi.counts
    assert (loop.counts.factorisations, loop.counts.evaluations) == (2, 2), loop.counts


def test_many_arrivals_in_one_increment_converge_without_a_restart():
    """A flat pressed 0.02 R0 into the sphere in one increment from first touch: nine
    surface nodes of level 3 arrive at once (a flat punch on a curved block). The
    semi-smooth Newton holds them all within its one run; the loop of runs needs a run per
    change of the set. Same elastic state both ways."""
    model = UnitCellModel(QuarterDisk(level=3, grading=20.0), LinearElastic(E, NU),
                          walls=("top",), strain="small", pressure="none")
    driver = Driver(model)
    loop, semi = _next_step(driver, 2e-2)
    assert len(semi.active["top"]) == 9, len(semi.active["top"])
    assert np.array_equal(semi.active["top"], loop.active["top"])
    assert np.abs(semi.u - loop.u).max() <= 1e-9 * np.abs(loop.u).max()
    assert semi.counts.newton_runs == 1 and loop.counts.newton_runs >= 3, (semi.counts,
                                                                           loop.counts)
    assert semi.counts.evaluations < loop.counts.evaluations, (semi.counts, loop.counts)
    assert semi.counts.factorisations <= loop.counts.factorisations, (semi.counts, loop.counts)


@pytest.mark.parametrize("events, semismooth", [("implicit", True), ("land", False)])
def test_only_implicit_events_take_the_semismooth_newton(monkeypatch, events, semismooth):
    """Landing must see each arrival as a node that entered the wall (to shorten the step onto
    it), so only the implicit treatment holds arrivals inside the Newton iteration."""
    seen = []
    real = driver_module.solve_with_contact

    def spy(*args, **kwargs):
        seen.append(kwargs["semismooth"])
        return real(*args, **kwargs)

    monkeypatch.setattr(driver_module, "solve_with_contact", spy)
    _elastic_run(events)
    assert seen and set(seen) == {semismooth}


def test_the_scene_key_names_what_is_allowed():
    base = {"geometry": {"kind": "sphere"}, "material": {"model": "j2"},
            "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]}}
    # the sphere's default (scene.model.SPHERE_DEFAULTS); the table's own for other geometries
    assert Scene.model_validate(base).stepping.contact_events == "implicit"
    assert Stepping().contact_events == "land"
    with pytest.raises(ValueError, match="contact_events") as err:
        Scene.model_validate({**base, "stepping": {"contact_events": "penalty"}})
    assert "implicit" in str(err.value) and "land" in str(err.value)


def test_the_semismooth_newton_costs_nothing_in_a_step_where_none_arrive(both):
    """The semi-smooth Newton checks every correction for arrivals (solver.active_set.ActiveSet)
    and solves again only when one arrives: in a step where none does, the run costs exactly
    what the plain run costs, the same factorisations, evaluations and Newton runs, one
    factorisation per residual (the predictor's and one per correction)."""
    driver, _ = both["implicit"]
    m, c = driver.model, driver.cell
    wall = m.walls["top"]
    keep = wall.position
    try:
        wall.position = c.positions["top"] - 1e-7  # far too small a step for an arrival
        out = {semi: solve_with_contact(m.system, c.u, c.material, m.base, [wall],
                                        {"top": c.active["top"]}, newton_options=driver.newton,
                                        start=driver.predictor, semismooth=semi)
               for semi in (False, True)}
    finally:
        wall.position = keep
    for res in out.values():
        assert res.converged, res.message
        assert np.array_equal(res.active["top"], c.active["top"])  # nobody arrived
    assert out[True].counts == out[False].counts, (out[True].counts, out[False].counts)
    assert out[True].counts.newton_runs == 1
    assert out[True].counts.factorisations == len(out[True].residuals)
