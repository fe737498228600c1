"""Reproduce Ogbonna and Fleck (1995): every run, figure and number, in one call.

``run_paper(out)`` (the ``powdercompact paper`` command) builds the runs the paper's figures
need, runs them with :func:`powdercompact.studies.runs.run_many` (local processes, or a Dask
cluster with ``scheduler``), and writes into ``out``:

- ``runs/<name>/``: each run's history.csv, run.json and checkpoints (reused by a later call
  unless ``fresh``);
- ``figures/figNN.png`` and ``figNN.csv`` (the plotted data) for Figs. 4a, 4b, 6a (sphere,
  cylinder), 6b, 7, 8a, 8b, 10a, 10b, 11a, 11b, 12, 14, 15a, 15b, 16a, 16b with the comparator
  models the paper draws beside them (:mod:`.figures`), and ``fig5/`` through :mod:`.fig5`;
- ``report.md``: the paper's stated numbers against ours (:mod:`.report`).

The runs, the same in both modes: uniaxial sphere to Ez = -0.5; plane-strain cylinder,
uniaxial to Ez = -0.3; proportional paths psi/pi in PSIS to density 0.95, where psi = 1.25 pi
is the isostatic and 1.5 pi the closed-die run; precompacts (isostatic and closed die at 0.7,
0.8, 0.9) probed along every direction of ``probing.DIRECTIONS``. A full run makes them on the
sphere's default discretisation (FULL_LEVEL, FULL_SURFACE, FULL_EVENTS); quick mode on the
unrefined mesh QUICK_LEVEL with landed events (one level finer for the isostatic and
closed-die paths) with QUICK_DIRECTIONS probe directions in increments of
QUICK_PROBE_STEPPING, so that every figure has every series and every number a verdict; its
report sets each number beside the stored full run's
(``powdercompact/data/paper_full_values.json``, :mod:`.report.full_reference`), and a full run
rewrites that table. A figure whose runs failed is drawn with what there is; its title and the
report say what is missing.
"""

from __future__ import annotations

import importlib
import logging
import platform
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from types import SimpleNamespace

from powdercompact.comparators import MODELS
from powdercompact.io.markdown_html import write_html
from powdercompact.loadpaths import ClosedDie, Isostatic
from powdercompact.mesh.quarter_disk import QuarterDisk
from powdercompact.mesh.surface_layer import SurfaceLayerDisk
from powdercompact.paper import beyond
from powdercompact.paper import figures as F
from powdercompact.paper.fig5 import fig5
from powdercompact.paper.report import full_reference as R
from powdercompact.paper.report import validation_rows, write_report
from powdercompact.paper.report.errors import with_errors
from powdercompact.scene.model import SPHERE_DEFAULTS
from powdercompact.studies.runs.scenes import stage_path

log = logging.getLogger("powdercompact.paper.reproduce")

# A full reproduction runs the sphere's default discretisation (scene.model.SPHERE_DEFAULTS:
# level 1, the surface refined 8 times, contact events held implicitly; docs/accuracy.md).
FULL_LEVEL = SPHERE_DEFAULTS["mesh"]["level"]
FULL_SURFACE = SPHERE_DEFAULTS["mesh"]["surface_refinement"]
FULL_EVENTS = SPHERE_DEFAULTS["stepping"]["contact_events"]
# Quick mode: level 1 unrefined with landed events, the cheapest point of the front. Both
# modes run the isostatic and closed-die paths, whose pz_bar minima are checked, one level
# finer (MINIMA_REFINE): at level 1 the isostatic pz_bar has not turned up by density 0.95 (no
# minimum to check: unrefined, and with the surface x 8 its running median is still falling,
# 1.870 at -Ez = 0.118, where level 2 turns at 0.110) and the unrefined closed-die Ar/Az
# crossing leaves its bound (docs/validation.md, "The quick run against the full one").
QUICK_LEVEL = 1
MINIMA_REFINE = 1
QUICK_SURFACE, QUICK_EVENTS = 1, "land"
# Smooth mode (``--smooth``): level 3 with the surface refined 8 times and the contact events
# held implicitly, the calibration's most accurate level-3 point (docs/theory.md section 9)
SMOOTH_LEVEL = 3

MATERIAL = {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0}  # sigma_y/E = 1e-3 (sec. 3)
UNIAXIAL_EZ, CYLINDER_EZ = -0.5, -0.3  # ends of the uniaxial sphere and cylinder runs
DENSITY = 0.95  # end of the proportional paths (Fig. 12's densest isodensity curve)
PSIS = (1.0, 1.1, 1.25, 1.35, 1.5)
QUICK_PSIS = PSIS
ISOSTATIC_PSI, CLOSED_DIE_PSI = Isostatic.psi_pi, ClosedDie.psi_pi
PRECOMPACTS = tuple((k, d) for k in ("isostatic", "closed_die") for d in (0.7, 0.8, 0.9))
QUICK_PRECOMPACTS = PRECOMPACTS
ISODENSITIES = (0.7, 0.8, 0.95)
# Quick probes: the full set without 1.0 and 1.03 pi (radial straining, beside 1.15 pi); kept
# are the directions either side of each precompaction path (1.15, 1.25, 1.35 about the
# isostatic 1.25 pi; 1.47, 1.5 and Sr = 0 about the closed die's 1.5 pi) that the corner
# check needs, and the two ends of the surface (Sz = 0, Sr = 0).
QUICK_DIRECTIONS = ("Sz=0", 1.15, 1.25, 1.35, 1.47, 1.5, "Sr=0")
PROBE_STRAIN = 6e-3  # past the plateau (6e-4 to 2e-3, sec. 4.4) and the 0.002 offset
# Quick probes take increments of at most PROBE_STRAIN / 20 (full: / 40, probing.probe_specs),
# about half the increments, the knee still crossed in about ten
QUICK_PROBE_STEPPING = {"initial_increment": PROBE_STRAIN / 50,
                        "max_increment": PROBE_STRAIN / 20}
YIELD_METHOD, YIELD_OFFSET = "offset", 2e-3  # yield at 0.002 plastic strain (sec. 4.4)
WITH_FIG5 = True
WITH_BEYOND = True  # the axisymmetric cell beside the 3D cells (paper/beyond.py)
# Fig. 5 draws the fields at level 3 in a full run (the interior's plastic zones need its
# cells), and the beyond section sets the level-3 axisymmetric cell, unrefined with landed
# events as the octants are, beside the 3D cells; a quick run makes both at its own level.
FIG5_LEVEL = 3
BEYOND_LEVEL = 3


@dataclass(frozen=True)
class Plan:
    """What one reproduction runs (see the module docstring for the two sets)."""

    quick: bool
    level: int  # mesh level of every run but the two below
    minima_level: int  # of the isostatic and closed-die paths (their pz_bar minima)
    surface: int  # [mesh] surface_refinement of every run
    events: str  # [stepping] contact_events of every run
    uniaxial_Ez: float
    cylinder_Ez: float
    density: float
    psis: tuple[float, ...]
    precompacts: tuple[tuple[str, float], ...]
    directions: tuple | None  # probe directions; None: all of probing.DIRECTIONS
    isodensities: tuple[float, ...]
    probe_stepping: dict | None = None  # the probes' [stepping]; None: probing's default
    smooth: bool = False  # the smooth mode's level 3 with the full run's surface and events

    def base(self, level: int, kind: str = "sphere") -> dict:
        """The model tables of this plan's runs on mesh ``level``."""
        return base_scene(level, kind, self.surface, self.events)


def plan(quick: bool, smooth: bool = False) -> Plan:
    """The same runs in both modes; quick ones on a coarser mesh with fewer probes."""
    if quick:
        surface, events = (FULL_SURFACE, FULL_EVENTS) if smooth else (QUICK_SURFACE,
                                                                      QUICK_EVENTS)
        return Plan(True, QUICK_LEVEL, QUICK_LEVEL + MINIMA_REFINE, surface, events,
                    UNIAXIAL_EZ, CYLINDER_EZ, DENSITY, QUICK_PSIS, QUICK_PRECOMPACTS,
                    QUICK_DIRECTIONS, ISODENSITIES, dict(QUICK_PROBE_STEPPING), smooth)
    level = SMOOTH_LEVEL if smooth else FULL_LEVEL
    minima = level if smooth else level + MINIMA_REFINE
    return Plan(False, level, minima, FULL_SURFACE, FULL_EVENTS, UNIAXIAL_EZ, CYLINDER_EZ,
                DENSITY, PSIS, PRECOMPACTS, None, ISODENSITIES, smooth=smooth)


def base_scene(level: int, kind: str = "sphere", surface: int = FULL_SURFACE,
               events: str = FULL_EVENTS) -> dict:
    """The model tables every run shares: geometry, the mesh level and surface refinement,
    the contact events' treatment and the paper's material."""
    return {"geometry": {"kind": kind},
            "mesh": {"level": level, "surface_refinement": surface},
            "stepping": {"contact_events": events}, "material": dict(MATERIAL)}


def _import(module: str):
    try:
        return importlib.import_module(f"powdercompact.studies.{module}")
    except ImportError as exc:
        log.warning("powdercompact.studies.%s is not available (%s): its figures will be "
                    "missing", module, exc)
        return None


def api() -> SimpleNamespace:
    """The study modules this one drives (None for one that is not there)."""
    return SimpleNamespace(runs=_import("runs"), probing=_import("probing"),
                           isodensity=_import("isodensity"))


# -- the runs -----------------------------------------------------------------------------------

@dataclass
class Groups:
    """Which run names play which part: the figures and the report read runs through this."""

    uniaxial: str = "uniaxial"
    cylinder: str = "cylinder"
    paths: dict[float, str] = field(default_factory=dict)  # psi/pi -> name
    probes: dict[tuple[str, float], list[str]] = field(default_factory=dict)
    directions: dict[tuple[str, float], list] = field(default_factory=dict)
    # the beyond section's precompacts with friction: (law, kind, density) -> the precompact's
    # run name, then its probes' (probed along the paper's directions)
    friction_probes: dict[tuple[str, str, float], list[str]] = field(default_factory=dict)


def _psi_of(scene: dict) -> float | None:
    return stage_path(scene["load"]["stage"][0]).psi_pi


def _path_specs(A, base: dict, p: Plan):
    """The proportional paths, the isostatic and closed-die ones on ``p.minima_level``."""
    fine = p.base(p.minima_level)
    return [spec for psi in p.psis
            for spec in _path_spec(A, fine if psi in (ISOSTATIC_PSI, CLOSED_DIE_PSI) else base,
                                   psi, p.density)]


def _path_spec(A, base: dict, psi: float, density: float) -> list:
    iso = A.isodensity
    if iso is not None and hasattr(iso, "path_specs"):
        return list(iso.path_specs(base, [psi], density))
    return [A.runs.RunSpec(f"psi_{psi:g}", {**base, "load": {"stage": [
        {"kind": "proportional", "psi_pi": psi, "to_density": density}]}})]


def _directions(A, p: Plan) -> list:
    return list(A.probing.DIRECTIONS if p.directions is None else p.directions)


def build_specs(A, p: Plan) -> tuple[list, Groups]:
    """The RunSpecs of plan ``p`` and the Groups that name their parts."""
    RunSpec, g = A.runs.RunSpec, Groups()
    base = p.base(p.level)
    specs = [RunSpec(g.uniaxial, {**base, "load": {"stage": [
                {"kind": "uniaxial", "to_Ez": p.uniaxial_Ez}]}}),
             RunSpec(g.cylinder, {**p.base(p.level, "cylinder"), "load": {"stage": [
                {"kind": "uniaxial", "to_Ez": p.cylinder_Ez}]}})]
    for spec in _path_specs(A, base, p):
        g.paths[round(_psi_of(spec.scene), 6)] = spec.name
        specs.append(spec)
    if A.probing is not None:
        directions = _directions(A, p)
        for kind, d in p.precompacts:
            runs = list(A.probing.probe_specs(base, kind, d, directions, PROBE_STRAIN,
                                              stepping=p.probe_stepping))
            g.probes[(kind, d)] = [s.name for s in runs]  # the precompact, then its probes
            g.directions[(kind, d)] = directions
            specs += runs
        if WITH_BEYOND and not p.smooth:
            for key, runs in beyond.friction_yield_specs(
                    A.probing, base, directions, PROBE_STRAIN, p.probe_stepping).items():
                g.friction_probes[key] = [s.name for s in runs]
                specs += runs
    return specs, g


# -- from runs to figures ------------------------------------------------------------------------

def _ok(histories, name):
    h = histories.get(name)
    return h if h is not None and h.status == "completed" and len(h) else None


def _surfaces(A, histories, g: Groups) -> dict:
    """{(kind, density): SurfaceData} of the paper's precompacts."""
    return {(kind, d): s for (kind, d), names in g.probes.items()
            if (s := _surface(A, histories, names, kind, d, g.directions.get((kind, d))))
            is not None}


def _friction_surfaces(A, histories, g: Groups, surfaces: dict) -> dict:
    """{(law, kind, density): SurfaceData} of the beyond section's precompacts with friction,
    the frictionless ones the paper's own (``surfaces``)."""
    out = {("frictionless", kind, d): s for (kind, d), s in surfaces.items()}
    for (law, kind, d), names in g.friction_probes.items():
        s = _surface(A, histories, names, kind, d, g.directions.get((kind, d)), names[0])
        if s is not None:
            out[(law, kind, d)] = s
    return out


def _surface(A, histories, names, kind, d, directions, name=None):
    """The SurfaceData of one precompact (its run ``name``, default the paper's name) and its
    probes, None where it cannot be built (the figures and the report say it is missing)."""
    runs = {n: histories[n] for n in names if n in histories}
    try:
        raw = A.probing.yield_surface(runs, kind, d, method=YIELD_METHOD,
                                      offset=YIELD_OFFSET, directions=directions, name=name)
    except Exception as exc:  # a surface that cannot be built is reported missing
        log.warning("yield surface %s: %s", name or f"{kind} {d:g}", exc)
        return None
    s = F.as_surface(raw, kind, d, _plateau_strains(A, runs, kind, d, directions, name))
    return s if s is not None and len(s.Sr) else None


def _plateau_strains(A, runs, kind, d, directions, name=None):
    """Path strain at the start of each probe's plateau (sec. 4.4: 6e-4 to 2e-3), NaN where
    the plateau definition finds none; None if the surface cannot be built that way."""
    try:
        plateau = A.probing.yield_surface(runs, kind, d, method="plateau",
                                          directions=directions, name=name)
    except Exception as exc:
        log.info("plateau strains %s %g: %s", kind, d, exc)
        return None
    points = getattr(plateau, "points", None) or []
    return [float("nan") if pt is None else float(pt.strain) for pt in points] or None


def _isodensity(A, histories, g: Groups, p: Plan) -> dict:
    if A.isodensity is None or not hasattr(A.isodensity, "isodensity"):
        return {}
    runs = {n: histories[n] for n in g.paths.values() if _ok(histories, n) is not None}
    try:
        return dict(A.isodensity.isodensity(runs, list(p.isodensities)))
    except Exception as exc:
        log.warning("isodensity curves: %s", exc)
        return {}


def _models() -> dict:
    names = MODELS.names()
    return {n: MODELS.get(n)() for n in ("laptev", "helle", "fleck", "gurson") if n in names}


def make_figures(directory: Path, roles: dict, paths: dict, surfaces: dict, iso: dict,
                 p: Plan) -> list[F.FigureResult]:
    """Every figure but Fig. 5 from the role histories, paths {psi: History}, surfaces and
    isodensity curves."""
    m, d = _models(), Path(directory)
    yield_models = {k: m[k] for k in ("fleck", "gurson") if k in m}
    uni, cyl, iso_h, cd = (roles.get(k) for k in ("uniaxial", "cylinder", "isostatic",
                                                   "closed_die"))
    dens = tuple(sorted({dd for _, dd in PRECOMPACTS}))
    return [
        F.fig4a(uni, d / "fig4a.png"),
        F.fig4b(uni, d / "fig4b.png", m.get("laptev")),
        F.fig6a_sphere(uni, d / "fig6a_sphere.png"),
        F.fig6a_cylinder(cyl, d / "fig6a_cylinder.png", uni),
        F.fig6b(uni, cyl, d / "fig6b.png"),
        F.fig7(iso_h, cd, d / "fig7.png", m.get("helle")),
        F.fig8a(iso_h, cd, d / "fig8a.png"),
        F.fig8b(iso_h, cd, d / "fig8b.png", m.get("helle")),
        F.fig10a(paths, d / "fig10a.png", PSIS),
        F.fig10b(paths, d / "fig10b.png", PSIS),
        F.fig11a(paths, d / "fig11a.png", PSIS),
        F.fig11b(paths, d / "fig11b.png", PSIS),
        F.fig12(iso, d / "fig12.png", (0.7, 0.8, 0.95)),
        F.fig14(surfaces, d / "fig14.png", yield_models),
        F.fig15(surfaces, d / "fig15a.png", yield_models, "rz", dens),
        F.fig15(surfaces, d / "fig15b.png", yield_models, "ms", dens),
        F.fig16(surfaces, d / "fig16a.png", yield_models, "isostatic", dens),
        F.fig16(surfaces, d / "fig16b.png", yield_models, "closed_die", dens),
    ]


def _fig5(out: Path, p: Plan) -> list[F.FigureResult]:
    captions = ("Shape of the particle's section at several Ez, uniaxial compression.",
                "Effective plastic strain, uniaxial compression, Ez = -0.025.",
                "Effective plastic strain, isostatic straining, Ez = -0.025.")
    names = ("fig5a", "fig5b", "fig5c")
    try:
        pngs = fig5(out / "fig5", level=p.level if p.quick else FIG5_LEVEL, quick=p.quick)
    except Exception as exc:  # the other figures stand without it
        log.warning("Fig. 5 failed: %s", exc)
        return [F.FigureResult(n, out / "fig5" / f"{n}.png", None, c, [f"Fig. 5 run: {exc}"])
                for n, c in zip(names, captions, strict=True)]
    return [F.FigureResult(n, Path(png), None, c)
            for n, png, c in zip(names, pngs, captions, strict=True)]


def _beyond(out: Path, p: Plan, A, scheduler, fresh) -> list[F.FigureResult]:
    try:
        return beyond.section(out, A.runs, p.quick, p.level if p.quick else BEYOND_LEVEL,
                              p.base(p.level), _models().get("helle"),
                              scheduler=scheduler, reuse=not fresh)
    except Exception as exc:  # the paper's own figures stand without them
        log.warning("beyond section failed: %s", exc)
        return [F.FigureResult(n, out / "figures" / f"{n}.png", None, "beyond the paper",
                               [f"beyond run: {exc}"]) for n in beyond.FIGURES]


def _run_table(histories) -> list[dict]:
    return [{"name": n, "status": h.status or "?", "increments": len(h),
             "wall_time_s": float(h.info.get("wall_time_s", 0.0)),
             "reused": bool(h.info.get("reused")), "message": h.info.get("message", "")}
            for n, h in histories.items()]


def _mesh_text(p: Plan) -> str:
    """The meshes of plan ``p`` in words, for the report's first line."""
    def one(level):
        try:
            disk = (QuarterDisk(level=level) if p.surface == 1 else
                    SurfaceLayerDisk(level=level, surface_refinement=p.surface))
            return f"mesh level {level} ({len(disk.cells)} elements)"
        except Exception as exc:  # the header then names the level only
            log.info("mesh size at level %d: %s", level, exc)
            return f"mesh level {level}"
    surface = (f", the surface refined {p.surface} times" if p.surface > 1 else
               ", the surface unrefined")
    surface += (", contact events held implicitly" if p.events == "implicit" else
                ", contact events landed") + (" (smooth mode)" if p.smooth else "")
    if p.minima_level == p.level:
        return one(p.level) + surface
    return (f"{one(p.level)}, {one(p.minima_level)} for the isostatic and closed-die paths "
            "(their pz_bar minima)" + surface)


def _full_reference(out: Path, rows, info) -> dict | None:
    """A full run stores its numbers (package table and ``out/full_values.json``); a quick
    run reads the stored ones to compare with."""
    if info["mode"] == "quick":
        return R.load_full_values()
    table = R.full_values_table(rows, info)
    # the package's table is the plain full run's: a quick run is the plain one, coarser
    stores = (out / "full_values.json",) if info.get("smooth") else (R.FULL_VALUES,
                                                                 out / "full_values.json")
    for path in R.store_full_values(table, stores):
        log.info("paper: full-run values written to %s", path)
    return None


def run_paper(out, quick: bool = False, fresh: bool = False, scheduler=None,
              smooth: bool = False) -> Path:
    """Run everything, write the figures and the report into ``out``; returns report.md.

    ``smooth``: every run at SMOOTH_LEVEL with the full run's surface and events; such a run
    neither stores its numbers in the package nor redraws Fig. 5 and the beyond section."""
    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    A, p = api(), plan(quick, smooth)
    specs, g = build_specs(A, p)
    log.info("paper (%s, mesh level %d): %d runs", "quick" if quick else "full", p.level,
             len(specs))
    histories = A.runs.run_many(specs, out, scheduler=scheduler, reuse=not fresh,
                                progress=True)
    paths = {psi: _ok(histories, n) for psi, n in g.paths.items()}
    roles = {"uniaxial": _ok(histories, g.uniaxial), "cylinder": _ok(histories, g.cylinder),
             "isostatic": paths.get(ISOSTATIC_PSI), "closed_die": paths.get(CLOSED_DIE_PSI)}
    surfaces = _surfaces(A, histories, g) if A.probing is not None else {}
    iso = _isodensity(A, histories, g, p)
    log.info("paper: drawing figures")
    figs = make_figures(out / "figures", roles, paths, surfaces, iso, p)
    if WITH_FIG5 and not smooth:
        log.info("paper: Fig. 5")
        figs += _fig5(out, p)
    if WITH_BEYOND and not smooth:
        log.info("paper: beyond the axisymmetric cell")
        figs += _beyond(out, p, A, scheduler, fresh)
        figs += beyond.yield_figures(out / "figures",
                                     _friction_surfaces(A, histories, g, surfaces))
    rows = with_errors(validation_rows(roles, surfaces), roles, surfaces, validation_rows)
    info = {"mode": "quick" if quick else "full", "mesh_level": p.level, "smooth": smooth,
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "mesh": _mesh_text(p), "n_directions": len(_directions(A, p))
            if A.probing is not None else None,
            "python": platform.python_version(), "runs": _run_table(histories),
            "wall_time_s": time.perf_counter() - t0,
            "modules_missing": [k for k, v in vars(A).items() if v is None]}
    reference = _full_reference(out, rows, info)
    report = write_report(out / "report.md", rows, figs, info, reference)
    write_html(report)
    log.info("paper: report %s (%.0f s)", report, info["wall_time_s"])
    return report
