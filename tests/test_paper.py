"""The paper reproduction: figures, the validation rows and report, run_paper end to end.

Figures and verdicts are checked on synthetic histories whose numbers we choose, so that a
verdict is known in advance (an isostatic minimum of 1.90 at -Ez = 0.11 is within the 5 % and
+-0.03 bounds around the paper's 1.92 at 0.10; one of 2.2 is not).
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from powdercompact.comparators import MODELS
from powdercompact.paper import figures as F
from powdercompact.paper import reproduce as paper
from powdercompact.paper.report import pz_minimum, validation_rows, write_report

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


# -- synthetic histories -----------------------------------------------------------------------

def _uniaxial(n=120, end=-0.5):
    ez = np.linspace(-1e-4, end, n)
    x = -ez
    h = np.exp(ez)
    a = np.sqrt(2.0 / 3.0 / h * (1 - h**3)) * (1 - 0.3 * np.clip(x - 0.25, 0, None))
    pz = 1 + 2 * np.exp(-x / 0.15)  # about 3 at small strain, towards 1
    r = 1 + 0.5 * np.clip(x - 0.1, 0, None) ** 2
    return {"Ez": ez, "Er": np.log(r), "density": 2 / 3 / (r**2 * h), "H_R0": h, "R_R0": r,
            "a_R0": a, "pz_sy": pz, "Sz_sy": (a / r) ** 2 * pz}


def _cylinder(level=F.PLANE_STRAIN_PZ):
    ez = np.linspace(-1e-4, -0.3, 60)
    x = -ez
    pz = level + (3 - level) * np.exp(-x / 0.05)
    return {"Ez": ez, "Er": 0 * ez, "density": np.pi / 4 / np.exp(ez), "H_R0": np.exp(ez),
            "R_R0": 1 + 0 * ez, "a_R0": np.sqrt(x), "pz_sy": pz, "Sz_sy": np.sqrt(x) * pz}


def _path(psi_pi, pz_min, at, n=200, density=0.97):
    """A proportional path whose pz_bar has its minimum pz_min at -Ez = at (when Ez moves)."""
    c, s = math.cos(psi_pi * math.pi), math.sin(psi_pi * math.pi)
    length = math.log(density / (2 / 3)) / -(2 * c + s)
    t = np.linspace(1e-4, length, n)
    er, ez = c * t, s * t
    d = 2 / 3 * np.exp(-(2 * er + ez))
    x = -ez
    pz = pz_min + 100 * (x - at) ** 2 + 1.0 * np.exp(-x / 0.01)
    az = 0.3 * (d - 2 / 3) + 1e-3
    ar = az * (0.5 + 3.75 * (d - 2 / 3)) if psi_pi == 1.5 else 2 * az  # crossing near 0.8
    sm = (1.0 if psi_pi == 1.25 else 0.7) * 3 * (d - 2 / 3) ** 1.2
    return {"Ez": ez, "Er": er, "density": d, "pz_sy": pz, "pr_sy": pz * 0.9,
            "Sz_sy": sm * 1.1, "Sr_sy": sm * 0.95, "Sm_sy": sm, "S_sy": sm * 0.15,
            "Az_A0": az, "Ar_A0": ar, "As": ar + 2 * az}


def _surface(kind="isostatic", density=0.8, scale=0.5):
    """A convex surface in the third quadrant (compression negative), with a corner."""
    theta = np.linspace(np.pi, 1.5 * np.pi, 7)
    sr, sz = scale * np.cos(theta), scale * np.sin(theta)
    normals = np.column_stack([np.cos(theta), np.sin(theta)])
    loading = np.array([sr[3], sz[3]])
    sr[2] = sr[4] = sr[3]  # three probes at the loading point, normals fanned: a corner
    sz[2] = sz[4] = sz[3]
    return F.SurfaceData(kind, density, sr, sz, normals, loading,
                         np.full(7, 1.2e-3))


@pytest.fixture
def roles():
    return {"uniaxial": _uniaxial(), "cylinder": _cylinder(),
            "isostatic": _path(1.25, 1.90, 0.11), "closed_die": _path(1.5, 1.90 * 0.87, 0.30)}


@pytest.fixture
def surfaces():
    return {("isostatic", 0.8): _surface(), ("closed_die", 0.8): _surface("closed_die"),
            ("isostatic", 0.9): _surface(density=0.9, scale=0.6)}


def _rows_by_quantity(rows):
    return {r["quantity"]: r for r in rows}


def _csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


# -- figures -----------------------------------------------------------------------------------

def _models():
    return {n: MODELS.get(n)() for n in ("fleck", "gurson")}


def test_every_figure_writes_png_and_csv_with_its_columns(tmp_path, roles, surfaces):
    paths = {1.25: roles["isostatic"], 1.5: roles["closed_die"], 1.1: _path(1.1, 2.0, 0.05)}
    iso = {0.7: np.array([[0.2, 0.1], [0.25, -0.05]]), 0.8: np.array([[0.5, 0.2]])}
    p = paper.plan(quick=False)
    figs = paper.make_figures(tmp_path, roles, paths, surfaces, iso, p)
    assert len(figs) == 18
    for f in figs:
        assert f.png.read_bytes()[:8] == PNG_MAGIC and f.png.stat().st_size > 5000, f.name
        rows = _csv(f.csv)
        assert tuple(rows[0]) == F.CSV_COLUMNS[f.name], f.name
    complete = {f.name for f in figs if f.complete}
    assert {"fig4a", "fig4b", "fig6a_sphere", "fig6a_cylinder", "fig6b", "fig7", "fig8a",
            "fig8b", "fig14"} <= complete


def test_fig4b_puts_laptev_beside_the_fe_curve(tmp_path, roles):
    f = F.fig4b(roles["uniaxial"], tmp_path / "fig4b.png", MODELS.get("laptev")())
    rows = _csv(f.csv)
    series = {r[0] for r in rows[1:]}
    assert series == {"FE a/R0", "FE a/H", "Laptev eq. 8 a/R0", "Laptev eq. 8 a/H"}
    h = roles["uniaxial"]["H_R0"][10]
    laptev = [r for r in rows[1:] if r[0] == "Laptev eq. 8 a/R0"][10]
    assert float(laptev[2]) == pytest.approx(math.sqrt(2 / 3 / h * (1 - h**3)))


def test_yield_figures_negate_the_fe_stresses(tmp_path, surfaces):
    hist = F.SurfaceData("isostatic", 0.8, -surfaces[("isostatic", 0.8)].Sr,
                         -surfaces[("isostatic", 0.8)].Sz)
    raw = type("Raw", (), {"Sr": hist.Sr, "Sz": hist.Sz, "normals": None,
                           "loading_point": (0.3, 0.3)})()
    s = F.as_surface(raw, "isostatic", 0.8)  # a compression-positive object is negated
    assert np.all(s.Sr <= 1e-12) and np.all(s.Sz <= 1e-12) and np.all(s.loading < 0)
    f = F.fig16({("isostatic", 0.8): s}, tmp_path / "fig16a.png", _models(), "isostatic")
    fe = [r for r in _csv(f.csv)[1:] if r[0].startswith("FE")]
    assert fe and all(float(r[1]) <= 1e-12 for r in fe)  # Sm_sy_signed: compression negative
    assert "isostatic precompact 0.7" in f.missing and "isostatic precompact 0.9" in f.missing


def test_missing_data_is_named_in_the_result(tmp_path):
    f = F.fig7(None, None, tmp_path / "fig7.png", MODELS.get("helle")())
    assert f.missing == ["isostatic run", "closed die run"] and f.png.exists()
    assert [r[0] for r in _csv(f.csv)[1:]][0].startswith("Helle eq. 9")


# -- validation rows ---------------------------------------------------------------------------

def test_isostatic_minimum_1_90_at_0_11_is_within_the_bounds(roles, surfaces):
    rows = _rows_by_quantity(validation_rows(roles, surfaces))
    assert rows["isostatic min pz_bar/sigma_y"]["within"] is True
    assert rows["-Ez at isostatic min pz_bar"]["within"] is True
    assert rows["closed-die min pz_bar below isostatic"]["within"] is True
    assert rows["-Ez at closed-die min pz_bar"]["within"] is True
    assert rows["plane-strain pz_bar/sigma_y at -Ez 0.3"]["within"] is True


def test_isostatic_minimum_2_2_fails(roles):
    roles["isostatic"] = _path(1.25, 2.2, 0.10)
    rows = _rows_by_quantity(validation_rows(roles, {}))
    assert rows["isostatic min pz_bar/sigma_y"]["within"] is False
    assert rows["-Ez at isostatic min pz_bar"]["within"] is True
    assert rows["closed-die min pz_bar below isostatic"]["within"] is False  # 25 % lower


def test_a_curve_that_never_turns_has_no_minimum():
    c = _path(1.25, 1.9, 0.5)  # still falling at the end of the run
    assert pz_minimum(c)[2] is False
    rows = _rows_by_quantity(validation_rows({"isostatic": c}, {}))
    assert rows["isostatic min pz_bar/sigma_y"]["within"] is None


def test_plane_strain_off_by_more_than_3_percent_fails(roles):
    roles["cylinder"] = _cylinder(level=1.0)
    rows = _rows_by_quantity(validation_rows(roles, {}))
    assert rows["plane-strain pz_bar/sigma_y at -Ez 0.3"]["within"] is False


def test_qualitative_rows(roles, surfaces):
    rows = _rows_by_quantity(validation_rows(roles, surfaces))
    for q in ("uniaxial pz_bar/sigma_y at -Ez 0.003-0.01", "uniaxial pz_bar/sigma_y falls "
              "towards 1", "uniaxial Sz/sigma_y rises towards 1", "isostatic Ar > Az",
              "isostatic Sm - closed-die Sm at equal density", "Laptev eq. 8 a / FE a for "
              "-Ez > 0.25", "normals fanned at the loading point", "probe plateau strain"):
        assert rows[q]["within"] is True, (q, rows[q])
    crossing = rows["closed-die Ar/Az crossing density"]
    assert crossing["within"] is True, crossing
    assert rows["max Gurson eq. 16 phi at FE yield points"]["within"] is True
    assert rows["max Fleck eq. 15 phi at FE yield points, density 0.7"]["within"] is None


def test_a_surface_outside_gurson_fails(roles):
    big = {("isostatic", 0.9): _surface(density=0.9, scale=1.2)}  # |S| > density at Sm = 0
    rows = _rows_by_quantity(validation_rows(roles, big))
    assert rows["max Gurson eq. 16 phi at FE yield points"]["within"] is False


def test_report_says_where_we_disagree(tmp_path, roles):
    roles["isostatic"] = _path(1.25, 2.2, 0.10)
    rows = validation_rows(roles, {})
    fig = F.fig4a(roles["uniaxial"], tmp_path / "figures" / "fig4a.png")
    report = write_report(tmp_path / "report.md", rows, [fig],
                          {"mode": "quick", "mesh_level": 0, "wall_time_s": 1.0, "runs": []})
    text = report.read_text()
    disagree = text.split("## Where we disagree with the paper")[1].split("## ")[0]
    assert "isostatic min pz_bar/sigma_y" in disagree and "1.92" in disagree
    assert "![fig4a](figures/fig4a.png)" in text
    assert "| isostatic min pz_bar/sigma_y | 1.92 (sec. 4.3.1) |" in text


# -- run_paper ---------------------------------------------------------------------------------

def test_run_paper_smoke(tmp_path, monkeypatch):
    """Level 0, two paths, no probes, no Fig. 5: the pipeline end to end in seconds."""
    monkeypatch.setattr(paper, "QUICK_LEVEL", 0)
    monkeypatch.setattr(paper, "UNIAXIAL_EZ", -0.2)  # short runs: the pipeline, not the numbers
    monkeypatch.setattr(paper, "DENSITY", 0.8)
    monkeypatch.setattr(paper, "MINIMA_REFINE", 0)
    monkeypatch.setattr(paper, "QUICK_PSIS", (1.25, 1.5))
    monkeypatch.setattr(paper, "QUICK_PRECOMPACTS", ())
    monkeypatch.setattr(paper, "WITH_FIG5", False)
    report = paper.run_paper(tmp_path, quick=True, scheduler="serial")
    text = report.read_text()
    assert "Mode: quick; mesh level 0" in text
    for name in ("fig4a", "fig4b", "fig6a_sphere", "fig6a_cylinder", "fig7", "fig8b"):
        assert (tmp_path / "figures" / f"{name}.png").stat().st_size > 5000
        assert (tmp_path / "figures" / f"{name}.csv").exists()
    assert "- fig14: isostatic precompact 0.8; closed_die precompact 0.8" in text


def test_each_plan_asks_every_run_for_its_discretisation():
    """Every run of a plan (probes, precompacts and paths included) carries the plan's mesh and
    events: the full run the sphere's default (level 1, surface x 8, implicit; level 2 for the
    isostatic and closed-die paths, whose minima are read), --smooth level 3 with the same
    surface and events, quick mode level 1 (2) unrefined with landed events. The full and
    smooth plans have the same paper runs; the full one adds the beyond section's friction
    precompacts (3 laws x 4 precompacts, each probed along the 9 directions), which a smooth
    run, drawing no beyond section, leaves out."""
    A = paper.api()
    want = {(False, False): ({1, 2}, 8, "implicit"), (False, True): ({3}, 8, "implicit"),
            (True, False): ({1, 2}, 1, "land")}
    counts = {}
    for (quick, smooth), (levels, surface, events) in want.items():
        specs, _ = paper.build_specs(A, paper.plan(quick, smooth=smooth))
        counts[quick, smooth] = len(specs)
        assert {spec.scene["mesh"]["level"] for spec in specs} == levels
        for spec in specs:
            assert spec.scene["mesh"]["surface_refinement"] == surface, spec.name
            assert spec.scene["stepping"]["contact_events"] == events, spec.name
    friction = 3 * len(paper.beyond.FRICTION_PRECOMPACTS) * (1 + len(A.probing.DIRECTIONS))
    assert counts[False, True] > 40 and counts[False, False] == counts[False, True] + friction


def test_a_smooth_full_run_keeps_the_package_table(tmp_path, monkeypatch):
    """The stored full-run values a quick run is compared with are the plain run's."""
    package = tmp_path / "package.json"
    monkeypatch.setattr(paper.R, "FULL_VALUES", package)
    info = {"mode": "full", "smooth": True, "mesh_level": 3, "runs": [], "wall_time_s": 1.0}
    paper._full_reference(tmp_path / "out", [], info)
    assert (tmp_path / "out" / "full_values.json").exists() and not package.exists()
    paper._full_reference(tmp_path / "plain", [], {**info, "smooth": False})
    assert package.exists()


# The whole quick reproduction (slow): tests/test_paper_quick.py, every figure and series.


def test_corner_span_does_not_wrap_across_180_degrees():
    """Normals at 175, -175 and 179 degrees span 10 degrees (not 350)."""
    from types import SimpleNamespace

    from powdercompact.paper.report import corner_span

    ang = np.radians([175.0, -175.0, 179.0])
    s = SimpleNamespace(loading=(1.0, 1.0), normals=np.c_[np.cos(ang), np.sin(ang)],
                        Sr=np.ones(3), Sz=np.ones(3))
    n, spread = corner_span(s)
    assert n == 3
    assert spread == pytest.approx(10.0, abs=1e-9)


def _circle_surface(loading_at: int, normal_of_loading=None, fan=()):
    """Nine probes on a circle of radius 0.5 (third quadrant, compression negative) with their
    radial normals, the loading point at probe ``loading_at``; ``fan``: probes moved onto the
    loading point, keeping their normals (a corner)."""
    theta = np.linspace(np.pi, 1.5 * np.pi, 9)
    sr, sz = 0.5 * np.cos(theta), 0.5 * np.sin(theta)
    normals = np.column_stack([np.cos(theta), np.sin(theta)])
    loading = np.array([sr[loading_at], sz[loading_at]])
    for i in fan:
        sr[i], sz[i] = loading
    own = None if normal_of_loading is None else np.asarray(normal_of_loading, float)
    return F.SurfaceData("isostatic", 0.8, sr, sz, normals, loading, None, own)


def test_the_loading_strain_rate_joins_the_fan_at_the_loading_point():
    """A probe 11.25 deg from the loading direction yielding at the loading point: with the
    loading normal, two normals 11.25 deg apart (>= 10: a corner); without it, one."""
    from powdercompact.paper.report import corner_span
    from powdercompact.paper.report.yield_surfaces import _corner

    theta = np.radians(180 + 45)  # the loading direction, probe 4's normal
    s = _circle_surface(4, (np.cos(theta), np.sin(theta)), fan=(5,))
    s.Sr[4], s.Sz[4] = np.nan, np.nan  # no probe along the loading path itself
    keep = np.isfinite(s.Sr)
    s = F.SurfaceData(s.kind, s.density, s.Sr[keep], s.Sz[keep], s.normals[keep], s.loading,
                      None, s.loading_normal)
    n, spread = corner_span(s)
    assert n == 2 and spread == pytest.approx(11.25, abs=1e-9)
    assert _corner({("isostatic", 0.8): s})["within"] is True
    without = F.SurfaceData(s.kind, s.density, s.Sr, s.Sz, s.normals, s.loading)
    assert corner_span(without)[0] == 1


def test_a_smooth_surface_has_no_corner_and_says_so():
    """Nine probes 11.25 deg apart on a circle: the neighbours of the loading point lie 19.6 %
    of its radius away (> 5 %), so only the loading point's own normal and the probe along it
    count (0 deg): the row is a definite 'no', not 'not checked'."""
    from powdercompact.paper.report.yield_surfaces import _corner

    theta = np.radians(180 + 45)
    smooth = _circle_surface(4, (np.cos(theta), np.sin(theta)))
    corner = _circle_surface(4, (np.cos(theta), np.sin(theta)), fan=(3, 5))
    row = _corner({("isostatic", 0.8): smooth, ("closed_die", 0.8): corner})
    assert row["within"] is False
    assert row["ours"] == "closed_die 0.8: 4 normals, 23 deg; isostatic 0.8: 2 normals, 0 deg"
    assert "none on isostatic 0.8" in row["note"] and row["value"] == (0.5,)
    assert _corner({})["within"] is None  # no surface at all: the only unchecked case


def test_a_full_run_draws_fig5_and_the_beyond_cell_at_level_3(monkeypatch, tmp_path):
    """The full plan runs level 1 with the surface x 8, but Fig. 5's fields need the level-3
    interior and the beyond section sets the level-3 unrefined axisymmetric cell beside the
    octants (reproduce.FIG5_LEVEL, BEYOND_LEVEL); a quick run makes both at its own level.
    The section's friction runs take the plan's own model tables (a full run's default
    discretisation), not the level-3 cell set beside the octants."""
    seen = {}

    def fig5(out, level, quick):
        seen["fig5"] = level
        return [tmp_path / f"{n}.png" for n in ("fig5a", "fig5b", "fig5c")]

    def section(out, runs, quick, level, base, *args, **kwargs):
        seen["beyond"] = level
        seen["friction"] = base["mesh"]
        return []

    monkeypatch.setattr(paper, "fig5", fig5)
    monkeypatch.setattr(paper.beyond, "section", section)
    for quick, want in ((False, 3), (True, 1)):
        p = paper.plan(quick)
        paper._fig5(tmp_path, p)
        paper._beyond(tmp_path, p, paper.api(), "serial", False)
        assert seen == {"fig5": want, "beyond": want,
                        "friction": {"level": p.level, "surface_refinement": p.surface}}, quick
