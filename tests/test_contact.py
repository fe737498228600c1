"""Verification of the rigid frictionless walls (issue 4): Hertz, upsetting, unloading.

Each test states its reference: Hertz (Johnson 1985, eq. 4.22 with a rigid flat), the
homogeneous upsetting of a perfectly plastic cylinder, and the zero-load point of an unloading.
"""

import numpy as np
import pytest

from powdercompact.driver import Driver
from powdercompact.loadpaths import Isostatic, Uniaxial, Unload, stop_rule
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh import QuarterDisk, Rectangle
from powdercompact.model import UnitCellModel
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
    holds 5-20 surface nodes; a is measured between nodes from the gap (unitcell.contact_extent).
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
    the wall force is sigma_y pi R0^2 H0/H within 0.5 % at every increment after yield
    (plastic incompressibility, homogeneous uniaxial stress)."""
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
    assert np.abs(rel).max() < 5e-3


@pytest.fixture(scope="module")
def unloaded():
    """An isostatically compacted sphere (Ez = -0.03) unloaded to zero macroscopic stress."""
    model = UnitCellModel(QuarterDisk(level=2), J2(E, NU, SY))
    driver, rows = _run(model, [(Isostatic(), stop_rule(to_Ez=-0.03)), (Unload(), None)])
    return driver, rows


def test_unloading_brings_both_wall_loads_to_zero(unloaded):
    """Both wall loads end below 1e-6 of their peak, and the sphere still touches both walls."""
    driver, rows = unloaded
    peak_z = max(r["Lz"] for r in rows)
    peak_r = max(r["Lr"] for r in rows)
    assert abs(rows[-1]["Lz"]) <= 1e-6 * peak_z
    assert abs(rows[-1]["Lr"]) <= 1e-6 * peak_r
    x = driver.model.mesh.nodes + driver.cell.u.reshape(-1, 2)
    surface = x[driver.model.surface]
    assert surface[:, 1].max() == pytest.approx(driver.cell.positions["top"], abs=1e-9)
    assert surface[:, 0].max() == pytest.approx(driver.cell.positions["lateral"], abs=1e-9)
    # Unloading is elastic: the compacted shape springs back by elastic strains only.
    assert rows[-1]["Ez"] - rows[-2]["Ez"] < 10 * SY / E


def test_moving_a_wall_away_opens_the_contact_and_the_run_goes_on(unloaded):
    """After unloading, lift the top wall clear: its contact opens, nothing is singular, and a
    radial stage that drives only the lateral wall carries on (Sz = 0 on an open top wall)."""
    driver, _ = unloaded
    positions = dict(driver.cell.positions)
    positions["top"] += 0.01
    res, active = driver.solve_at(positions)
    assert res.converged
    assert len(active["top"]) == 0
    driver.commit(positions, res, active)
    from powdercompact.loadpaths import RadialCompression

    driver.run(RadialCompression(), stop_rule(to_Er=driver.last.measures["Er"] - 0.005))
    assert driver.last.measures["Lr"] > 0
    assert len(driver.cell.active["top"]) == 0
