"""A rigid wall from a third-party package: examples/plugins/spherical_punch, installed from its
own folder into a temporary directory, found through the ``powdercompact.walls`` entry point,
and run as the unit cell's top wall on an elastic block through the Driver (event location,
measures) like the built-in walls.

Checked numbers: the force at small load against Hertz's point contact through the centre
pressure, p0 = (6 F E*^2 / (pi^3 R^2))^(1/3) (Johnson 1985, eqs. 4.22-4.23; docs/theory.md
section 8), read from the VTK contact_pressure field; and the same history as the built-in
SphereWall placed the same way (same protocol, same path: 1e-12 relative). Slow: the install
builds the package (about 25 s) and each run takes about 15 s.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.contact import WALLS, SphereWall
from powdercompact.driver import Driver
from powdercompact.loadpaths import Uniaxial, stop_rule
from powdercompact.materials import LinearElastic
from powdercompact.mesh.meshio_io import MeshFile
from powdercompact.mesh.rectangle import grid_mesh
from powdercompact.observers.fields import contact_pressure
from powdercompact.solver.stepping import StepOptions

PLUGIN = Path(__file__).parents[1] / "examples" / "plugins" / "spherical_punch"
E, NU, RHO = 1000.0, 0.3, 1.0
E_STAR = E / (1 - NU**2)


@pytest.fixture(scope="module")
def punch_class(tmp_path_factory):
    """Install the example package from its folder (pip, with its build backend) into a
    temporary folder, put it on the path and reload the wall registry."""
    target = tmp_path_factory.mktemp("site")
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(target), str(PLUGIN)],
                   check=True, capture_output=True)
    sys.path.insert(0, str(target))
    WALLS.reload()
    try:
        yield WALLS.get("spherical_punch")
    finally:
        sys.path.remove(str(target))
        WALLS.reload()


def _grid(fine=0.06, cells=20, growth=1.3):
    """[0, 1]: equal cells over [0, fine], then growing by ``growth`` to 1."""
    t = list(np.linspace(0.0, fine, cells + 1))
    h = fine / cells
    while t[-1] < 1.0:
        h *= growth
        t.append(t[-1] + h)
    t = np.array(t)
    t[cells:] = fine + (t[cells:] - fine) * (1.0 - fine) / (t[-1] - fine)
    return t


def _block_model(shape):
    """An elastic block [0, 1]^2 as a unit cell (axis r = 0, symmetry z = 0, surface = right
    side then top, from the equator to the pole) with ``shape`` as its top wall."""
    t = _grid()
    X = np.stack(np.meshgrid(t, 1.0 - t[::-1], indexing="ij"), axis=-1)
    nodes, cells, ids = grid_mesh(X, "Q4")
    surface = np.concatenate([ids[-1, :], ids[-2::-1, -1]])
    sets = {"axis": ids[0, :], "symmetry": ids[:, 0], "surface": surface}
    order = np.concatenate([np.setdiff1d(np.arange(len(nodes)), surface), surface])
    new = np.empty_like(order)
    new[order] = np.arange(len(order))
    mesh = MeshFile(nodes[order], new[cells], "Q4", {k: new[v] for k, v in sets.items()})
    return UnitCellModel(mesh, LinearElastic(E, NU), section="axisymmetric", strain="small",
                         pressure="none", walls=("top",), shapes={"top": shape})


def _indent(shape, depth=1.2e-3):
    """Rows (Lz, a, centre pressure) of a uniaxial stage driving the punch's tip down by
    ``depth``."""
    model = _block_model(shape)
    pole = int(model.mesh.node_sets["axis"][np.argmax(model.mesh.nodes[
        model.mesh.node_sets["axis"], 1])])
    rows = []
    driver = Driver(model, stepping=StepOptions(initial=2e-4, max=2e-4),
                    observers=[lambda inc: rows.append((inc.measures["Lz"], inc.measures["a_R0"],
                                                        contact_pressure(inc)[pole]))])
    driver.run(Uniaxial(), stop_rule(to_Ez=float(np.log(1.0 - depth))))
    return np.array(rows)


@pytest.mark.slow
def test_the_installed_punch_follows_hertz_and_the_built_in_sphere(punch_class):
    """Depth 1.2e-3 (a = 0.035, 12 cells across it): at every increment with at least ten
    cells across the contact the centre pressure is within 2 % of Hertz's p0(F) (measured:
    1.4 % at a = 0.030 falling to 0.9 % at 0.035; with five cells it is 3.8 %);
    the built-in SphereWall.facing gives the same rows to 1e-12. (The contact radius from
    the unit cell's edge estimate runs 0.8-5.5 % above Hertz's a(F) here, falling between
    node arrivals: the saw-tooth of docs/theory.md section 9, not asserted.)"""
    rows = _indent((punch_class, {"radius": RHO}))
    F, a, p0 = rows[rows[:, 1] >= 0.029].T  # about ten cells of 0.003 across the contact
    p_h = (6 * F * E_STAR**2 / (np.pi**3 * RHO**2)) ** (1 / 3)
    err = np.abs(p0 / p_h - 1).max()
    assert len(F) >= 3 and err <= 0.02, f"centre pressure off Hertz by {err:.3%} (was 1.4 %)"
    built_in = _indent((SphereWall, {"radius": RHO}))
    np.testing.assert_allclose(rows, built_in, rtol=1e-12, atol=0)
