"""Studies: many runs (local processes, Dask, reuse, resume chains, failures), yield points,
yield probing and isodensity.

Every real run here is on a level-0 (or level-1) quarter disk and a few hundredths of strain, so
that the whole file takes seconds.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from powdercompact.io.runinfo import read_run_json
from powdercompact.observers.checkpoint import load_checkpoint
from powdercompact.runner import History, resume, run_scene
from powdercompact.scene import Scene
from powdercompact.studies.isodensity import crossing, isodensity, path_name, path_specs
from powdercompact.studies.probing import (
    DIRECTIONS,
    precompact_name,
    precompact_spec,
    probe_name,
    probe_specs,
    probe_stage,
    yield_surface,
)
from powdercompact.studies.runs import (
    RunSpec,
    last_checkpoint,
    load_history,
    resolve_relative,
    run_dir,
    run_many,
)
from powdercompact.studies.yield_point import YieldNotFound, YieldPoint, yield_point

# the unrefined surface and landed contact events these studies' numbers were recorded on
LEVEL0 = {"mesh": {"level": 0, "surface_refinement": 1}}
STEPS = {"initial_increment": 2e-4, "max_increment": 2e-3, "contact_events": "land"}


def scene(stages, level=0, **tables) -> dict:
    return {"mesh": {"level": level, "surface_refinement": 1}, "stepping": dict(STEPS),
            "load": {"stage": stages},
            **tables}


def same(a: History, b: History, tol: float = 0.0) -> None:
    assert a.columns.keys() == b.columns.keys()
    for key in a.columns:
        if tol == 0.0:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
        else:
            np.testing.assert_allclose(a[key], b[key], rtol=tol, atol=tol, err_msg=key)
    np.testing.assert_array_equal(a.stages, b.stages)


# -- run_many: engines give the same numbers ---------------------------------------------------

PRE = "iso"
SPECS = [
    RunSpec("uni", scene([{"kind": "uniaxial", "to_Ez": -0.02}], level=1)),
    RunSpec(PRE, scene([{"kind": "isostatic", "to_density": 0.68}, {"kind": "unload"}])),
    RunSpec("iso_psi1.25", scene([probe_stage(1.25, 0.005)]), resume_from=PRE, relative=True),
    RunSpec("iso_Sr0", scene([probe_stage("Sr=0", 0.005)]), resume_from=PRE, relative=True),
]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The specs run directly through the runner in this process (no run_many)."""
    out = tmp_path_factory.mktemp("reference")
    h = {"uni": run_scene(Scene.model_validate(SPECS[0].scene), out / "uni")}
    pre = dict(SPECS[1].scene, output={"checkpoint": True})
    h[PRE] = run_scene(Scene.model_validate(pre), out / PRE)
    ck = out / PRE / "checkpoint_stage2.npz"
    start = load_checkpoint(ck).measures
    for spec in SPECS[2:]:
        probe = Scene.model_validate(resolve_relative(spec.scene, start))
        h[spec.name] = resume(probe, ck)
    return h


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    return run_many(SPECS, out, progress=False, max_workers=2), out


def test_local_processes_repeat_the_runs_in_this_process(local, reference):
    hs, out = local
    assert list(hs) == [s.name for s in SPECS]
    for name, h in hs.items():
        assert h.status == "completed", h.info
        same(h, reference[name])
        assert (run_dir(out, name) / "history.csv").exists()
        same(load_history(run_dir(out, name)), h)  # what is on disk is what came back


def test_dask_local_cluster_gives_the_same_numbers(local, reference, tmp_path):
    import distributed  # a hard dependency (pyproject: dask[distributed]): never skipped
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  local_directory=str(tmp_path / "dask-scratch"),
                                  dashboard_address=None) as cluster:
        hs = run_many(SPECS, tmp_path / "dask", scheduler=cluster, progress=False)
    for name, h in hs.items():
        assert h.status == "completed", h.info
        same(h, reference[name])
        same(h, local[0][name])


def test_relative_probe_target_is_a_path_length(local):
    hs, out = local
    start = load_checkpoint(last_checkpoint(run_dir(out, PRE))).measures
    h = hs["iso_psi1.25"]
    length = math.hypot(h["Er"][-1] - start["Er"], h["Ez"][-1] - start["Ez"])
    assert length == pytest.approx(0.005, abs=1e-10)
    assert np.allclose(h["Er"] - start["Er"], h["Ez"] - start["Ez"], atol=1e-12)  # psi 1.25 pi
    assert hs["iso_Sr0"]["Ez"][-1] == pytest.approx(start["Ez"] - 0.005, abs=1e-12)
    walls = read_run_json(run_dir(out, "iso_Sr0") / "run.json")["scene"]["walls"]
    assert walls == {"top": True, "lateral": False}  # Sr = 0: the unloaded lateral wall left out


# -- reuse, chains, failures -------------------------------------------------------------------

def test_reuse_skips_completed_runs_and_reruns_on_request(tmp_path):
    specs = [RunSpec("a", scene([{"kind": "uniaxial", "to_Ez": -0.01}])),
             RunSpec("b", scene([{"kind": "closed_die", "to_Ez": -0.01}]))]
    first = run_many(specs, tmp_path, scheduler="serial", progress=False)
    stamp = {s.name: os.stat(run_dir(tmp_path, s.name) / "run.json").st_mtime_ns for s in specs}
    again = run_many(specs, tmp_path, progress=False)
    for s in specs:
        assert again[s.name].info["reused"] is True
        same(again[s.name], first[s.name])
        assert os.stat(run_dir(tmp_path, s.name) / "run.json").st_mtime_ns == stamp[s.name]
    changed = [specs[0], RunSpec("b", scene([{"kind": "closed_die", "to_Ez": -0.012}]))]
    third = run_many(changed, tmp_path, scheduler="serial", progress=False)
    assert third["a"].info.get("reused") and not third["b"].info.get("reused")
    fourth = run_many(specs, tmp_path, scheduler="serial", reuse=False, progress=False)
    assert not any(h.info.get("reused") for h in fourth.values())
    assert os.stat(run_dir(tmp_path, "a") / "run.json").st_mtime_ns != stamp["a"]
    same(fourth["a"], first["a"])


def test_resume_chain_runs_parents_first(tmp_path):
    """A -> B -> C, listed child first; each starts from its parent's last checkpoint."""
    a = RunSpec("A", scene([{"kind": "isostatic", "to_density": 0.675}, {"kind": "unload"}]))
    b = RunSpec("B", scene([{"kind": "closed_die", "to_Ez": -0.004}, {"kind": "unload"}]),
                resume_from="A", relative=True)
    c = RunSpec("C", scene([{"kind": "uniaxial", "to_Ez": -0.003}]), resume_from="B",
                relative=True)
    hs = run_many([c, b, a], tmp_path, progress=False, max_workers=2)
    assert list(hs) == ["C", "B", "A"] and all(h.status == "completed" for h in hs.values())
    assert hs["B"]["step"][0] == hs["A"]["step"][-1] + 1
    assert hs["C"]["step"][0] == hs["B"]["step"][-1] + 1
    assert set(hs["B"].stages) == {3, 4} and set(hs["C"].stages) == {5}
    info_c = read_run_json(run_dir(tmp_path, "C") / "run.json")
    assert info_c["resumed_from"] == str(last_checkpoint(run_dir(tmp_path, "B")))
    assert (read_run_json(run_dir(tmp_path, "B") / "run.json")["scene"]["output"]["checkpoint"])
    # a parent re-made in a call re-makes its children, even with reuse
    again = run_many([a, b, c], tmp_path, progress=False, scheduler="serial")
    assert all(h.info.get("reused") for h in again.values())
    rerun = run_many([RunSpec("A", a.scene), b], tmp_path, progress=False, scheduler="serial",
                     reuse=False)
    assert not rerun["B"].info.get("reused")
    with pytest.raises(ValueError, match="cycle"):
        run_many([RunSpec("x", a.scene, resume_from="y"), RunSpec("y", a.scene, resume_from="x")],
                 tmp_path, progress=False)
    with pytest.raises(ValueError, match="neither a spec"):
        run_many([RunSpec("z", a.scene, resume_from="nowhere")], tmp_path, progress=False)


def test_a_failed_run_does_not_stop_the_others(tmp_path, caplog):
    bad = scene([{"kind": "isostatic", "to_density": 0.68}, {"kind": "unload"}])
    bad["stepping"].update(max_iterations=2, tolerance=1e-10, max_cutbacks=1)
    specs = [RunSpec("bad", bad),
             RunSpec("bad_child", scene([probe_stage(1.25, 0.005)]), resume_from="bad",
                     relative=True),
             RunSpec("good", scene([{"kind": "uniaxial", "to_Ez": -0.01}]))]
    with caplog.at_level("WARNING", logger="powdercompact.studies"):
        hs = run_many(specs, tmp_path, progress=False, max_workers=2)
    assert hs["good"].status == "completed" and len(hs["good"]) > 0
    assert hs["bad"].status == "failed" and "no convergence" in hs["bad"].info["message"]
    assert read_run_json(run_dir(tmp_path, "bad") / "run.json")["status"] == "failed"
    assert hs["bad_child"].status == "failed" and hs["bad_child"].info["skipped"]
    assert "run bad failed" in caplog.text
    # a failed run is never reused
    assert not run_many(specs[:1], tmp_path, progress=False,
                        scheduler="serial")["bad"].info.get("reused")


# -- yield points ------------------------------------------------------------------------------

def bilinear(k=1000.0, plateau=1.0, step=1e-4, n=60, psi_pi=1.5, hardening=0.0):
    """A synthetic re-loading history along psi: stress k e up to the plateau, then flat."""
    e = step * np.arange(n + 1)
    sigma = np.minimum(k * e, plateau + hardening * np.maximum(e - plateau / k, 0.0))
    c, s = math.cos(psi_pi * math.pi), math.sin(psi_pi * math.pi)
    # stresses along a fixed direction in (Sr, Sz): sigma is their norm
    u = np.array([0.6, 0.8])
    return {"Er": e * c, "Ez": e * s, "Sr_sy": sigma * u[0], "Sz_sy": sigma * u[1]}


def test_offset_yield_of_a_bilinear_history_is_analytic():
    h = bilinear()
    p = yield_point(h, "offset", 0.002)
    assert p.stress == pytest.approx(1.0, abs=1e-9)
    assert p.strain == pytest.approx(0.003, abs=1e-9)
    assert (p.Sr_sy, p.Sz_sy) == pytest.approx((0.6, 0.8), abs=1e-9)
    assert p.slope == pytest.approx(1000.0, rel=1e-9) and abs(p.e0) < 1e-12
    assert p.index == pytest.approx(30.0, abs=1e-6)
    assert (p.dEr, p.dEz) == pytest.approx((0.0, -1.0), abs=1e-12)
    index, Sr, Sz, dEr, dEz = p  # unpacks as the five documented values
    assert (Sr, Sz) == (p.Sr_sy, p.Sz_sy)
    # the offset point between two rows, on a hardening branch: the analytic crossing
    hh = bilinear(step=1.3e-4, hardening=50.0, psi_pi=1.25)
    q = yield_point(hh, "offset", 0.002)
    # sigma = 1 + 50 (e - 0.001); offset: e - sigma / 1000 = 0.002
    e_y = (0.002 + (1.0 - 50 * 0.001) / 1000) / (1 - 50.0 / 1000)
    assert q.strain == pytest.approx(e_y, abs=1e-9)
    assert q.stress == pytest.approx(1.0 + 50 * (e_y - 0.001), abs=1e-9)
    assert (q.dEr, q.dEz) == pytest.approx((-math.sqrt(0.5), -math.sqrt(0.5)), abs=1e-12)


def test_plateau_yield_of_a_bilinear_history_is_analytic():
    p = yield_point(bilinear(), "plateau")
    assert p.stress == pytest.approx(1.0, abs=1e-9)
    assert p.strain == pytest.approx(0.001, abs=1e-9)
    assert p.index == 10.0
    q = yield_point(bilinear(hardening=20.0), "plateau", fraction=0.05)
    assert q.stress == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(YieldNotFound):
        yield_point(bilinear(hardening=100.0), "plateau", fraction=0.05)


def test_a_yield_point_tells_its_mean_and_deviatoric_stress():
    """Sm = (2 Sr + Sz) / 3 and S = Sz - Sr (the paper's eqs. 6-7) of a point at Sr = 0.3,
    Sz = 0.9: 0.5 and 0.6, exactly."""
    p = YieldPoint(0.0, 0.3, 0.9, 0.0, -1.0)
    assert (p.Sm_sy, p.S_sy) == pytest.approx((0.5, 0.6), rel=1e-15)


def test_yield_point_with_a_start_row_and_a_short_history():
    h = bilinear()
    rows = {k: v[1:] for k, v in h.items()}
    start = {k: float(v[0]) for k, v in h.items()}
    p = yield_point(rows, "offset", start=start)
    assert p.strain == pytest.approx(0.003, abs=1e-9) and p.index == pytest.approx(29.0)
    short = {k: v[:15] for k, v in h.items()}
    with pytest.raises(YieldNotFound, match="re-load further"):
        yield_point(short, "offset", 0.002)
    with pytest.raises(ValueError, match="method"):
        yield_point(h, "secant")


def test_real_probe_yields_at_the_loading_point(tmp_path):
    """Isostatic precompact to density 0.70 (level 0), unloaded, re-loaded along psi = 1.25 pi
    (the precompaction path): it yields where the compaction stopped, the paper's corner.
    Measured: Sm at yield within 0.5 % of the precompact's final Sm (offset and plateau); the
    band asserted is 5 %."""
    base = {**LEVEL0, "stepping": dict(STEPS)}
    specs = probe_specs(base, "isostatic", 0.70, directions=(1.25,))
    hs = run_many(specs, tmp_path, scheduler="serial", progress=False)
    pre = hs[precompact_name("isostatic", 0.70)]
    load = pre.stage(1)
    Sm_load = float(load["Sm_sy"][-1])
    assert load["density"][-1] == pytest.approx(0.70, abs=1e-12)
    assert abs(pre["Sm_sy"][-1]) < 1e-4 * Sm_load  # unloaded
    for method in ("offset", "plateau"):
        ys = yield_surface(hs, "isostatic", 0.70, method=method, directions=(1.25,))
        assert not ys.missing
        assert ys.Sm[0] == pytest.approx(Sm_load, rel=0.05), method
        assert (ys.Sr[0], ys.Sz[0]) == pytest.approx(ys.loading_point, rel=0.05)
        assert ys.normals[0] == pytest.approx(ys.loading_normal, abs=1e-9)
    p = ys.points[0]
    assert 6e-4 <= p.strain <= 3e-3  # the paper's plateau range, 6e-4 to 2e-3


def test_yield_surface_radial_and_uniaxial_probes(tmp_path):
    """A closed-die precompact (level 1: on level 0 a node of the coarse pole touches the wall
    while re-loading uniaxially and the response stiffens) probed along Sz = 0, psi = pi and
    Sr = 0; the uniaxial probe yields at the loading point (a closed-die path has Sr small)."""
    base = {"mesh": {"level": 1, "surface_refinement": 1}, "stepping": dict(STEPS)}
    dirs = ("Sz=0", 1.0, "Sr=0")
    specs = probe_specs(base, "closed_die", 0.69, directions=dirs, strain=0.006)
    assert [s.name for s in specs] == ["closed_die_0.69", "closed_die_0.69_Sz0",
                                       "closed_die_0.69_psi1", "closed_die_0.69_Sr0"]
    hs = run_many(specs, tmp_path, progress=False)
    assert all(h.status == "completed" for h in hs.values())
    ys = yield_surface(hs, "closed_die", 0.69, directions=dirs)
    assert not ys.missing and ys.Sz[0] == 0.0 and ys.Sr[2] == 0.0
    assert np.all(ys.Sr[:2] > 0) and ys.Sz[2] > 0
    np.testing.assert_allclose(np.hypot(*ys.normals.T), 1.0)
    assert ys.normals[1] == pytest.approx((-1.0, 0.0), abs=1e-12)  # psi = pi: (2 dEr, 0)
    assert ys.loading_normal == pytest.approx((0.0, -1.0), abs=1e-12)  # closed die
    assert ys.Sz[2] == pytest.approx(ys.loading_point[1], rel=0.05)
    scenes = {s.name: read_run_json(run_dir(tmp_path, s.name) / "run.json")["scene"]
              for s in specs}
    assert scenes["closed_die_0.69_Sz0"]["walls"] == {"top": False, "lateral": True}
    assert scenes["closed_die_0.69_Sr0"]["walls"] == {"top": True, "lateral": False}


def test_probes_keep_the_wall_tables_of_the_walls_they_load():
    """A base with [walls.<label>] tables (friction on both contacts): the precompact keeps
    both, each probe the walls its stage has (Sz = 0: the lateral one; Sr = 0: the top one; a
    proportional probe both), so every scene is valid (a table for a wall no stage has is
    refused, docs/scene.md) and each loaded wall keeps its friction."""
    walls = {"top": {"friction": "sticking"}, "lateral": {"friction": {"coulomb": 0.3}}}
    specs = probe_specs({"mesh": {"level": 1}, "walls": walls}, "closed_die", 0.8,
                        directions=("Sz=0", 1.25, "Sr=0"))
    kept = {s.name: s.scene.get("walls") for s in specs}
    assert kept == {"closed_die_0.8": walls, "closed_die_0.8_Sz0": {"lateral": walls["lateral"]},
                    "closed_die_0.8_psi1.25": walls, "closed_die_0.8_Sr0": {"top": walls["top"]}}
    for s in specs:
        friction = Scene.model_validate(s.scene).wall_friction()
        assert {w: f.to_scene() for w, f in friction.items()} == {
            w: v["friction"] for w, v in kept[s.name].items()}
    assert "walls" not in probe_specs({"mesh": {"level": 1}}, "isostatic", 0.8)[1].scene


def test_probe_specs_cover_the_paper_directions():
    specs = probe_specs({"mesh": {"level": 2}}, "isostatic", 0.8)
    pre, probes = specs[0], specs[1:]
    assert pre == precompact_spec({"mesh": {"level": 2}}, "isostatic", 0.8)
    assert [p.name for p in probes] == [probe_name(pre.name, d) for d in DIRECTIONS]
    assert all(p.resume_from == pre.name and p.relative for p in probes)
    for p in specs:
        Scene.model_validate(p.scene)  # every scene is valid as given
    assert Scene.model_validate(pre.scene).output.checkpoint
    stages = [p.scene["load"]["stage"][0] for p in probes]
    assert stages[0] == {"kind": "radial", "to_Er": -0.01}
    assert stages[-1] == {"kind": "uniaxial", "to_Ez": -0.01}
    assert stages[1] == {"kind": "proportional", "psi_pi": 1.0, "to_Er": -0.01}
    # a proportional target becomes the density the path length reaches
    start = {"Er": -0.05, "Ez": -0.02, "density": 0.75}
    resolved = resolve_relative(probes[4].scene, start)["load"]["stage"][0]  # psi 1.25
    # the parent's density carried along the path length 0.01 (eq. 1): the ratio, so that the
    # meshed particle's volume (density 0.75 here, not the exact 2/3 e^0.12) carries over
    expected = 0.75 * math.exp(0.01 * 3 * math.sqrt(0.5))
    assert resolved == {"kind": "proportional", "psi_pi": 1.25,
                        "to_density": pytest.approx(expected, rel=1e-14)}
    with pytest.raises(ValueError):
        probe_stage("Sq=0", 0.01)


# -- isodensity --------------------------------------------------------------------------------

def linear_path(slope_m, slope_s, d_end=0.96, n=29, resumed=False):
    d = np.linspace(2 / 3, d_end, n + 1)[1:]
    info = {"status": "completed", **({"resumed_from": "x"} if resumed else {})}
    return History({"density": d, "Sm_sy": slope_m * (d - 2 / 3), "S_sy": slope_s * (d - 2 / 3)},
                   np.ones(n, np.int64), info)


def test_isodensity_interpolates_exactly():
    hs = {"p1": linear_path(2.0, -1.0), "p2": linear_path(3.0, 0.5), "short": linear_path(
        1.0, 1.0, d_end=0.75, n=5)}
    out = isodensity(hs, (0.7, 0.8, 0.95))
    for d, pts in out.items():
        x = d - 2 / 3
        want = [(2 * x, -x), (3 * x, 0.5 * x)] + ([(x, x)] if d <= 0.75 else [])
        np.testing.assert_allclose(pts, want, rtol=0, atol=1e-13)
    # the first increment lies past the density: the undeformed start (2/3, 0, 0) is used
    few = linear_path(1.0, 2.0, d_end=0.9, n=2)
    assert crossing(few, 0.7) == pytest.approx((0.7 - 2 / 3, 2 * (0.7 - 2 / 3)), abs=1e-14)
    assert crossing(linear_path(1.0, 2.0, d_end=0.9, n=2, resumed=True), 0.7) is None
    # a run that landed on its target density ends on it to the landing tolerance (1e-9),
    # possibly a rounding below it (0.9499999999999998): that reaches it
    landed = linear_path(1.0, 2.0, d_end=0.95 - 2e-16, n=4)
    assert crossing(landed, 0.95) == pytest.approx((0.95 - 2 / 3, 2 * (0.95 - 2 / 3)), abs=1e-13)
    assert crossing(linear_path(1.0, 2.0, d_end=0.95 - 1e-6, n=4), 0.95) is None


def test_path_specs_and_a_real_isodensity_point(tmp_path):
    specs = path_specs({"mesh": {"level": 3}})
    assert [s.name for s in specs] == [path_name(p, 0.95) for p in (1.0, 1.1, 1.25, 1.35, 1.5)]
    for s in specs:
        Scene.model_validate(s.scene)  # psi = 1.0 (Ez = 0) reaches 0.95 by Er alone
    small = path_specs({**LEVEL0, "stepping": dict(STEPS)}, psis=(1.25, 1.5), to_density=0.69)
    hs = run_many(small, tmp_path, scheduler="serial", progress=False)
    pts = isodensity(hs, (0.68,))[0.68]
    assert pts.shape == (2, 2) and np.all(pts[:, 0] > 0)
    for (Sm, _S), h in zip(pts, hs.values(), strict=True):
        assert min(h["Sm_sy"]) <= Sm <= max(h["Sm_sy"])
