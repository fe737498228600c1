"""Per-contact tables of FE runs in the variables of DEM contact laws, the laws' constants
fitted to them, a report and LAMMPS decks (``powdercompact contact-law SPEC --out DIR``;
docs/contact_law.md, "The contact-law command").

A spec (TOML) names the material values, the cells and paths and the overlap to press to:

    comparators = ["hertz", "mdr"]   # optional: closed-form laws beside the FE curve

    [material]
    E_sy = [200.0, 1000.0]      # E / sigma_y, one run per value
    nu = 0.3

    [[case]]
    cell = "axisymmetric"       # or "simple_cubic", "bcc", "fcc"
    path = "uniaxial"           # or "closed_die", "isostatic" (bcc, fcc: these two only)
    delta_max_R0 = 0.1          # the top wall's approach to stop at (to_delta_R0); bcc, fcc:
                                # the nearest contacts' overlap (to_Ez, :func:`lattice_ez`)
    unload = true               # optional: then unload to zero force (the unloading rows)

    [mesh]                      # optional: the scene's [mesh] keys
    level = 2
    [stepping]                  # optional: the scene's [stepping] keys
    contact_events = "implicit"
    [fit]                       # optional: laws, delta_R0 = [lo, hi], max_band, level
    delta_R0 = [0.03, 0.35]

Every scene is built and validated before the first run: a bad key, an overlap no run can reach
or a cell the path cannot drive is refused naming the spec's key, and nothing is written. The
runs go through :func:`~powdercompact.studies.runs.run_many` (finished runs reused, local
processes or Dask). Each run gives one CSV per contact (``<run>_<contact>.csv``: delta_R0,
F_syR02, a_R0, p_sy, the free-surface fraction where the cell has it, dV_V0 the particle's
volume change, Sm_sy the mean macroscopic stress, ``unloading`` 1 on the rows of the unload
stage, the ``<q>_band`` columns of the shipped accuracy calibration where it covers the run,
:func:`contact_bands`) with the comparators' F_syR02 at the same overlaps (their unloading
branch from delta_max on the unloading rows), and a PNG of F against delta. Then fit.json
(:mod:`.contact_fit`), the residuals, report.md and report.html (:mod:`.contact_report`) and
the LAMMPS decks (:mod:`.contact_dem`). The BCC and FCC cells give one table per contact
family that carries load (``nearest``, ``second``: the lattice history's delta1_R0, F1_syR02,
a1_R0, p1_sy and delta2_R0, ...), without a free-surface column (their history has none), no
deck (docs/contact_law.md, "The BCC and FCC cells").
"""

from __future__ import annotations

import csv
import json
import math
import tomllib
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from powdercompact.calibration import calibration, scene_candidate
from powdercompact.calibration_domain import outside, scene_point
from powdercompact.cells.measures_2d import FULL_DENSITY
from powdercompact.cells.measures_3d import LATTICES, initial_density
from powdercompact.comparators import MODELS
from powdercompact.errors import PowderCompactError
from powdercompact.io.atomic import atomic_open
from powdercompact.io.markdown_html import write_html
from powdercompact.scene import Scene, SceneError
from powdercompact.studies.contact_dem import write_decks
from powdercompact.studies.contact_fit import FITTED, LEVEL, MAX_BAND, fit_groups
from powdercompact.studies.contact_report import (
    mdr_fit_of,
    plot_residuals,
    report_markdown,
    residual_table,
)
from powdercompact.studies.runs import RunSpec, run_many

CELLS = ("axisymmetric", "simple_cubic", "bcc", "fcc")
# the BCC and FCC cells run the paths that drive every strain (scene model._array_problems)
LATTICE_PATHS = ("closed_die", "isostatic")
PATHS = ("uniaxial", "closed_die", "isostatic")
TOP = ("material", "case", "mesh", "stepping", "comparators", "fit")
FIT_KEYS = ("laws", "delta_R0", "max_band", "level")
# per cell, the particle contacts and their history columns: (overlap, force, radius, pressure)
CONTACTS = {
    "axisymmetric": {"top": ("delta_z_R0", "Fz_syR02", "a_R0", "pz_sy")},
    "simple_cubic": {"z": ("delta_z_R0", "Fz_syR02", "a_R0", "pz_sy"),
                     "x": ("delta_x_R0", "Fx_syR02", "Ax_A0", "px_sy")},
    **{array: {"nearest": ("delta1_R0", "F1_syR02", "a1_R0", "p1_sy"),
               "second": ("delta2_R0", "F2_syR02", "a2_R0", "p2_sy")} for array in ("bcc", "fcc")},
}
# the axisymmetric lateral wall is a cylinder: no particle contact, labelled in the table name
LABEL = {("axisymmetric", "closed_die"): "axisymmetric closed die (cylindrical wall)",
         ("axisymmetric", "isostatic"): "axisymmetric isostatic (cylindrical wall)"}
# Families whose planes move unalike on the closed die (Ex = Ey = 0): BCC's second neighbours
# (the z neighbour approaches, x and y do not) and FCC's nearest (the (1,1,0) planes stay, the
# (1,0,1) and (0,1,1) ones approach). The history's overlap is the mean over all the planes,
# its force the mean over the touching ones: not one contact's force against its overlap, so
# the table is marked and not fitted.
UNALIKE = {("bcc", "closed_die", "second"), ("fcc", "closed_die", "nearest")}


class ContactLawSpecError(PowderCompactError):
    """A contact-law spec refused before any run (exit 2), naming its key."""


def _problem(key: str, what: str) -> ContactLawSpecError:
    return ContactLawSpecError(f"contact-law spec {key}: {what}")


def _numbers(key, value, low, high) -> list[float]:
    values = value if isinstance(value, list) else [value]
    if not values or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                             for v in values):
        raise _problem(key, f"expected a number or a list of numbers (got {value!r})")
    for v in values:
        if not (low < v < high):
            raise _problem(key, f"must lie in ({low:g}, {high:g}) (got {v!r})")
    return [float(v) for v in values]


def lattice_delta(array: str, path: str, Ez: float) -> float:
    """The BCC or FCC cell's nearest overlap delta1/R0 at Ez on ``path`` (closed die: Ex = Ey
    = 0; isostatic: Ex = Ey = Ez): measures_3d.lattice_measures' mean over the family's planes
    of 1 - |c|/(2 R0), the neighbour's centre c = m L0 e^E (BCC closed die: 1 - sqrt((2 +
    e^(2 Ez)) / 3); isostatic: 1 - e^Ez)."""
    lat = LATTICES[array]
    E = np.array([0.0, 0.0, Ez]) if path == "closed_die" else np.full(3, Ez)
    L = lat.half_side * np.exp(E)
    return float(np.mean([1.0 - 0.5 * np.linalg.norm(np.asarray(m) * L)
                          for _, m in lat.families["nearest"]]))


def lattice_ez(array: str, path: str, delta: float, key: str) -> float:
    """The to_Ez at which the nearest overlap reaches ``delta`` (:func:`lattice_delta`, which
    falls as Ez does), refused (``key``) beyond the pores' closing: density rho0 e^-(Ex + Ey +
    Ez) = 0.999 (the cell's volume over the particles', measures_3d.lattice_measures)."""
    if not isinstance(delta, (int, float)) or isinstance(delta, bool) or not delta > 0:
        raise _problem(key, f"expected a number > 0 (got {delta!r})")
    strains = 1.0 if path == "closed_die" else 3.0
    closed = math.log(initial_density(array) / FULL_DENSITY) / strains
    limit = lattice_delta(array, path, closed)
    if delta >= limit:
        raise _problem(key, f"impossible target {delta!r}: this {path} stage of the {array} "
                       f"cell closes the pores (density {FULL_DENSITY:g}) at nearest overlap "
                       f"delta_R0 = {limit:.4g}; the target must be below that")
    return float(brentq(lambda ez: lattice_delta(array, path, ez) - delta, closed, 0.0,
                        xtol=1e-15, rtol=1e-15))


def read_spec(path) -> dict:
    """The spec at ``path`` as a dict, refusing what TOML cannot read."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise _problem("file", f"no such file: {path}") from None
    except tomllib.TOMLDecodeError as exc:
        raise _problem("file", f"{path} is not TOML: {exc}") from None


def plan(spec: dict) -> list[tuple[RunSpec, str, str]]:
    """(RunSpec, cell, path) of every run the spec asks for, every scene validated first."""
    unknown = sorted(set(spec) - set(TOP))
    if unknown:
        raise _problem(unknown[0], f"unknown key; allowed: {', '.join(TOP)}")
    material = spec.get("material", {})
    if not isinstance(material, dict):
        raise _problem("[material]", "must be a table")
    bad = sorted(set(material) - {"E_sy", "nu"})
    if bad:
        raise _problem(f"[material] {bad[0]}", "unknown key; allowed: E_sy, nu")
    E_sy = _numbers("[material] E_sy", material.get("E_sy", 1000.0), 1.0, 1e6)
    nu = _numbers("[material] nu", material.get("nu", 0.3), -1.0, 0.5)
    if len(nu) != 1:
        raise _problem("[material] nu", "one value (a list of nu is not run yet)")
    names = list(spec.get("comparators", []))
    for name in names:
        if name not in MODELS.names():
            raise _problem("comparators", f"unknown {name!r}; allowed: "
                           f"{', '.join(sorted(MODELS.names()))}")
    cases = spec.get("case")
    if not isinstance(cases, list) or not cases:
        raise _problem("[[case]]", "give at least one [[case]] table")
    mesh = spec.get("mesh", {})
    stepping = spec.get("stepping", {})
    if not isinstance(stepping, dict):
        raise _problem("[stepping]", "must be a table (the scene's [stepping] keys)")
    fit_spec(spec)
    out = []
    for n, case in enumerate(cases, 1):
        where = f"[[case]] {n}"
        bad = sorted(set(case) - {"cell", "path", "delta_max_R0", "unload"})
        if bad:
            raise _problem(f"{where} {bad[0]}",
                           "unknown key; allowed: cell, path, delta_max_R0, unload")
        unload = case.get("unload", False)
        if not isinstance(unload, bool):
            raise _problem(f"{where} unload", f"expected true or false (got {unload!r})")
        cell, path = case.get("cell", "axisymmetric"), case.get("path", "uniaxial")
        if cell not in CELLS:
            raise _problem(f"{where} cell", f"unknown {cell!r}; allowed: {', '.join(CELLS)}")
        if path not in PATHS:
            raise _problem(f"{where} path", f"unknown {path!r}; allowed: {', '.join(PATHS)}")
        if "delta_max_R0" not in case:
            raise _problem(f"{where} delta_max_R0", "missing (required)")
        delta = case["delta_max_R0"]
        geometry = {"kind": "sphere" if cell == "axisymmetric" else "sphere3d"}
        stop = {"to_delta_R0": delta}
        if cell in ("bcc", "fcc"):
            if path not in LATTICE_PATHS:
                raise _problem(f"{where} path", f"the {cell} cell runs "
                               f"{', '.join(LATTICE_PATHS)} only (got {path!r}): a free strain "
                               "is not determined by its frictionless contacts (docs/theory.md "
                               "section 11)")
            if unload:
                raise _problem(f"{where} unload", f"the {cell} cell cannot unload (the unload "
                               "stage leaves its strains free, docs/theory.md section 11); "
                               "allowed: false")
            geometry["array"] = cell
            stop = {"to_Ez": lattice_ez(cell, path, delta, f"{where} delta_max_R0")}
        for e in E_sy:
            scene = {"scene": {"name": f"{cell}_{path}_E{e:g}"}, "geometry": dict(geometry),
                     "mesh": dict(mesh), **({"stepping": dict(stepping)} if stepping else {}),
                     "material": {"model": "j2", "E": e, "nu": nu[0], "sigma_y": 1.0},
                     "load": {"stage": [{"kind": path, **stop},
                                        *([{"kind": "unload"}] if unload else [])]}}
            try:
                Scene.model_validate(scene)
            except SceneError as exc:
                # the scene's first problem, in the spec's keys
                line = str(exc).splitlines()[1].strip()
                line = (line.replace("[load.stage 1] to_delta_R0", f"{where} delta_max_R0")
                        .replace("[load.stage 1] to_Ez", f"{where} delta_max_R0 (as to_Ez)")
                        .replace("[load.stage 1] kind", f"{where} path"))
                raise ContactLawSpecError(f"contact-law spec {line}") from None
            out.append((RunSpec(scene["scene"]["name"], scene), cell, path))
    return out


def fit_spec(spec: dict) -> dict:
    """The spec's ``[fit]`` table with its defaults: laws (default: the comparators that have
    constants to fit), delta_R0 = [lo, hi], max_band, level; refused by key."""
    fit = spec.get("fit", {})
    if not isinstance(fit, dict):
        raise _problem("[fit]", "must be a table")
    bad = sorted(set(fit) - set(FIT_KEYS))
    if bad:
        raise _problem(f"[fit] {bad[0]}", f"unknown key; allowed: {', '.join(FIT_KEYS)}")
    names = list(spec.get("comparators", []))
    laws = fit.get("laws", [n for n in names if n in FITTED])
    if not isinstance(laws, list) or any(law not in FITTED for law in laws):
        raise _problem("[fit] laws", f"expected a list of {', '.join(FITTED)} (got {laws!r})")
    window = fit.get("delta_R0", [0.03, 0.35])
    if (not isinstance(window, list) or len(window) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in window)
            or not 0.0 <= window[0] < window[1] < 1.0):
        raise _problem("[fit] delta_R0", f"expected [lo, hi] with 0 <= lo < hi < 1 (got "
                       f"{window!r})")
    max_band = _numbers("[fit] max_band", fit.get("max_band", MAX_BAND), 0.0, 1.0)
    level = _numbers("[fit] level", fit.get("level", LEVEL), 0.0, 1.0)
    if len(max_band) != 1 or len(level) != 1:
        raise _problem("[fit] max_band" if len(max_band) != 1 else "[fit] level", "one number")
    return {"laws": laws, "lo": float(window[0]), "hi": float(window[1]),
            "max_band": max_band[0], "level": level[0]}


def contact_table(columns: dict, cell: str, contact: str) -> dict[str, np.ndarray]:
    """One contact's rows: overlap, force, radius, pressure, free-surface fraction (where the
    cell writes it: axisymmetric), the mean macroscopic stress."""
    delta, force, radius, pressure = CONTACTS[cell][contact]
    a = columns[radius]
    if radius.endswith("_A0"):  # the octant's share of the patch: A_A0 = a^2 / 4 (measures_3d)
        a = 2.0 * np.sqrt(a)
    table = {"delta_R0": columns[delta], "F_syR02": columns[force], "a_R0": a,
             "p_sy": columns[pressure]}
    if "psi_free" in columns:
        table["psi_free"] = columns["psi_free"]
    if "dV_V0" in columns:
        table["dV_V0"] = columns["dV_V0"]
    table["Sm_sy"] = columns["Sm_sy"]
    return table


# the table's columns with a calibrated quantity of their own (calibration quantity_errors):
# p and a are the top contact's pz_sy and a_R0; Sm = Sz / 3 on the uniaxial path (Sr = 0 with
# no lateral wall, observers/history.py), so its relative band is Sz's; F = p pi a^2 is
# banded by p's band plus twice a's (first-order, the worst-case sum of relative errors)
BANDED = {"p_sy": "pz_sy", "a_R0": "a_R0", "Sm_sy": "Sz_sy"}
BAND_COLUMNS = ("F_syR02_band", "a_R0_band", "p_sy_band", "Sm_sy_band")


def calibrated_candidate(scene) -> tuple[dict | None, dict, str]:
    """(the shipped calibration's candidate of the validated ``scene``'s discretisation, the
    path's entry, why none): the calibration's own domain judgement
    (:func:`~powdercompact.calibration_domain.outside`) and the candidate with the scene's
    knobs, failing that its mesh at other step knobs (as runner.setup_warnings does)."""
    kinds = list(dict.fromkeys(s.kind for s in scene.stages if s.kind != "unload"))
    entry = calibration().get("paths", {}).get(kinds[0]) if len(kinds) == 1 else None
    if entry is None:
        return None, {}, f"no shipped calibration of the {'+'.join(kinds)} path"
    reasons = outside(entry.get("domain") or {}, scene_point(scene))
    if reasons:
        return None, entry, "outside the calibration's domain: " + "; ".join(reasons)
    found = scene_candidate(entry, scene)
    if found is None:
        m = scene.mesh
        return None, entry, (f"the discretisation ({m.element}/{m.pressure} level {m.level}, "
                             f"surface_refinement {m.surface_refinement}) is not calibrated")
    return found, entry, ""


def point_bands(candidate: dict, entry: dict, quantity: str) -> list[tuple[float, float]]:
    """Sorted (overlap delta/R0, relative band) of ``quantity`` at the calibrated points."""
    points = (entry.get("domain") or {}).get("points", {})
    errors = candidate.get("quantity_errors") or {}
    out = [(float(p["overlap"]), float(errors[f"{quantity}@{name}"]))
           for name, p in points.items()
           if p.get("overlap") is not None and errors.get(f"{quantity}@{name}") is not None]
    return sorted(out)


def row_bands(delta, pairs: list[tuple[float, float]]) -> np.ndarray:
    """The band of each overlap: a calibrated point's own at the point, the larger of the two
    points' between two (calibration_domain.asked_points' rule), nan before the first point
    (no error was measured there) and beyond the last."""
    delta = np.asarray(delta, float)
    out = np.full(delta.shape, np.nan)
    tol = 1e-9
    for (x0, b0), (x1, b1) in zip(pairs, pairs[1:], strict=False):
        out[(delta > x0 + tol) & (delta < x1 - tol)] = max(b0, b1)
    for x, b in pairs:
        out[np.abs(delta - x) <= tol] = b
    return out


def contact_bands(scene, cell: str, path: str, table: dict) -> tuple[dict, str]:
    """{<q>_band: relative band per row (nan where the calibration has none)}, and a note
    saying why there is none (empty where every banded column has one)."""
    n = len(table["delta_R0"])
    out = {k: np.full(n, np.nan) for k in BAND_COLUMNS}
    if cell in ("bcc", "fcc"):
        return out, "no calibration of the BCC and FCC cells (it covers the axisymmetric cell)"
    if cell != "axisymmetric":
        return out, "the calibration covers the axisymmetric cell only"
    candidate, entry, why = calibrated_candidate(scene)
    if candidate is None:
        return out, why
    loading = table.get("unloading", np.zeros(n)) == 0
    delta = table["delta_R0"]
    for column, quantity in BANDED.items():
        if column == "Sm_sy" and path != "uniaxial":
            continue  # Sm = (Sz + 2 Sr) / 3: no band of its own off the uniaxial path
        pairs = point_bands(candidate, entry, quantity)
        out[f"{column}_band"] = np.where(loading, row_bands(delta, pairs), np.nan)
    out["F_syR02_band"] = out["p_sy_band"] + 2.0 * out["a_R0_band"]
    lo, hi = (min(x for x, _ in pairs), max(x for x, _ in pairs)) if pairs else (0, 0)
    return out, (f"banded on loading at {lo:.4g} <= delta/R0 <= {hi:.4g} only (the calibrated "
                 "points)")


def comparator_unloading(names, delta, delta_max, E_sy, nu) -> dict[str, np.ndarray]:
    """{<name>_F_syR02: the law's unloading force from ``delta_max`` at the overlaps
    ``delta``}; a law without an unloading branch (Hertz: elastic) its loading force; nan
    outside its range."""
    out = {}
    for name in names:
        model = MODELS.get(name)()
        values = np.full(len(delta), np.nan)
        lo, hi = model.validity.get("delta_R0", (0.0, math.inf))
        inside = (delta > lo) & (delta <= min(hi, delta_max))
        if inside.any() and delta_max <= hi:
            try:
                values[inside] = model.predict("F_syR02(delta_R0; deltamax_R0)", delta[inside],
                                               deltamax_R0=delta_max, E_sy=E_sy, nu=nu)
            except KeyError:  # no unloading branch: the law is elastic
                values[inside] = model.predict("F_syR02(delta_R0)", delta[inside], E_sy=E_sy,
                                               nu=nu)
        out[f"{name}_F_syR02"] = values
    return out


def comparator_forces(names, delta, E_sy, nu) -> dict[str, np.ndarray]:
    """{<name>_F_syR02: the law's loading force at the FE overlaps}, nan outside its range."""
    out = {}
    for name in names:
        model = MODELS.get(name)()
        values = np.full(len(delta), np.nan)
        lo, hi = model.validity.get("delta_R0", (0.0, math.inf))
        inside = (delta > lo) & (delta <= hi)
        if inside.any():
            values[inside] = model.predict("F_syR02(delta_R0)", delta[inside], E_sy=E_sy, nu=nu)
        out[f"{name}_F_syR02"] = values
    return out


def write_csv(path: Path, table: dict) -> Path:
    keys = list(table)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(table[k] for k in keys), strict=True):
            w.writerow([repr(float(v)) for v in row])
    return path


def contact_law(spec_path, out, *, scheduler=None, reuse=True, progress=False,
                max_workers=None) -> list[Path]:
    """Run what the spec asks (module docstring) into ``out``; the files written."""
    spec = read_spec(spec_path)
    runs = plan(spec)  # refuses a bad spec before anything is written
    out = Path(out)
    histories = run_many([r for r, _, _ in runs], out, scheduler=scheduler, reuse=reuse,
                         progress=progress, max_workers=max_workers)
    names = list(spec.get("comparators", []))
    nu = float(spec.get("material", {}).get("nu", 0.3))
    files, records = [], []
    for run, cell, path in runs:
        h = histories[run.name]
        E_sy = float(run.scene["material"]["E"])
        stages = np.asarray(h.stages)
        unloading = (stages == 2).astype(np.float64)  # the unload stage's rows
        for contact in CONTACTS[cell]:
            table = contact_table(h.columns, cell, contact)
            if contact == "second" and not (table["F_syR02"] > 0).any():
                continue  # the second neighbours never touched: no load, no table
            table["unloading"] = unloading
            bands, note = contact_bands(Scene.model_validate(run.scene), cell, path, table)
            table.update(bands)
            delta = table["delta_R0"]
            laws = comparator_forces(names, delta, E_sy, nu)
            if unloading.any():
                peak = float(delta[unloading == 0].max())
                back = comparator_unloading(names, delta[unloading == 1], peak, E_sy, nu)
                for k, v in back.items():
                    laws[k][unloading == 1] = v
            table.update(laws)
            records.append({"run": run.name, "cell": cell, "path": path, "contact": contact,
                            "E_sy": E_sy, "table": table, "band_note": note})
            stem = out / f"{run.name}_{contact}"
            files.append(write_csv(stem.with_suffix(".csv"), table))
            records[-1]["label"] = (f"{LABEL.get((cell, path), f'{cell} {path}')}, contact "
                                    f"{contact}, E/sigma_y = {E_sy:g}")
            if cell in LATTICES and cell != "simple_cubic":
                count = LATTICES[cell].count[contact]
                records[-1]["contacts"] = count
                records[-1]["unalike"] = (cell, path, contact) in UNALIKE
                records[-1]["label"] = (f"{cell} {path}, {contact} neighbours ({count} contacts "
                                        f"per particle), E/sigma_y = {E_sy:g}")
            files.append(_plot(stem.with_suffix(".png"), table, names, records[-1]["label"]))
    fs = fit_spec(spec)
    fits = fit_groups([r for r in records if not r.get("unalike")], fs["laws"], fs["lo"],
                      fs["hi"], nu, fs["max_band"], fs["level"])
    files.append(write_json(out / "fit.json", fits))
    # the decks' overlap (no deck for the BCC and FCC cells, whose stop is to_Ez)
    delta_max = {run.name: run.scene["load"]["stage"][0]["to_delta_R0"] for run, _, _ in runs
                 if "to_delta_R0" in run.scene["load"]["stage"][0]}
    files += write_decks(out, records, fits, nu, delta_max)
    figures = {}
    for r in records:
        key = f"{r['run']}_{r['contact']}"
        res = residual_table(r["table"], names, mdr_fit_of(fits, r["run"], r["contact"]))
        files.append(write_csv(out / f"{key}_residual.csv", res))
        files.append(plot_residuals(out / f"{key}_residual.png", res, names, r["label"]))
        figures[key] = [f"{key}.png", f"{key}_residual.png"]
    with atomic_open(out / "report.md", "w", encoding="utf-8") as fh:
        fh.write(report_markdown(records, fits, names, figures))
    files += [out / "report.md", write_html(out / "report.md",
                                            title="Contact laws against the FE unit cells")]
    return files


def write_json(path: Path, data) -> Path:
    """``data`` as JSON at ``path``, written atomically (nan as null)."""
    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list | tuple):
            return [clean(v) for v in x]
        return x

    with atomic_open(path, "w", encoding="utf-8") as fh:
        json.dump(clean(data), fh, indent=1)
        fh.write("\n")
    return path


def _plot(path: Path, table: dict, names, title: str) -> Path:
    # lazy: matplotlib only where a figure is drawn
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot(table["delta_R0"], table["F_syR02"], "k-", label="FE")
    for name in names:
        ax.plot(table["delta_R0"], table[f"{name}_F_syR02"], "--", label=name)
    ax.set_xlabel("delta / R0")
    ax.set_ylabel("F / (sigma_y R0^2)")
    ax.set_title(title, fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
