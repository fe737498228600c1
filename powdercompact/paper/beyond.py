"""The "beyond" section of ``powdercompact paper``: the axisymmetric cell beside the true 3D cells.

For uniaxial (free lateral walls), closed-die and isostatic compaction, two figures each: pz
against -Ez and Sm against density, one curve per cell: the paper's axisymmetric cell and every
3D array the scene schema accepts (``[geometry] array`` of ``kind = "sphere3d"``: the simple
cubic cell, and the body- and face-centred ones once the schema has them), beside Helle's eq. 9
on the Sm figures. docs/beyond.md discusses the differences with the measured numbers.

The Fischmeister-Arzt data the paper quotes (bronze powder, its Fig. 8b) are specific contact
areas against density, given in the paper only as plotted points; they are not in this
repository, so these figures do not draw them (their notes say so).

The runs are their own (``runs/beyond_<cell>_<path>``): quick mode puts the octant at
QUICK_LEVEL_3D, a full reproduction at FULL_LEVEL_3D; the axisymmetric cell takes the paper's
level of the mode.

Friction at the contacts (issue 30; docs/beyond.md, "Friction at the contacts"), the
axisymmetric cell on the reproduction's own discretisation with Coulomb mu = 0.1, 0.3 or
sticking contacts beside the paper's frictionless ones: Sm against density on the closed-die
and isostatic paths (Figs. 7-8 with friction), a/R0 and pz against -Ez on the uniaxial path
(Fig. 4), and the yield surfaces of the isostatic and closed-die precompacts at densities 0.8
and 0.9 (Figs. 15-16; their runs go with the paper's probes, :func:`friction_yield_specs`).
"""

from __future__ import annotations

import copy
import logging
import typing
from pathlib import Path

import numpy as np

from powdercompact.paper.figures.colours import MODEL_COLOURS
from powdercompact.paper.figures.common import (
    DENSITY_0,
    SIGNED_NOTE,
    Curve,
    FigureResult,
    columns,
)
from powdercompact.paper.figures.drawing import draw
from powdercompact.paper.figures.yield_surfaces import surface_curve
from powdercompact.scene import Scene, SceneError
from powdercompact.scene.geometry import Geometry

log = logging.getLogger("powdercompact.paper.beyond")

QUICK_LEVEL_3D = 0  # the octant's level in quick mode (32 cells)
FULL_LEVEL_3D = 1  # and in a full reproduction (256 cells; level 2 costs 8-10x)
# The three paths; the 3D cells start sparser (pi/6 against 2/3), so the compaction paths stop
# at a density both cells reach in a few minutes at FULL_LEVEL_3D.
PATHS = {"uniaxial": {"kind": "uniaxial", "to_Ez": -0.3},
         "closed_die": {"kind": "closed_die", "to_density": 0.8},
         "isostatic": {"kind": "isostatic", "to_density": 0.85}}
PATH_TITLES = {"uniaxial": "uniaxial (free lateral walls)", "closed_die": "closed die",
               "isostatic": "isostatic"}
CELL_STYLES = ("-", "--", "-.", ":")  # axisymmetric, then the arrays in schema order
FISCHMEISTER_ARZT = "Fischmeister-Arzt data: not in this repository (docs/beyond.md)"
# Friction at the contacts (issue 30; docs/beyond.md, "Friction at the contacts"): the
# axisymmetric cell's densification with the same law on both walls, contact events held
# implicitly in every run (the frictionless one too, so that the curves differ by friction).
FRICTION_LAWS = {"frictionless": None, "mu = 0.1": {"coulomb": 0.1},
                 "mu = 0.3": {"coulomb": 0.3}, "sticking": "sticking"}
FRICTION_PATHS = {"closed_die": {"kind": "closed_die", "to_density": 0.9},
                  "isostatic": {"kind": "isostatic", "to_density": 0.9}}
# the uniaxial contact measures with friction at the top wall (the paper's Fig. 4, with friction;
# the lateral walls are free): a/R0 and pz/sigma_y against -Ez to the paper's end, Ez = -0.5
FRICTION_UNIAXIAL = {"kind": "uniaxial", "to_Ez": -0.5}
FRICTION_CONTACT = {"a_R0": "contact radius a / R0", "pz_sy": "pz / sigma_y (top contact)"}
# the yield surfaces of the precompacts with friction (Figs. 15-16 with friction): the
# paper's probes (studies.probing) of each precompact, the same law on both contacts of the
# precompact and of each probe, on the paper's discretisation beside its frictionless surfaces
FRICTION_PRECOMPACTS = (("isostatic", 0.8), ("isostatic", 0.9), ("closed_die", 0.8),
                        ("closed_die", 0.9))
FRICTION_DENSITY_FIGURES = tuple(f"beyond_friction_{p}" for p in FRICTION_PATHS)
FRICTION_CONTACT_FIGURES = tuple(f"beyond_friction_uniaxial_{q}" for q in FRICTION_CONTACT)
FRICTION_YIELD_FIGURES = tuple(f"beyond_friction_yield_{k}"
                               for k in dict.fromkeys(k for k, _ in FRICTION_PRECOMPACTS))
FRICTION_FIGURES = FRICTION_DENSITY_FIGURES + FRICTION_CONTACT_FIGURES
FIGURES = tuple(f"beyond_{q}_{p}" for p in PATHS for q in ("pz", "Sm")) + FRICTION_FIGURES


def schema_arrays() -> tuple[str, ...]:
    """The arrays ``[geometry] array`` accepts (the scene schema's Literal), in its order."""
    out = []
    for arg in typing.get_args(Geometry.model_fields["array"].annotation):
        out += [a for a in typing.get_args(arg) if isinstance(a, str)]
    return tuple(out)


def cells() -> dict[str, dict]:
    """{cell name: geometry table}: the axisymmetric cell, then every 3D array."""
    out = {"axisymmetric": {"kind": "sphere"}}
    out.update({a: {"kind": "sphere3d", "array": a} for a in schema_arrays()})
    return out


def cell_label(cell: str) -> str:
    return {"axisymmetric": "axisymmetric cell (paper)",
            "simple_cubic": "3D simple cubic", "bcc": "3D BCC", "fcc": "3D FCC"}.get(
        cell, f"3D {cell}")


def run_name(cell: str, path: str) -> str:
    return f"beyond_{cell}_{path}"


def scene_of(cell: str, path: str, level: int) -> dict:
    """The scene table of one (cell, path): an H8/P0 octant at ``level`` for a 3D array, the
    axisymmetric cell's Q4/P0 quarter disk (the paper's element) at ``level`` otherwise, its
    surface unrefined and its contact events landed as the octant's are (like beside like)."""
    scene = {"geometry": dict(cells()[cell]),
             "mesh": {"element": "H8" if cell != "axisymmetric" else "Q4", "level": level},
             "material": {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0},
             "load": {"stage": [dict(PATHS[path])]}}
    if cell == "axisymmetric":
        scene["mesh"]["surface_refinement"] = 1
        scene["stepping"] = {"contact_events": "land"}
    return scene


def runs_on(cell: str, path: str) -> bool:
    """Whether the scene schema accepts ``cell`` on ``path`` (BCC and FCC refuse a free
    strain: uniaxial has none of their curves, docs/theory.md section 11)."""
    try:
        Scene.model_validate(scene_of(cell, path, 0))
    except SceneError:
        return False
    return True


def specs(runs_api, quick: bool, level_2d: int, base: dict) -> list:
    """RunSpecs of every (cell, path) the schema accepts: octants at the mode's 3D level, the
    axisymmetric cell at ``level_2d``; then the friction runs (the axisymmetric cell on the
    reproduction's model tables ``base``, every law of FRICTION_LAWS on every path of
    FRICTION_PATHS and uniaxial)."""
    level_3d = QUICK_LEVEL_3D if quick else FULL_LEVEL_3D
    return [runs_api.RunSpec(run_name(cell, path), scene_of(
                cell, path, level_2d if cell == "axisymmetric" else level_3d))
            for cell in cells() for path in PATHS if runs_on(cell, path)] + [
        runs_api.RunSpec(friction_run_name(law, path), friction_scene(law, path, base))
        for path in (*FRICTION_PATHS, "uniaxial") for law in FRICTION_LAWS]


def friction_run_name(law: str, path: str) -> str:
    slug = law.replace("mu = ", "mu").replace(".", "p").replace(" ", "")
    return f"beyond_friction_{slug}_{path}"


def friction_walls(law: str, walls=("top", "lateral")) -> dict:
    """The [walls] tables of ``law`` on ``walls`` (none for the frictionless contacts)."""
    if FRICTION_LAWS[law] is None:
        return {}
    return {"walls": {w: {"friction": FRICTION_LAWS[law]} for w in walls}}


def friction_scene(law: str, path: str, base: dict) -> dict:
    """The axisymmetric cell on the model tables ``base`` (the reproduction's: a full one's
    default discretisation, the paper's material) on ``path`` with the friction ``law`` on the
    walls it loads (both; the top one alone on the uniaxial path)."""
    stage = FRICTION_UNIAXIAL if path == "uniaxial" else FRICTION_PATHS[path]
    return {**copy.deepcopy(base), "load": {"stage": [dict(stage)]},
            **friction_walls(law, ("top",) if path == "uniaxial" else ("top", "lateral"))}


def friction_yield_name(law: str, kind: str, density: float) -> str:
    """The precompact's run name (its probes add their direction, studies.probing)."""
    return f"{friction_run_name(law, kind)}_{density:g}"


def friction_yield_specs(probing, base: dict, directions, strain: float,
                         stepping=None) -> dict:
    """{(law, kind, density): RunSpecs (the precompact, then its probes)} of every law of
    FRICTION_LAWS but the frictionless one (the paper's own precompacts) on every precompact
    of FRICTION_PRECOMPACTS, from the paper's model tables ``base``."""
    return {(law, kind, d): list(probing.probe_specs(
                {**base, **friction_walls(law)}, kind, d, directions, strain,
                stepping=stepping, name=friction_yield_name(law, kind, d)))
            for law in FRICTION_LAWS if FRICTION_LAWS[law] is not None
            for kind, d in FRICTION_PRECOMPACTS}


NEAREST_CONTACT_ARRAYS = ("bcc", "fcc")  # no wall normal to z: their pressure is p1_sy


def pressure_of(cell: str) -> tuple[str, str]:
    """(history column, curve label) of a cell's contact pressure on the pz figures: pz_sy on
    the wall normal to z, or the nearest contacts' p1_sy of a BCC or FCC cell."""
    if cell in NEAREST_CONTACT_ARRAYS:
        return "p1_sy", f"{cell_label(cell)}: nearest contacts (p1)"
    return "pz_sy", cell_label(cell)


def series(name: str) -> set[str]:
    """The curve labels figure ``name`` draws when every run it needs has completed."""
    if name in FRICTION_FIGURES:
        return set(FRICTION_LAWS)
    if name in FRICTION_YIELD_FIGURES:
        return {yield_label(law, d) for law in FRICTION_LAWS
                for k, d in FRICTION_PRECOMPACTS if name.endswith(k)}
    path = next(p for p in PATHS if name.endswith(p))
    on = [c for c in cells() if runs_on(c, path)]
    if name.startswith("beyond_pz_"):
        return {pressure_of(c)[1] for c in on}
    return {cell_label(c) for c in on} | {f"Helle eq. 9, density_0 = {DENSITY_0:g}"}


def _ok(h):
    return h if h is not None and getattr(h, "status", "completed") == "completed" \
        and columns(h) is not None else None


def figure_pz(path: str, histories: dict, png) -> FigureResult:
    """pz/sigma_y against -Ez on ``path``, one curve per cell."""
    curves, missing = [], []
    for k, cell in enumerate(cells()):
        if not runs_on(cell, path):
            continue
        c = columns(_ok(histories.get(run_name(cell, path))))
        key, label = pressure_of(cell)
        if c is None or key not in c:
            missing.append(f"{cell_label(cell)} run")
            continue
        curves.append(Curve(label, -c["Ez"], c[key],
                            {"ls": CELL_STYLES[k % len(CELL_STYLES)]}, path=path))
    name = f"beyond_pz_{path}"
    return draw(png, name, f"Beyond: mean contact pressure, {PATH_TITLES[path]}", "-Ez",
                "pz / sigma_y (contact normal to z)", curves, missing,
                f"Mean contact pressure on the wall normal to z against -Ez, "
                f"{PATH_TITLES[path]}: the paper's axisymmetric cell and the 3D cells.")


def figure_Sm(path: str, histories: dict, png, helle=None) -> FigureResult:
    """Sm/sigma_y against density on ``path``, one curve per cell, with Helle's eq. 9."""
    curves, missing = [], []
    for k, cell in enumerate(cells()):
        if not runs_on(cell, path):
            continue
        c = columns(_ok(histories.get(run_name(cell, path))))
        if c is None or "Sm_sy" not in c:
            missing.append(f"{cell_label(cell)} run")
            continue
        curves.append(Curve(cell_label(cell), c["density"], c["Sm_sy"],
                            {"ls": CELL_STYLES[k % len(CELL_STYLES)]}, path=path))
    if helle is not None:
        d = np.linspace(DENSITY_0, 0.9, 60)
        curves.append(Curve(f"Helle eq. 9, density_0 = {DENSITY_0:g}", d,
                            np.asarray(helle.predict("Py_sy(density)", d, density_0=DENSITY_0)),
                            {"color": MODEL_COLOURS["helle"], "ls": "--", "lw": 0.8}))
    else:
        missing.append("Helle model (not installed)")
    name = f"beyond_Sm_{path}"
    return draw(png, name, f"Beyond: mean stress, {PATH_TITLES[path]}", "density",
                "Sm / sigma_y (compression positive)", curves, missing,
                f"Macroscopic mean stress against relative density, {PATH_TITLES[path]}: the "
                f"paper's axisymmetric cell (initial density 2/3) and the 3D cells (simple "
                f"cubic pi/6), with Helle's eq. 9 (isostatic, random dense packing).",
                note=FISCHMEISTER_ARZT)


def figure_friction(path: str, histories: dict, png) -> FigureResult:
    """Sm/sigma_y against density on ``path`` for the axisymmetric cell, one curve per
    friction law at both contacts (the paper's Figs. 7-8 densification, with friction)."""
    curves, missing = [], []
    for k, law in enumerate(FRICTION_LAWS):
        c = columns(_ok(histories.get(friction_run_name(law, path))))
        if c is None or "Sm_sy" not in c:
            missing.append(f"{law} run")
            continue
        curves.append(Curve(law, c["density"], c["Sm_sy"],
                            {"ls": CELL_STYLES[k % len(CELL_STYLES)]}, path=path))
    return draw(png, f"beyond_friction_{path}", f"Beyond: friction at the contacts, "
                f"{PATH_TITLES[path]}", "density", "Sm / sigma_y (compression positive)",
                curves, missing,
                f"Macroscopic mean stress against relative density, {PATH_TITLES[path]}, the "
                "axisymmetric cell with the same friction law on both contacts (Coulomb mu = "
                "0.1, 0.3, sticking) beside the frictionless contacts of the paper.")


def figure_friction_contact(quantity: str, histories: dict, png) -> FigureResult:
    """``quantity`` (a_R0 or pz_sy) against -Ez on the uniaxial path, one curve per friction
    law at the top contact (the paper's Fig. 4, with friction)."""
    curves, missing = [], []
    for k, law in enumerate(FRICTION_LAWS):
        c = columns(_ok(histories.get(friction_run_name(law, "uniaxial"))))
        if c is None or quantity not in c:
            missing.append(f"{law} run")
            continue
        curves.append(Curve(law, -c["Ez"], c[quantity],
                            {"ls": CELL_STYLES[k % len(CELL_STYLES)]}, path="uniaxial"))
    what = FRICTION_CONTACT[quantity]
    return draw(png, f"beyond_friction_uniaxial_{quantity}", "Beyond: friction at the "
                f"contacts, uniaxial: {what.split(' (')[0]}", "-Ez", what, curves, missing,
                f"{what[0].upper()}{what[1:]} against -Ez, uniaxial compression (free lateral "
                "walls), the axisymmetric cell with the friction law at the top contact "
                "(Coulomb mu = 0.1, 0.3, sticking) beside the paper's frictionless contact.")


def yield_label(law: str, density: float) -> str:
    return f"{law}, density {density:g}"


def figure_friction_yield(kind: str, surfaces: dict, png) -> FigureResult:
    """The yield surfaces in (Sm, S) of the ``kind`` precompacts of FRICTION_PRECOMPACTS, one
    curve per friction law and density (Fig. 16 with friction); ``surfaces`` {(law, kind,
    density): figures.SurfaceData}."""
    curves, missing = [], []
    for k, law in enumerate(FRICTION_LAWS):
        for kk, d in FRICTION_PRECOMPACTS:
            if kk != kind:
                continue
            s = surfaces.get((law, kind, d))
            if s is None:
                missing.append(f"{yield_label(law, d)} surface")
                continue
            curves.append(surface_curve(s, "ms", yield_label(law, d),
                                        {"ls": CELL_STYLES[k % len(CELL_STYLES)]}))
    def decorate(ax):
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)

    return draw(png, f"beyond_friction_yield_{kind}", "Beyond: friction at the contacts, "
                f"yield surfaces of the {PATH_TITLES[kind]} precompacts", "Sm / sigma_y",
                "S / sigma_y", curves, missing,
                f"Yield surfaces in (Sm, S) of the {PATH_TITLES[kind]} precompacts at "
                "densities 0.8 and 0.9 (0.002 offset, the paper's section 4.4), the same "
                "friction law (Coulomb mu = 0.1, 0.3, sticking) on both contacts while "
                "compacting, unloading and probing, beside the paper's frictionless ones.",
                note=SIGNED_NOTE, decorate=decorate)


def make_figures(directory, histories: dict, helle=None) -> list[FigureResult]:
    """The beyond figures (FIGURES) from the beyond runs' histories {run name: History}."""
    d = Path(directory)
    out = []
    for path in PATHS:
        out.append(figure_pz(path, histories, d / f"beyond_pz_{path}.png"))
        out.append(figure_Sm(path, histories, d / f"beyond_Sm_{path}.png", helle))
    for path in FRICTION_PATHS:
        out.append(figure_friction(path, histories, d / f"beyond_friction_{path}.png"))
    for q in FRICTION_CONTACT:
        out.append(figure_friction_contact(q, histories, d / f"beyond_friction_uniaxial_{q}.png"))
    return out


def yield_figures(directory, surfaces: dict) -> list[FigureResult]:
    """The friction yield figures (FRICTION_YIELD_FIGURES) from {(law, kind, density):
    SurfaceData}."""
    return [figure_friction_yield(name.removeprefix("beyond_friction_yield_"), surfaces,
                                  Path(directory) / f"{name}.png")
            for name in FRICTION_YIELD_FIGURES]


def section(out, runs_api, quick: bool, level_2d: int, base: dict, helle=None,
            scheduler=None, reuse=True) -> list[FigureResult]:
    """Run the beyond runs into ``out`` and draw their figures into ``out/figures``."""
    histories = runs_api.run_many(specs(runs_api, quick, level_2d, base), out,
                                  scheduler=scheduler, reuse=reuse, progress=True)
    return make_figures(Path(out) / "figures", histories, helle)
