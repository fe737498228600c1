"""Validation against the paper's section 4.4 (yield surfaces) and 4.1.2 (plane strain).

Paper: the yield surfaces of the precompacts lie inside Gurson's (eq. 16) and, for density
> 0.7, inside Fleck's (eq. 15); they have a corner at the loading point of the precompaction
path; the plateaus appear at 6e-4 to 2e-3 macroscopic strain. A plane-strain cylinder between
frictionless plates settles near pz/sigma_y = 2/sqrt(3) at about -Ez = 0.3 (bound of issue 5:
within 3 %).

Yield probing runs at level 2 to stay in the default test run (an isostatic precompact to
density 0.8, unloaded, re-loaded along the paper's nine directions). The report's own checks
(studies.report) judge the surfaces, so the tests and `powdercompact paper` agree.
"""

from pathlib import Path

import numpy as np
import pytest

import powdercompact
from powdercompact.scene import Scene, load_scene
from powdercompact.studies.figures import as_surface
from powdercompact.studies.probing import DIRECTIONS, probe_specs, yield_surface
from powdercompact.studies.report import _corner, _inside, _plateaus
from powdercompact.studies.runs import run_many

SCENES = Path(__file__).parents[1] / "examples" / "scenes"


@pytest.fixture(scope="module")
def surface(tmp_path_factory):
    base = load_scene(SCENES / "isostatic.toml").to_dict()
    base["mesh"]["level"] = 2
    base["output"] = {}
    out = tmp_path_factory.mktemp("probes")
    histories = run_many(probe_specs(base, "isostatic", 0.8), out, progress=False)
    ys = yield_surface(histories, "isostatic", 0.8, method="offset", offset=0.002)
    plateau = yield_surface(histories, "isostatic", 0.8, method="plateau")
    strains = [p.strain for p in plateau.points if p is not None]
    return {("isostatic", 0.8): as_surface(ys, "isostatic", 0.8, yield_strains=strains)}


def test_every_direction_yields(surface):
    s = surface[("isostatic", 0.8)]
    assert len(s.Sr) == len(DIRECTIONS)


def test_yield_surface_lies_inside_gurson_and_fleck(surface):
    rows = {r["quantity"]: r for r in _inside(surface)}
    assert rows["max Gurson eq. 16 phi at FE yield points"]["within"] is True
    assert rows["max Fleck eq. 15 phi at FE yield points, density > 0.7"]["within"] is True


def test_corner_at_the_loading_point(surface):
    """Several probes yield at (nearly) the loading point with a fan of strain-rate normals."""
    row = _corner(surface)
    assert row["within"] is True, row["ours"]


@pytest.mark.xfail(strict=True, reason="8 of 9 probes plateau at 1.3e-3 to 2.0e-3, but the psi = "
                   "1.47 pi probe of the isostatic 0.8 precompact only at 7.4e-3 (level 2): "
                   "docs/validation.md")
def test_plateau_strains_as_in_the_paper(surface):
    row = _plateaus(surface)
    assert row["within"] is True, row["ours"]


@pytest.mark.xfail(strict=True, reason="1.196 at -Ez = 0.3 (+3.6 %), on a tooth of the saw-tooth; "
                   "the median over -Ez 0.25-0.35 is 1.141 (-1.2 %): docs/validation.md")
def test_plane_strain_cylinder_settles_near_2_over_sqrt3():
    """pz/sigma_y at -Ez = 0.3 within 3 % of 2/sqrt(3) (issue 5's bound); default mesh, plane
    strain, Q4/P0, run to -Ez = 0.35 and interpolated at 0.3."""
    data = load_scene(SCENES / "cylinder_plane_strain.toml").to_dict()
    data["output"] = {}
    data["load"]["stage"] = [{"kind": "uniaxial", "to_Ez": -0.35}]
    h = powdercompact.run(Scene.model_validate(data)).columns
    pz = float(np.interp(0.3, -h["Ez"], h["pz_sy"]))
    assert pz == pytest.approx(2 / np.sqrt(3), rel=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["isostatic", "closed_die"])
@pytest.mark.parametrize("density", [0.7, 0.8, 0.9])
def test_every_precompact_surface_lies_inside_gurson(tmp_path, kind, density):
    """Section 4.4 at each density the paper probes: inside Gurson (eq. 16). Level 2, all nine
    directions (about a minute each; `make validate`)."""
    surf = _surface(tmp_path, kind, density)
    gurson = {r["quantity"]: r for r in _inside(surf)}["max Gurson eq. 16 phi at FE yield points"]
    assert gurson["within"] is True, gurson["ours"]


@pytest.mark.slow
@pytest.mark.parametrize("kind", [
    "isostatic",
    pytest.param("closed_die", marks=pytest.mark.xfail(
        reason="at level 3 only the psi = 1.5 pi probe of a closed-die precompact yields within "
               "5 % of the loading point: no fan of normals there (docs/validation.md)")),
])
@pytest.mark.parametrize("density", [0.8, 0.9])
def test_precompact_surface_has_a_corner_at_the_loading_point(tmp_path, kind, density):
    assert _corner(_surface(tmp_path, kind, density))["within"] is True


def _surface(tmp_path, kind, density):
    base = load_scene(SCENES / "isostatic.toml").to_dict()
    base["mesh"]["level"] = 2
    base["output"] = {}
    histories = run_many(probe_specs(base, kind, density), tmp_path, progress=False)
    ys = yield_surface(histories, kind, density, method="offset", offset=0.002)
    return {(kind, density): as_surface(ys, kind, density)}
