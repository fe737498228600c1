"""The "beyond" section of ``powdercompact paper`` (paper/beyond.py): its runs cover every cell
the scene schema accepts on the three paths, and its six figures hold every cell's series and
Helle's eq. 9, drawn from synthetic histories (no runs: the quick reproduction in
tests/test_paper_quick.py checks them from real ones)."""

from __future__ import annotations

import csv
from types import SimpleNamespace

import numpy as np
import pytest

from powdercompact.comparators import MODELS
from powdercompact.paper import beyond
from powdercompact.paper.figures import CSV_COLUMNS
from powdercompact.scene import Scene


def _history(density0, ez_end=-0.3, n=40):
    ez = np.linspace(-1e-4, ez_end, n)
    d = density0 / np.exp(ez)
    p = 1.0 + 2.0 * np.exp(ez / 0.1)
    return SimpleNamespace(status="completed", columns={
        "Ez": ez, "density": d, "pz_sy": p, "p1_sy": p, "Sm_sy": 3.0 * (d - density0),
        "a_R0": np.sqrt(-ez)})


def test_every_schema_array_is_a_cell_and_every_run_is_a_valid_scene():
    arrays = beyond.schema_arrays()
    assert "simple_cubic" in arrays
    assert list(beyond.cells()) == ["axisymmetric", *arrays]
    runs = SimpleNamespace(RunSpec=lambda name, scene: SimpleNamespace(name=name, scene=scene))
    for quick, level_3d in ((True, beyond.QUICK_LEVEL_3D), (False, beyond.FULL_LEVEL_3D)):
        base = {"geometry": {"kind": "sphere"}, "material": {"model": "j2", "E": 1000.0},
                "mesh": {"level": 2, "surface_refinement": 8},
                "stepping": {"contact_events": "implicit"}}
        specs = beyond.specs(runs, quick, 1, base)
        on = {(c, p) for c in beyond.cells() for p in beyond.PATHS if beyond.runs_on(c, p)}
        friction = {beyond.friction_run_name(law, p) for law in beyond.FRICTION_LAWS
                    for p in (*beyond.FRICTION_PATHS, "uniaxial")}
        assert {s.name for s in specs} == {beyond.run_name(c, p) for c, p in on} | friction
        # every cell on the compaction paths; BCC and FCC refuse uniaxial's free strain
        assert {c for c, p in on if p != "uniaxial"} == set(beyond.cells())
        assert {c for c, p in on if p == "uniaxial"} == set(beyond.cells()) - {"bcc", "fcc"}
        for s in specs:
            scene = Scene.model_validate(s.scene)  # each is a scene the runner accepts
            if s.name in friction:  # the friction runs: the reproduction's discretisation
                assert (scene.mesh.level, scene.mesh.surface_refinement) == (2, 8)
                assert scene.stepping.contact_events == "implicit"
            if scene.geometry.kind == "sphere3d":
                assert scene.mesh.level == level_3d and scene.mesh.element == "H8"


def test_beyond_figures_hold_every_cell_and_helle(tmp_path):
    histories = {beyond.run_name(c, p): _history(0.667 if c == "axisymmetric" else 0.524)
                 for c in beyond.cells() for p in beyond.PATHS}
    histories |= {beyond.friction_run_name(law, p): _history(0.667)
                  for law in beyond.FRICTION_LAWS for p in (*beyond.FRICTION_PATHS, "uniaxial")}
    figs = beyond.make_figures(tmp_path, histories, MODELS.get("helle")())
    assert [f.name for f in figs] == list(beyond.FIGURES)
    for f in figs:
        assert f.complete, (f.name, f.missing)
        assert f.png.stat().st_size > 5000
        with open(f.csv, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
        assert tuple(rows[0]) == CSV_COLUMNS[f.name]
        held = {r[0] for r in rows[1:]}
        assert held == beyond.series(f.name), f.name
        if f.name in beyond.FRICTION_FIGURES:  # each column is the history's column it names
            h = _history(0.667).columns
            h = {**h, "minus_Ez": -h["Ez"]}
            mine = [r for r in rows[1:] if r[0] == "frictionless"]
            for k, name in enumerate(rows[0][1:], 1):
                np.testing.assert_allclose([float(r[k]) for r in mine], h[name], rtol=1e-12)
        if f.name == "beyond_pz_closed_die":  # BCC and FCC by their nearest contacts
            assert "3D BCC: nearest contacts (p1)" in held


def test_a_missing_run_is_named(tmp_path):
    figs = beyond.make_figures(tmp_path, {}, None)
    assert all(f.missing for f in figs)
    assert "3D simple cubic run" in figs[0].missing


def test_the_axisymmetric_cell_beside_the_octants_is_unrefined_with_landed_events():
    """Like beside like: the octants have no surface layer and land their contact events, so
    the axisymmetric cell drawn with them is the unrefined quarter disk with landed events, not
    the sphere's default surface x 8 with implicit events (docs/scene.md)."""
    scene = Scene.model_validate(beyond.scene_of("axisymmetric", "uniaxial", 1))
    assert (scene.mesh.level, scene.mesh.surface_refinement) == (1, 1)
    assert scene.stepping.contact_events == "land"
    octant = Scene.model_validate(beyond.scene_of("simple_cubic", "uniaxial", 1))
    assert (octant.mesh.surface_refinement, octant.stepping.contact_events) == (1, "land")


def test_the_friction_yield_runs_probe_every_precompact_with_its_law_on_the_walls_it_loads():
    """Every law but the frictionless one (the paper's own precompacts) on each precompact of
    FRICTION_PRECOMPACTS, probed along the paper's directions: each scene is valid, the
    precompact has the law on both contacts, each probe on the walls its stage loads."""
    from powdercompact.studies import probing

    base = {"mesh": {"level": 1}, "stepping": {"contact_events": "land"}}
    specs = beyond.friction_yield_specs(probing, base, ("Sz=0", 1.25, "Sr=0"), 6e-3)
    laws = [law for law in beyond.FRICTION_LAWS if law != "frictionless"]
    assert set(specs) == {(law, k, d) for law in laws for k, d in beyond.FRICTION_PRECOMPACTS}
    names = [s.name for runs in specs.values() for s in runs]
    assert len(names) == len(set(names)) == len(specs) * 4
    for (law, kind, d), runs in specs.items():
        pre = runs[0]
        assert pre.name == beyond.friction_yield_name(law, kind, d) and pre.resume_from is None
        for s in runs:
            scene = Scene.model_validate(s.scene)
            loaded = set(scene.walls())
            assert {w: f.to_scene() for w, f in scene.wall_friction().items()} == {
                w: beyond.FRICTION_LAWS[law] for w in loaded}
        assert [set(Scene.model_validate(s.scene).walls()) for s in runs] == [
            {"top", "lateral"}, {"lateral"}, {"top", "lateral"}, {"top"}]


def test_the_friction_yield_figures_hold_every_law_and_density(tmp_path):
    """From synthetic surfaces (an ellipse per law and density, scaled by law), each figure
    holds one series per law and density of its precompaction path, its CSV the points."""
    from powdercompact.paper.figures.common import SurfaceData

    theta = np.linspace(0.0, 2.0 * np.pi, 9, endpoint=False)
    surfaces = {}
    for k, law in enumerate(beyond.FRICTION_LAWS):
        for kind, d in beyond.FRICTION_PRECOMPACTS:
            Sm, S = (1.0 + 0.1 * k) * d * np.cos(theta), 0.5 * d * np.sin(theta)
            Sr, Sz = Sm - S / 3.0, Sm + 2.0 * S / 3.0  # Sm = (2 Sr + Sz) / 3, S = Sz - Sr
            surfaces[(law, kind, d)] = SurfaceData(kind, d, Sr, Sz)
    figs = beyond.yield_figures(tmp_path, surfaces)
    assert [f.name for f in figs] == list(beyond.FRICTION_YIELD_FIGURES)
    for f in figs:
        assert f.complete, f.missing
        with open(f.csv, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
        assert tuple(rows[0]) == CSV_COLUMNS[f.name]
        assert {r[0] for r in rows[1:]} == beyond.series(f.name)
        for k, law in enumerate(beyond.FRICTION_LAWS):  # each series is its own surface
            for d in (0.8, 0.9):
                pts = np.array([[float(r[1]), float(r[2])] for r in rows[1:]
                                if r[0] == beyond.yield_label(law, d)])
                assert len(pts) == 9
                assert np.abs(pts[:, 0]).max() == pytest.approx((1.0 + 0.1 * k) * d, rel=1e-12)
                # drawn around the origin, so the line follows the surface
                assert np.all(np.diff(np.arctan2(pts[:, 1], pts[:, 0])) > 0)
    assert "sticking, density 0.8 surface" in beyond.yield_figures(tmp_path, {})[0].missing
