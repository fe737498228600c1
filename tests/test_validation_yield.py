"""Validation against the paper's section 4.4 (yield surfaces) and 4.1.2 (plane strain).

Paper: the yield surfaces of the precompacts lie inside Gurson's (eq. 16) and, for density
> 0.7, inside Fleck's (eq. 15); they have a corner at the loading point of the precompaction
path; the plateaus appear at 6e-4 to 2e-3 macroscopic strain. A plane-strain cylinder between
frictionless plates settles near pz/sigma_y = 2/sqrt(3) at about -Ez = 0.3 (bound of issue 5:
within 3 %).

Yield probing runs on the full reproduction's discretisation (level 1, surface x 8, implicit
events: an isostatic precompact to density 0.8, unloaded, re-loaded along the paper's nine
directions). The report's own checks
(paper.report) judge the surfaces, so the tests and `powdercompact paper` agree.
"""

from pathlib import Path

import numpy as np
import pytest

import powdercompact
from powdercompact.paper.figures import as_surface
from powdercompact.paper.report import _corner, _inside, _plateaus
from powdercompact.paper.reproduce import FULL_LEVEL
from powdercompact.scene import Scene, load_scene
from powdercompact.studies.probing import DIRECTIONS, probe_specs, yield_surface
from powdercompact.studies.runs import run_many

SCENES = Path(__file__).parents[1] / "examples" / "scenes"

# Recorded values of our own (not the paper's), to catch a change of results in either
# direction: the plane-strain cylinder (examples/scenes/cylinder_plane_strain.toml, Q4/P0 level
# 1, surface x 8, implicit events, finite strain, to Ez = -0.35; at commit 090f867, where level
# 3 unrefined with landed events gave 1.196 and a median 1.166); the isostatic 0.8
# precompact's yield points (the same discretisation, nine probes, offset 0.002; at commit
# 090f867, where level 2 unrefined with landed events had Sr 0.6085 and Sz 0.4327 along psi =
# 1.03 pi, 12-14 % below these, within both discretisations' calibrated errors of 9 % and
# 19 %: docs/accuracy.md). BAND = 1 %:
# twice the 0.5 % by which a change of the increment sequence may move a quantity at the
# documented strains; yield stresses are read at a strain offset, so the same band. The
# plane-strain median (12 rows) re-recorded when contact events came to be located on the gap
# (2026-12-16): fewer rows sit just short of a node's touch, and the median of the saw-tooth
# moved from 1.141 to 1.166 (pz at -Ez = 0.3: 1.196 -> 1.195). Re-recorded on the default
# surface x 8 with implicit events when the line search began to take a new contact set's step
# onto its targets whole: the old step left a node 0.014 R0 off the wall in this run (pz at
# -Ez = 0.3 1.2156 -> 1.2512, median 1.2352 -> 1.2403; docs/validation.md).
BAND = 0.01
RECORDED_PLANE = {"pz_at_0.3": 1.2512, "median_0.25_0.35": 1.2403}
# yield points (Sr, Sz)/sigma_y, signed (compression < 0), in the order of DIRECTIONS
RECORDED_SR = [-0.4956, -0.6912, -0.6914, -0.691, -0.6893, -0.6853, -0.359, -0.1597, 0.0]
RECORDED_SZ = [0.0, -0.4667, -0.4693, -0.4769, -0.4815, -0.4862, -0.4882, -0.4808, -0.4725]
# plateau strains, same order; the plateau starts at an increment of the probe (at most
# strain/40 = 2.5e-4): band +-5e-4, twice one increment
RECORDED_PLATEAU = 1e-3 * np.array([2.02, 1.975, 1.725, 1.475, 1.475, 2.225, 8.225, 1.975, 2.244])
PLATEAU_BAND = 5e-4


@pytest.fixture(scope="module")
def surface(tmp_path_factory):
    base = load_scene(SCENES / "isostatic.toml").to_dict()  # the full run's discretisation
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


def test_yield_points_as_recorded(surface):
    s = surface[("isostatic", 0.8)]
    assert np.asarray(s.Sr) == pytest.approx(RECORDED_SR, rel=BAND, abs=1e-12)
    assert np.asarray(s.Sz) == pytest.approx(RECORDED_SZ, rel=BAND, abs=1e-12)


def test_plateau_strains_as_recorded(surface):
    strains = np.asarray(surface[("isostatic", 0.8)].yield_strains, float)
    assert strains == pytest.approx(RECORDED_PLATEAU, abs=PLATEAU_BAND)


def test_yield_surface_lies_inside_gurson_and_fleck(surface):
    """Paper 4.4: inside Gurson (eq. 16) and, above density 0.7, Fleck (eq. 15). Met: largest phi
    -0.538 (Gurson) and -0.163 (Fleck)."""
    rows = {r["quantity"]: r for r in _inside(surface)}
    assert rows["max Gurson eq. 16 phi at FE yield points"]["within"] is True
    assert rows["max Fleck eq. 15 phi at FE yield points, density > 0.7"]["within"] is True


def test_corner_at_the_loading_point(surface):
    """Several probes yield at (nearly) the loading point with a fan of strain-rate normals."""
    row = _corner(surface)
    assert row["within"] is True, row["ours"]


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="8 of 9 probes plateau at 1.5e-3 to 2.2e-3, but the psi = 1.47 pi "
                   "probe of the isostatic 0.8 precompact only at 8.2e-3: "
                   "docs/validation.md; the strains are pinned in test_plateau_strains_as_recorded")
def test_plateau_strains_as_in_the_paper(surface):
    """Paper 4.4: plateaus at 6e-4 to 2e-3 (bound 4e-4 to 3e-3). Not met by one probe."""
    row = _plateaus(surface)
    assert row["within"] is True, row["ours"]


@pytest.fixture(scope="module")
def plane_strain():
    data = load_scene(SCENES / "cylinder_plane_strain.toml").to_dict()
    data["output"] = {}
    data["load"]["stage"] = [{"kind": "uniaxial", "to_Ez": -0.35}]
    return powdercompact.run(Scene.model_validate(data)).columns


def test_plane_strain_cylinder_as_recorded(plane_strain):
    h = plane_strain
    pz = float(np.interp(0.3, -h["Ez"], h["pz_sy"]))
    window = (-h["Ez"] >= 0.25) & (-h["Ez"] <= 0.35)
    assert pz == pytest.approx(RECORDED_PLANE["pz_at_0.3"], rel=BAND)
    assert float(np.median(h["pz_sy"][window])) == pytest.approx(
        RECORDED_PLANE["median_0.25_0.35"], rel=BAND)


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="1.2512 at -Ez = 0.3 (+8.4 %) at level 1 with the surface x 8 (level 2: "
                   "1.2159, +5.3 %; level 3: 1.1953, +3.5 %): the surface-refined cylinder "
                   "stays above the 3 % bound (docs/validation.md); pinned in "
                   "test_plane_strain_cylinder_as_recorded")
def test_plane_strain_cylinder_settles_near_2_over_sqrt3(plane_strain):
    """Paper 4.1.2: pz/sigma_y at -Ez = 0.3 within 3 % of 2/sqrt(3) (issue 5's bound). Not met:
    1.2512 (+8.4 %)."""
    pz = float(np.interp(0.3, -plane_strain["Ez"], plane_strain["pz_sy"]))
    assert pz == pytest.approx(2 / np.sqrt(3), rel=0.03)


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="median 1.2403 (+7.4 %; with the surface x 8 level 2 1.2221, level 3 "
                   "1.199, +3.8 %); the level-3 unrefined mesh's 1.166 (+1.0 %) was inside the "
                   "bound by the low side of its saw-tooth (docs/validation.md)")
def test_plane_strain_median_settles_near_2_over_sqrt3(plane_strain):
    """The same bound on the running level of the saw-tooth: the median over -Ez 0.25-0.35.
    Not met: 1.2403 (+7.4 %)."""
    h = plane_strain
    window = (-h["Ez"] >= 0.25) & (-h["Ez"] <= 0.35)
    assert float(np.median(h["pz_sy"][window])) == pytest.approx(2 / np.sqrt(3), rel=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["isostatic", "closed_die"])
@pytest.mark.parametrize("density", [0.7, 0.8, 0.9])
def test_every_precompact_surface_lies_inside_gurson(tmp_path, kind, density):
    """Section 4.4 at each density the paper probes: inside Gurson (eq. 16). Level 2 with the
    scene's surface x 8 and implicit events, all nine directions (`make validate`)."""
    surf = _surface(tmp_path, kind, density)
    gurson = {r["quantity"]: r for r in _inside(surf)}["max Gurson eq. 16 phi at FE yield points"]
    assert gurson["within"] is True, gurson["ours"]


# At level 2 the isostatic 0.9 precompact shows no fan: the five probes nearest the loading
# direction (psi = 1 to 1.35 pi) yield 14.4-16.2 % of |loading point| beyond it (the 0.002
# offset's hardening, as at density 0.7), on the tree before contact events were located on
# the gap (a6a1352) as today (yield points within 0.1 %).
# The verdict is therefore taken where docs/validation.md reports it: the full run's mesh.
@pytest.mark.slow
@pytest.mark.parametrize("kind", ["isostatic", "closed_die"])
@pytest.mark.parametrize("density", [
    pytest.param(0.7, marks=pytest.mark.xfail(
        strict=True, raises=AssertionError,
        reason="no fan at density 0.7 (the full run's discretisation): the 0.002 offset "
               "carries the "
               "probes beyond the loading point (docs/validation.md, the corner)")),
    0.8, 0.9])
def test_precompact_surface_has_a_corner_at_the_loading_point(tmp_path, kind, density):
    """Paper 4.4: a corner at the loading point of every precompact, judged by the report's
    check (a fan of >= 10 deg within 5 % of the loading point) on the full run's
    discretisation (level 1, surface x 8, implicit events); met at 0.8 and 0.9 (isostatic 44
    deg, closed die 11 deg), not at 0.7."""
    surf = _surface(tmp_path, kind, density, level=FULL_LEVEL)
    row = _corner(surf)
    assert row["within"] is True, row["ours"]


def _surface(tmp_path, kind, density, level=2):
    base = load_scene(SCENES / "isostatic.toml").to_dict()
    base["mesh"]["level"] = level
    base["output"] = {}
    histories = run_many(probe_specs(base, kind, density), tmp_path, progress=False)
    ys = yield_surface(histories, kind, density, method="offset", offset=0.002)
    return {(kind, density): as_surface(ys, kind, density)}
