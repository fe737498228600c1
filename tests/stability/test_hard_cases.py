"""The hard-case suite: set-ups at the edge of what the solver must handle, each asserting its
accuracy against a stated reference, not only that it ran.

References: closed-form homogeneous solutions (a block between frictionless walls: uniaxial
stress Sz = sigma_y once plastic, plane strain 2 sigma_y / sqrt(3)); the contact conditions
(g = 0 on the active set); Newton's tolerance (two tolerances agree to it); the unload rule
(every wall load below 1e-6 of its peak); the landing tolerances (1e-9 on strains and density,
powdercompact.solver.landing); the paper's claims (sec. 4.2: isostatic Sm above closed-die Sm at
equal density); and the default-step runs of the same scene. The long ones (level 1 to high
density, step cap, quadratic elements) are marked slow; the default part runs in about 30 s of
CPU.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import Driver
from powdercompact.loadpaths import Uniaxial, stop_rule
from powdercompact.materials import LinearElastic
from powdercompact.mesh import QuarterDisk
from powdercompact.runner import run_scene
from powdercompact.scene import Scene
from powdercompact.solver.landing import EXACT_TOL
from powdercompact.solver.stepping import StepOptions

BLOCK = {"kind": "rectangle", "width": 1.0, "height": 1.0}


def run(stages, **tables):
    return run_scene(Scene.model_validate({**tables, "load": {"stage": stages}}))


# -- material edge cases on a homogeneous block (closed-form reference) ---------------------

def test_nu_04999_mixed_element_flows_at_the_plane_strain_limit():
    """Q4/P0 at nu = 0.4999, plane-strain block: Sz = 2 sigma_y / sqrt(3) once plastic (plane
    strain J2, incompressible flow), to 1e-3 (the elastic compressibility at nu = 0.4999 moves
    it by 1e-4)."""
    h = run([{"kind": "uniaxial", "to_Ez": -0.02}],
            geometry={**BLOCK, "section": "plane_strain"}, mesh={"nx": 2, "ny": 2},
            material={"nu": 0.4999})
    assert h.status == "completed"
    assert h["Sz_sy"][-1] == pytest.approx(2 / math.sqrt(3), rel=1e-3)


@pytest.mark.parametrize("E", [100.0, 1e4], ids=["yield-strain-1e-2", "yield-strain-1e-4"])
def test_yield_strain_extremes_flow_at_sigma_y(E):
    """Axisymmetric block (a cylinder between frictionless walls), uniaxial stress: once
    plastic the Kirchhoff stress is sigma_y (J2 on the Kirchhoff stress, exponential map), so the
    Cauchy Sz = sigma_y / J with J = exp(-(1 - 2 nu) sigma_y / E) (Hencky volumetric strain of
    uniaxial stress): 1.004008 at sigma_y / E = 1e-2, 1.00004 at 1e-4; to 1e-6."""
    h = run([{"kind": "uniaxial", "to_Ez": -0.05}],
            geometry={**BLOCK, "section": "axisymmetric"}, mesh={"nx": 2, "ny": 2},
            material={"E": E})
    plastic = -h["Ez"] > 3 / E
    assert plastic.sum() >= 3
    np.testing.assert_allclose(h["Sz_sy"][plastic], math.exp((1 - 2 * 0.3) / E), rtol=1e-6)


# -- contact --------------------------------------------------------------------------------

def test_single_node_first_contact_sits_on_the_wall():
    """The first increments (steps of 1e-6 R0) hold the pole alone; its gap is zero to
    round-off (the contact condition g = 0 on the active set) and it carries the load."""
    model = UnitCellModel(QuarterDisk(level=1), LinearElastic(1000.0, 0.3), walls=("top",))
    seen = []
    driver = Driver(model, stepping=StepOptions(initial=1e-6, max=1e-6),
                    observers=[lambda inc: seen.append((inc.cell.active["top"].copy(),
                                                        inc.cell.u.copy(),
                                                        inc.cell.positions["top"],
                                                        inc.measures["Lz"]))])
    driver.run(Uniaxial(), stop_rule(to_Ez=-3e-6))
    pole = model.surface[-1]
    for active, u, H, Lz in seen:
        assert list(active) == [pole]
        z = model.mesh.nodes[pole, 1] + u[2 * pole + 1]
        assert abs(z - H) <= 1e-12
        assert Lz > 0
    assert len(seen) == 3


# -- solver edge cases ------------------------------------------------------------------------

def test_tolerance_at_the_floor():
    """tolerance = 1e-10, the floor of docs/scene.md, converges and agrees with the default
    1e-8 to about the looser tolerance (Sz to 1e-6)."""
    stages = [{"kind": "uniaxial", "to_Ez": -0.01}]
    tight = run(stages, mesh={"level": 0}, stepping={"tolerance": 1e-10})
    loose = run(stages, mesh={"level": 0})
    assert tight.status == loose.status == "completed"
    assert tight["Ez"][-1] == pytest.approx(-0.01, abs=EXACT_TOL)
    assert tight["Sz_sy"][-1] == pytest.approx(loose["Sz_sy"][-1], rel=1e-6)


def test_unload_release_and_recontact():
    """Closed die to -0.03, unload, closed die on to -0.05: the release leaves every wall load
    below 1e-6 of its peak (the unload rule), the reload re-contacts and lands on its target,
    and ends on the monotonic run to -0.05 (elastic unloading and reloading rejoin the
    monotonic path once plastic flow resumes): measured 1.2e-6 apart on level 0 unrefined with
    landed events, asserted 1e-4. (How near the reload comes depends on the contact set it
    regrows: 0.07 % with implicit events on that mesh, 0.2-0.3 % with surface x 8 and 1.7 % on
    the default level 1 with surface x 8, the reload 0.02 past the unloading point.)"""
    coarse = {"mesh": {"level": 0, "surface_refinement": 1},
              "stepping": {"contact_events": "land"}}
    mono = run([{"kind": "closed_die", "to_Ez": -0.05}], **coarse)
    h = run([{"kind": "closed_die", "to_Ez": -0.03}, {"kind": "unload"},
             {"kind": "closed_die", "to_Ez": -0.05}], **coarse)
    peak = max(h.stage(1)["Sz_sy"][-1], 1e-300)
    released = h.stage(2)
    assert abs(released["Sz_sy"][-1]) <= 1e-6 * peak
    assert abs(released["Sr_sy"][-1]) <= 1e-6 * max(h.stage(1)["Sr_sy"][-1], 1e-300)
    reload = h.stage(3)
    assert reload["Ez"][-1] == pytest.approx(-0.05, abs=EXACT_TOL)
    assert reload["Sz_sy"][-1] == pytest.approx(mono["Sz_sy"][-1], rel=1e-4)


def test_isostatic_unload_then_proportional():
    """isostatic -> unload -> proportional (psi = 1.15 pi): the release as above, the last
    stage lands on its density (1e-9) and re-yields (its Sm passes the precompact's)."""
    h = run([{"kind": "isostatic", "to_density": 0.67}, {"kind": "unload"},
             {"kind": "proportional", "psi_pi": 1.15, "to_density": 0.675}],
            mesh={"level": 0})
    assert h.status == "completed"
    pre, rel, last = h.stage(1), h.stage(2), h.stage(3)
    assert pre["density"][-1] == pytest.approx(0.67, abs=EXACT_TOL)
    assert abs(rel["Sm_sy"][-1]) <= 1e-6 * pre["Sm_sy"][-1]
    assert last["density"][-1] == pytest.approx(0.675, abs=EXACT_TOL)
    assert last["S_sy"][-1] != pytest.approx(0.0, abs=1e-3)  # a deviatoric path, not isostatic


# -- long ones --------------------------------------------------------------------------------

@pytest.mark.slow
def test_step_cap_ten_times_the_default_gives_the_same_answer():
    """max_increment = 0.1 (10x the default 0.01), closed die level 1 unrefined with landed
    events to Ez = -0.2: Sz within 1 % of the default cap's run (measured 0.727 vs 0.721,
    0.84 %; the landed contact events still shorten the steps where nodes touch). With the
    sphere's default surface x 8 and implicit events, which do not shorten them, the two are
    1.6 % apart (0.7443 against 0.7563)."""
    stages = [{"kind": "closed_die", "to_Ez": -0.2}]
    coarse = {"level": 1, "surface_refinement": 1}
    default = run(stages, mesh=coarse, stepping={"contact_events": "land"})
    capped = run(stages, mesh=coarse, stepping={"max_increment": 0.1, "contact_events": "land"})
    assert capped["Sz_sy"][-1] == pytest.approx(default["Sz_sy"][-1], rel=0.01)


@pytest.mark.slow
def test_isostatic_and_closed_die_to_density_097():
    """Both land on 0.97 (1e-9); isostatic Sm above closed-die Sm at equal density (paper,
    sec. 4.2); Sm/sigma_y as recorded on level 1 unrefined with landed events (1.316, 1.306),
    to 2 % (with the surface x 8 the isostatic one is 1.577: near full density Sm rises
    steeply, and the meshed particle's volume, by which the density is read, is another)."""
    coarse = {"mesh": {"level": 1, "surface_refinement": 1},
              "stepping": {"contact_events": "land"}}
    iso = run([{"kind": "isostatic", "to_density": 0.97}], **coarse)
    die = run([{"kind": "closed_die", "to_density": 0.97}], **coarse)
    for h in (iso, die):
        assert h["density"][-1] == pytest.approx(0.97, abs=EXACT_TOL)
    assert iso["Sm_sy"][-1] > die["Sm_sy"][-1]
    assert iso["Sm_sy"][-1] == pytest.approx(1.316, rel=0.02)
    assert die["Sm_sy"][-1] == pytest.approx(1.306, rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("element, pressure, rel", [
    pytest.param("Q9", "P1", 0.02, marks=pytest.mark.xfail(
        strict=True, raises=AssertionError,
        reason="Q9/P1 2.052, +2.1 % over the level-4 value, since the line search takes a new "
               "contact set's step whole (2.021, +0.6 %, while it left holds unmet)")),
    ("T6", "P0", 0.10)])
def test_quadratic_mixed_elements_under_finite_strain_contact(element, pressure, rel):
    """Uniaxial finite strain to Ez = -0.1 on level 1: pz/sigma_y (running median of 5) at the
    end against level 4 Q4/P0, 2.009 (docs/performance.md). Measured with this version: Q9/P1
    2.052 (+2.1 %: outside its 2 %, a strict xfail), T6/P0 1.832 (8.8 %: first-order pressure
    on 2 triangles per quad cell)."""
    from powdercompact.paper.report.common import _median5

    h = run([{"kind": "uniaxial", "to_Ez": -0.1}],
            mesh={"level": 1, "element": element, "pressure": pressure})
    pz = h["pz_sy"][np.isfinite(h["pz_sy"])]
    assert _median5(pz)[-1] == pytest.approx(2.009, rel=rel)


@pytest.mark.slow
def test_the_smooth_closed_die_precompact_unloads():
    """Closed die to density 0.8 on the `paper --smooth` discretisation, then unloaded to zero
    load: the unload must reach 1e-6 of the peak as on every other mesh (about 2 min). It
    stopped at Ez = -0.1821 ('contact active set did not settle in 30 changes', the smooth full
    run of docs/validation.md) while the line search shortened a new contact set's step onto
    its targets; it unloads since that step is taken whole."""
    from powdercompact.scene import Scene

    scene = Scene.model_validate({
        "mesh": {"level": 3, "surface_refinement": 8},
        "stepping": {"contact_events": "implicit"},
        "load": {"stage": [{"kind": "closed_die", "to_density": 0.8}, {"kind": "unload"}]}})
    h = run_scene(scene)
    assert h.status == "completed", h.info.get("message")
    released = h.stage(2)
    assert abs(released["Sz_sy"][-1]) <= 1e-6 * h.stage(1)["Sz_sy"][-1]
