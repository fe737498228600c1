"""Verification of the rigid frictionless walls (issue 4): Hertz, upsetting, unloading.

Each test states its reference: Hertz (Johnson 1985, eq. 4.22 with a rigid flat), the
homogeneous upsetting of a perfectly plastic cylinder, and the zero-load point of an unloading.
"""

import numpy as np
import pytest

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import Driver
from powdercompact.loadpaths import Isostatic, Uniaxial, Unload, stop_rule
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh import QuarterDisk, Rectangle
from powdercompact.observers.fields import cauchy_stress, current_weights
from powdercompact.solver.stepping import StepOptions

E, NU, SY = 1000.0, 0.3, 1.0


def _run(model, stages, stepping=None):
    rows = []
    driver = Driver(model, stepping=stepping, observers=[lambda inc: rows.append(inc.measures)])
    for path, stop in stages:
        driver.run(path, stop)
    return driver, rows


def test_hertz_contact_radius_follows_the_load():
    """a^3 = 3 P R0 / (4 E*), 1/E* = (1 - nu^2)/E, for 0.03 <= a/R0 <= 0.1, within 3 %.

    Elastic sphere between rigid flats (one contact of the quadrant), small strain. The mesh is
    graded strongly to the pole (level 4, grading 40: pole edge 0.0025 R0) so that the contact
    holds 5-20 surface nodes; a is measured between nodes from the gap (measures_2d.contact_extent).
    """
    model = UnitCellModel(QuarterDisk(level=4, grading=40.0), LinearElastic(E, NU),
                          walls=("top",), strain="small", pressure="none")
    _, rows = _run(model, [(Uniaxial(), stop_rule(to_Ez=-0.012))],
                   StepOptions(initial=2e-4, max=5e-4))
    e_star = E / (1 - NU**2)
    a = np.array([r["a_R0"] for r in rows])
    a_hertz = np.cbrt(3 * np.array([r["Lz"] for r in rows]) / (4 * e_star))
    window = (a_hertz >= 0.03) & (a_hertz <= 0.1)
    assert window.sum() >= 15
    err = np.abs(a[window] / a_hertz[window] - 1)
    assert err.max() < 0.03, f"largest Hertz error {err.max():.2%}"


def test_upsetting_force_is_sigma_y_times_the_current_area():
    """A perfectly plastic cylinder between frictionless walls, to half its height:
    the wall force is sigma_y pi R0^2 H0/H at every increment after yield: exact for the
    exponential-map J2 (Kirchhoff tau_zz = -sigma_y on the area pi R0^2 J H0/H, Cauchy = tau/J).
    Measured 1.1e-8 (4 x 4 Q4/P0, Newton's tolerance 1e-8); bound 1e-7."""
    mesh = Rectangle(1.0, 1.0, 4, 4)
    model = UnitCellModel(mesh, J2(E, NU, SY), walls=("top",), surface="top",
                          axis="left", symmetry="bottom")
    history = []
    driver = Driver(model, observers=[
        lambda inc: history.append((inc.cell.positions["top"], inc.measures["Lz"]))])
    driver.run(Uniaxial(), stop_rule(to_Ez=np.log(0.5)))
    H, L = np.array(history).T
    assert H[-1] == pytest.approx(0.5, rel=1e-9)
    after_yield = H < 1.0 - 2 * SY / E
    assert after_yield.sum() > 10
    rel = L[after_yield] / (SY * np.pi * 1.0 / H[after_yield]) - 1
    assert np.abs(rel).max() < 1e-7


@pytest.fixture(scope="module")
def unloaded():
    """An isostatically compacted sphere (Ez = -0.03) unloaded to zero macroscopic stress; per
    increment the smallest held contact force over the largest (a held node pulling reads < 0)
    and the volume-averaged Cauchy stresses."""
    model = UnitCellModel(QuarterDisk(level=2), J2(E, NU, SY))
    rows, pull = [], []

    def record(inc):
        x = model.mesh.nodes + inc.cell.u.reshape(-1, 2)
        forces = [w.normal_forces(inc.f_int, inc.cell.active[k], x)
                  for k, w in model.walls.items()]
        scale = max(np.abs(f).max(initial=0.0) for f in forces)
        pull.append(min(f.min(initial=np.inf) for f in forces) / scale if scale else 0.0)

    driver = Driver(model, observers=[lambda inc: rows.append(inc.measures), record])
    driver.run(Isostatic(), stop_rule(to_Ez=-0.03))
    peak = {k: len(v) for k, v in driver.cell.active.items()}
    driver.run(Unload(), None)
    return driver, rows, pull, peak


def test_unloading_leaves_no_macroscopic_stress_in_the_body(unloaded):
    """At zero wall load the body is free: the volume averages of sigma_zz and of
    (sigma_rr + sigma_tt)/2 over the cell (the average-stress theorem, which gives Sz and Sr
    from the wall loads) vanish to 1e-6 of the peak Sz, computed from the stress field alone."""
    driver, rows, _, _ = unloaded
    inc = driver.last
    sigma, w = cauchy_stress(inc), current_weights(inc)
    cell = np.pi * rows[-1]["R_R0"] ** 2 * rows[-1]["H_R0"]
    mean_zz = (sigma[..., 1, 1] * w).sum() / cell
    mean_rr = (0.5 * (sigma[..., 0, 0] + sigma[..., 2, 2]) * w).sum() / cell
    peak = max(r["Sz"] for r in rows)
    assert abs(mean_zz) <= 1e-6 * peak and abs(mean_rr) <= 1e-6 * peak
    # Unloading is elastic: the compacted shape springs back by elastic strains only.
    assert 0 < rows[-1]["Ez"] - rows[-2]["Ez"] < 10 * SY / E


def test_unloading_releases_nodes_and_holds_none_in_tension(unloaded):
    """Held nodes never pull (force >= -1e-10 x the largest, ActiveSetOptions.force_tol): a
    tolerance of 20 % reads -0.079 here, never releasing -1. The contacts shrink from 5 top /
    4 lateral nodes at the peak to 1 / 1 at zero load (level 2)."""
    driver, _, pull, peak = unloaded
    assert min(pull) >= -1e-10
    for wall, n in peak.items():
        assert 1 <= len(driver.cell.active[wall]) < n


def test_moving_a_wall_away_opens_the_contact_and_the_run_goes_on(unloaded):
    """After unloading, lift the top wall clear: its contact opens, nothing is singular, and a
    radial stage that drives only the lateral wall carries on (Sz = 0 on an open top wall)."""
    driver, _, _, _ = unloaded
    positions = dict(driver.cell.positions)
    positions["top"] += 0.01
    res = driver.solve_at(positions)
    assert res.converged
    assert len(res.active["top"]) == 0
    driver.commit(positions, res)
    from powdercompact.loadpaths import RadialCompression

    driver.run(RadialCompression(), stop_rule(to_Er=driver.last.measures["Er"] - 0.005))
    assert driver.last.measures["Lr"] > 0
    assert len(driver.cell.active["top"]) == 0
