"""The paper's stated numbers against ours, and the markdown report that shows them.

:func:`validation_rows` turns every number of DESIGN's "Numbers the paper states" into one row:
the quantity, the paper's value and section, ours, the difference, the bound it is judged by
and the verdict (True, False, or None when the runs needed are not there). Four numbers have
bounds set by the project (isostatic minimum contact pressure, the closed-die minimum, the
plane-strain plateau, the closed-die Ar/Az crossing); the others are statements that the
paper makes qualitatively, judged by the stated criterion with our numbers beside them.

Inputs: ``histories`` maps a role ("uniaxial", "cylinder", "isostatic", "closed_die") to a
History or dict of column arrays (compression positive, as history.csv); ``surfaces`` maps
(kind, density) to a yield surface (:class:`~powdercompact.studies.figures.SurfaceData`, or
anything :func:`~powdercompact.studies.figures.as_surface` reads).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from powdercompact.io.atomic import atomic_open
from powdercompact.studies.figures import DENSITY_0, PLANE_STRAIN_PZ, as_surface, columns

EARLY = 0.01  # -Ez past the initial fall of pz from the elastic contact (sec. 4.1.2)


def _row(quantity, section, paper, ours="-", difference="-", bound="-", within=None,
         note="") -> dict:
    return {"quantity": quantity, "section": section, "paper": paper, "ours": ours,
            "difference": difference, "bound": bound, "within": within, "note": note}


def _no_data(quantity, section, paper, bound, why) -> dict:
    return _row(quantity, section, paper, bound=bound, note=why)


def _at(x, y, x0) -> float:
    """y at x0 by linear interpolation (x increasing); NaN outside the data."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if not len(x) or x0 < x.min() or x0 > x.max():
        return math.nan
    order = np.argsort(x, kind="stable")
    return float(np.interp(x0, x[order], y[order]))


def _median5(y: np.ndarray) -> np.ndarray:
    """Running median of 5 (3 at the ends): the contact grows node by node, and pz_bar has a
    saw-tooth of that period on a coarse mesh whose teeth are not the curve's minimum."""
    if len(y) < 5:
        return y
    pad = np.r_[y[0], y[0], y, y[-1], y[-1]]
    return np.median(np.lib.stride_tricks.sliding_window_view(pad, 5), axis=1)


def pz_minimum(c, after: float = EARLY, rise: float = 0.005):
    """(min pz_bar/sigma_y, -Ez there, turned?) over -Ez >= ``after``, on the running median
    of 5 increments. ``turned`` is True when the curve rises after the minimum by more than
    ``rise`` (relative) by the end of the run: a minimum, not a curve still falling."""
    x, pz = -c["Ez"], c["pz_sy"]
    idx = np.nonzero((x >= after) & np.isfinite(pz))[0]
    if not len(idx):
        return None
    smooth = _median5(pz[idx])
    i = int(np.argmin(smooth))
    turned = bool(np.max(smooth[i:]) > smooth[i] * (1 + rise))
    return float(smooth[i]), float(x[idx[i]]), turned


# -- uniaxial (sec. 4.1) ---------------------------------------------------------------------------

def _uniaxial(c) -> list[dict]:
    sec = "4.1.2"
    if c is None:
        why = "no uniaxial run"
        return [_no_data(q, s, p, b, why) for q, s, p, b in (
            ("uniaxial pz_bar/sigma_y at -Ez 0.003-0.01", sec, "about 3", "2.5-3.5"),
            ("uniaxial pz_bar/sigma_y falls towards 1", sec, "falls from about 3 to 1",
             "falls; end value > 0.9"),
            ("uniaxial Sz/sigma_y rises towards 1", sec, "rises from 0 towards 1",
             "rises; end <= 1.05"),
            ("uniaxial max |R/R0 - 1| for -Ez < 0.1", "4.1.1", "R/R0 ~ 1", "< 0.01"),
            ("Laptev eq. 8 a / FE a for -Ez > 0.25", "4.1.1", "over-predicts (> 1)", "> 1"))]
    x, pz, sz = -c["Ez"], c["pz_sy"], c["Sz_sy"]
    win = (x >= 0.003) & (x <= 0.01) & np.isfinite(pz)
    early = float(np.max(pz[win])) if win.any() else math.nan
    rows = [_row("uniaxial pz_bar/sigma_y at -Ez 0.003-0.01", sec, "about 3",
                 f"{early:.3g} (max in window)", f"{early - 3:+.3g}", "2.5-3.5 (qualitative)",
                 bool(2.5 <= early <= 3.5) if np.isfinite(early) else None)]
    p0, p1, x1 = _at(x, pz, EARLY), float(pz[np.isfinite(pz)][-1]), float(x[-1])
    rows.append(_row("uniaxial pz_bar/sigma_y falls towards 1", sec, "falls from about 3 to 1",
                     f"{p0:.3g} at -Ez 0.01 -> {p1:.3g} at -Ez {x1:.2g}", f"{p1 - 1:+.3g}",
                     "falls; end value > 0.9 (qualitative)",
                     bool(p1 < p0 and p1 > 0.9) if np.isfinite(p0) else None))
    rises = np.all(np.diff(sz) >= -0.01 * np.nanmax(np.abs(sz)))
    rows.append(_row("uniaxial Sz/sigma_y rises towards 1", sec, "rises from 0 towards 1",
                     f"{sz[0]:.2g} -> {sz[-1]:.3g} at -Ez {x1:.2g}", f"{sz[-1] - 1:+.3g}",
                     "rises; end <= 1.05 (qualitative)",
                     bool(rises and sz[-1] <= 1.05 and sz[-1] > sz[0])))
    small = x < 0.1
    dev = float(np.max(np.abs(c["R_R0"][small] - 1))) if small.any() else math.nan
    rows.append(_row("uniaxial max |R/R0 - 1| for -Ez < 0.1", "4.1.1", "R/R0 ~ 1",
                     f"{dev:.2g}", f"{dev:.2g}", "< 0.01 (qualitative)",
                     bool(dev < 0.01) if np.isfinite(dev) else None,
                     f"R/R0 = {c['R_R0'][-1]:.3f} at -Ez {x1:.2g}"))
    rows.append(_laptev(c))
    return rows


def _laptev(c) -> dict:
    q, sec, paper = "Laptev eq. 8 a / FE a for -Ez > 0.25", "4.1.1", "over-predicts (> 1)"
    x = -c["Ez"]
    beyond = x > 0.25
    if not beyond.any():
        return _no_data(q, sec, paper, "> 1", f"run ends at -Ez = {x.max():.2g}")
    h = c["H_R0"][beyond]
    ratio = np.sqrt(2.0 / 3.0 / h * (1.0 - h**3)) / c["a_R0"][beyond]  # eq. 8 over FE
    return _row(q, sec, paper, f"{ratio.min():.3f} to {ratio.max():.3f}",
                f"{ratio.min() - 1:+.1%} to {ratio.max() - 1:+.1%}", "> 1 throughout",
                bool(np.all(ratio > 1)))


def _plane_strain(c) -> dict:
    q, sec, paper = "plane-strain pz_bar/sigma_y at -Ez 0.3", "4.1.2", "near 2/sqrt(3) = 1.155"
    bound = "within 3 % of 2/sqrt(3)"
    if c is None:
        return _no_data(q, sec, paper, bound, "no plane-strain cylinder run")
    v = _at(-c["Ez"], c["pz_sy"], 0.3 - 1e-9)
    if not np.isfinite(v):
        return _no_data(q, sec, paper, bound, f"run ends at -Ez = {-c['Ez'].min():.2g}")
    d = v / PLANE_STRAIN_PZ - 1
    return _row(q, sec, paper, f"{v:.3f}", f"{d:+.1%}", bound, bool(abs(d) <= 0.03))


# -- isostatic and closed die (sec. 4.2, 4.3) ---------------------------------------------------

def _minima(iso, cd) -> list[dict]:
    sec = "4.3.1"
    rows = []
    m_iso = pz_minimum(iso) if iso is not None else None
    m_cd = pz_minimum(cd) if cd is not None else None
    for label, m, value, where, wtol in (("isostatic", m_iso, 1.92, 0.10, 0.03),
                                         ("closed-die", m_cd, None, 0.30, 0.07)):
        run = iso if label == "isostatic" else cd
        if value is not None:
            q, bound = "isostatic min pz_bar/sigma_y", "within 5 % of 1.92"
            if m is None or not m[2]:
                rows.append(_no_data(q, sec, "1.92", bound, _why(run, m, label)))
            else:
                d = m[0] / value - 1
                rows.append(_row(q, sec, "1.92", f"{m[0]:.3f}", f"{d:+.1%}", bound,
                                 bool(abs(d) <= 0.05)))
        else:
            q, bound = "closed-die min pz_bar below isostatic", "13 +- 4 points"
            if m is None or not m[2] or m_iso is None or not m_iso[2]:
                rows.append(_no_data(q, sec, "about 13 % lower", bound,
                                     _why(run, m, label) if m is None or not m[2]
                                     else "no isostatic minimum"))
            else:
                lower = 100 * (1 - m[0] / m_iso[0])
                rows.append(_row(q, sec, "about 13 % lower", f"{lower:.1f} % lower "
                                 f"({m[0]:.3f})", f"{lower - 13:+.1f} points", bound,
                                 bool(abs(lower - 13) <= 4)))
        q, bound = f"-Ez at {label} min pz_bar", f"{where:g} +- {wtol:g}"
        if m is None or not m[2]:
            rows.append(_no_data(q, sec, f"about {where:g}", bound, _why(run, m, label)))
        else:
            rows.append(_row(q, sec, f"about {where:g}", f"{m[1]:.3f}", f"{m[1] - where:+.3f}",
                             bound, bool(abs(m[1] - where) <= wtol)))
    return rows


def _why(run, m, label) -> str:
    if run is None:
        return f"no {label} run"
    if m is None:
        return f"{label} run has no pz past -Ez = {EARLY:g}"
    return (f"{label} pz_bar does not turn up by the end of the run (smallest, running "
            f"median: {m[0]:.3g} at -Ez = {m[1]:.3g}): no minimum reached")


def _helle(iso) -> list[dict]:
    sec = "4.2"
    q1, q2 = "Helle eq. 9 / FE Sm, density < 0.75", "Helle eq. 9 / FE Sm, density > 0.75"
    b1, b2 = "within 30 % (qualitative)", "> 1.1 throughout (qualitative)"
    if iso is None:
        return [_no_data(q1, sec, "agrees", b1, "no isostatic run"),
                _no_data(q2, sec, "over-predicts", b2, "no isostatic run")]
    d, sm = iso["density"], iso["Sm_sy"]
    py = 3.0 * d**2 * (d - DENSITY_0) / (1.0 - DENSITY_0)  # eq. 9, density_0 = 0.64
    note = f"eq. 9 with density_0 = {DENSITY_0:g}"
    low = (d >= 0.69) & (d < 0.75) & (sm > 0)
    high = (d > 0.78) & (d <= 0.9) & (sm > 0)
    rows = []
    if low.any():
        r = py[low] / sm[low]
        rows.append(_row(q1, sec, "agrees", f"{r.min():.2f} to {r.max():.2f}",
                         f"{np.max(np.abs(r - 1)):.0%} at most", b1,
                         bool(np.all(np.abs(r - 1) <= 0.3)), note))
    else:
        rows.append(_no_data(q1, sec, "agrees", b1, "isostatic run does not reach 0.69-0.75"))
    if high.any():
        r = py[high] / sm[high]
        rows.append(_row(q2, sec, "over-predicts", f"{r.min():.2f} to {r.max():.2f} "
                         f"(density {d[high].min():.2f}-{d[high].max():.2f})",
                         f"{r.min() - 1:+.0%} at least", b2, bool(np.all(r > 1.1)), note))
    else:
        rows.append(_no_data(q2, sec, "over-predicts", b2, "isostatic run does not pass 0.78"))
    return rows


def _common(iso, cd, key, lo=0.7):
    top = min(iso["density"].max(), cd["density"].max())
    if top <= lo:
        return None, None, None
    grid = np.linspace(lo, top, 40)
    return (grid, np.interp(grid, iso["density"], iso[key]),
            np.interp(grid, cd["density"], cd[key]))


def _iso_vs_cd(iso, cd) -> dict:
    q, sec, paper, bound = ("isostatic Sm - closed-die Sm at equal density", "4.2",
                            "isostatic higher", "> 0 for density >= 0.7")
    if iso is None or cd is None:
        return _no_data(q, sec, paper, bound, "needs both isostatic and closed-die runs")
    grid, a, b = _common(iso, cd, "Sm_sy")
    if grid is None:
        return _no_data(q, sec, paper, bound, "runs do not pass density 0.7")
    diff = a - b
    return _row(q, sec, paper, f"{diff.min():+.3f} to {diff.max():+.3f} "
                f"(density 0.7-{grid[-1]:.2f})", f"{diff.min():+.3f} (smallest)", bound,
                bool(np.all(diff > 0)))


def _areas(iso, cd) -> list[dict]:
    sec = "4.2.1"
    q1, b1 = "isostatic Ar > Az", "all increments past density 0.68"
    if iso is None:
        rows = [_no_data(q1, sec, "throughout", b1, "no isostatic run")]
    else:
        past = iso["density"] >= 0.68
        frac = float(np.mean(iso["Ar_A0"][past] > iso["Az_A0"][past])) if past.any() else 0
        rows = [_row(q1, sec, "throughout", f"{frac:.0%} of increments",
                     f"{1 - frac:.0%} not", b1, bool(past.any() and frac == 1.0))]
    q2, b2 = "closed-die Ar/Az crossing density", "0.8 +- 0.03"
    if cd is None:
        return rows + [_no_data(q2, sec, "0.8", b2, "no closed-die run")]
    d, diff = cd["density"], cd["Ar_A0"] - cd["Az_A0"]
    up = np.nonzero((diff[:-1] < 0) & (diff[1:] >= 0))[0]
    if not len(up):
        why = ("Ar > Az from the start" if np.all(diff[d >= 0.68] >= 0) else
               f"no crossing up to density {d.max():.3g}")
        return rows + [_row(q2, sec, "0.8", why, "-", b2, False if d.max() > 0.83 else None)]
    i = up[-1]
    x = float(d[i] - diff[i] * (d[i + 1] - d[i]) / (diff[i + 1] - diff[i]))
    return rows + [_row(q2, sec, "0.8", f"{x:.3f}", f"{x - 0.8:+.3f}", b2,
                        bool(abs(x - 0.8) <= 0.03))]


# -- yield surfaces (sec. 4.4) ---------------------------------------------------------------------

def _phi(model_fn: Callable, s, **kw) -> float:
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.nanmax(model_fn(s.Sm, s.S, s.density, **kw)))


def _inside(surfaces) -> list[dict]:
    from powdercompact.models import MODELS

    sec = "4.4"
    g, f = MODELS.get("gurson")(), MODELS.get("fleck")()
    rows = []
    q = "max Gurson eq. 16 phi at FE yield points"
    if not surfaces:
        rows.append(_no_data(q, sec, "inside (< 0) at every density", "< 0", "no yield surface"))
    else:
        vals = {k: _phi(g.yield_function, s) for k, s in surfaces.items()}
        rows.append(_row(q, sec, "inside (< 0) at every density", _list(vals),
                         f"{max(vals.values()):+.3f} (largest)", "< 0 for every surface",
                         bool(max(vals.values()) < 0)))
    above = {k: s for k, s in surfaces.items() if 0.7 < s.density <= 0.9}
    q = "max Fleck eq. 15 phi at FE yield points, density > 0.7"
    if not above:
        rows.append(_no_data(q, sec, "inside (< 0)", "< 0", "no surface at 0.7 < density <= 0.9"))
    else:
        vals = {k: _phi(f.yield_function, s, density_0=DENSITY_0) for k, s in above.items()}
        rows.append(_row(q, sec, "inside (< 0)", _list(vals),
                         f"{max(vals.values()):+.3f} (largest)", "< 0 for every surface",
                         bool(max(vals.values()) < 0), f"eq. 15 with density_0 = {DENSITY_0:g}"))
    at07 = {k: s for k, s in surfaces.items() if abs(s.density - 0.7) < 1e-9}
    q = "max Fleck eq. 15 phi at FE yield points, density 0.7"
    if not at07:
        rows.append(_no_data(q, sec, "partly outside (> 0)", "> 0", "no surface at 0.7"))
    else:
        vals = {k: _phi(f.yield_function, s, density_0=DENSITY_0) for k, s in at07.items()}
        rows.append(_row(q, sec, "partly outside (> 0)", _list(vals), "-", "> 0 (qualitative)",
                         bool(max(vals.values()) > 0)))
    return rows


def _list(vals: dict) -> str:
    return "; ".join(f"{k[0]} {k[1]:g}: {v:+.3f}" for k, v in sorted(vals.items()))


def corner_span(s, radius: float = 0.05) -> tuple[int, float] | None:
    """(n, degrees): the probes whose yield point lies within ``radius`` |loading point| of
    the loading point, and the angle their strain-rate normals span. A smooth surface has one
    normal per point; a corner takes a fan of normals at (nearly) one point."""
    if s.loading is None or s.normals is None or len(s.normals) != len(s.Sr):
        return None
    load = np.asarray(s.loading, float)
    dist = np.hypot(s.Sr - load[0], s.Sz - load[1])
    near = dist <= radius * max(np.hypot(*load), 1e-12)
    if near.sum() < 2:
        return int(near.sum()), math.nan
    n = s.normals[near]
    ref = n.mean(axis=0)
    # angles measured from the mean normal, so that the spread never crosses the branch cut
    ang = np.degrees(np.arctan2(ref[0] * n[:, 1] - ref[1] * n[:, 0], n @ ref))
    return int(near.sum()), float(np.ptp(ang))


def _corner(surfaces) -> dict:
    q, sec, paper, bound = ("normals fanned at the loading point", "4.4",
                            "corner at the loading point", ">= 10 deg (qualitative)")
    spans = {k: corner_span(s) for k, s in surfaces.items()}
    spans = {k: v for k, v in spans.items() if v is not None}
    if not spans:
        return _no_data(q, sec, paper, bound, "no yield surface with normals and loading point")
    text = "; ".join(f"{k[0]} {k[1]:g}: {n} probes, {a:.0f} deg" for k, (n, a) in
                     sorted(spans.items()))
    known = [a for _, a in spans.values() if np.isfinite(a)]
    if known and len(known) < len(spans):
        # a surface where fewer than two probes reach the loading point shows no fan of normals
        return _row(q, sec, paper, text, "-", bound, None,
                    f"a fan of normals at the loading point on {len(known)} of {len(spans)} "
                    "surfaces; on the others fewer than two probes yield near it")
    return _row(q, sec, paper, text, "-", bound,
                bool(all(a >= 10 for a in known)) if known else None,
                "probes yielding within 5 % of the loading point and their normals' spread"
                if known else "fewer than two probes yield near the loading point")


def _plateaus(surfaces) -> dict:
    q, sec, paper = "probe plateau strain", "4.4", "6e-4 to 2e-3"
    bound = "inside 4e-4 to 3e-3 (the paper's range widened by half; qualitative)"
    strains = [np.asarray(s.yield_strains, float) for s in surfaces.values()
               if s.yield_strains is not None]
    strains = np.concatenate(strains) if strains else np.zeros(0)
    strains = strains[np.isfinite(strains)]
    if not len(strains):
        return _no_data(q, sec, paper, bound, "no probe plateau found")
    lo, hi = float(strains.min()), float(strains.max())
    return _row(q, sec, paper, f"{lo:.2g} to {hi:.2g}", "-", bound,
                bool(lo >= 4e-4 and hi <= 3e-3), f"{len(strains)} probes")


def validation_rows(histories, surfaces) -> list[dict]:
    """One row per number of DESIGN's "Numbers the paper states" (module docstring)."""
    c = {k: columns(histories.get(k)) for k in ("uniaxial", "cylinder", "isostatic",
                                                 "closed_die")}
    surf = {k: as_surface(v, k[0], k[1]) for k, v in (surfaces or {}).items()}
    surf = {k: v for k, v in surf.items() if v is not None and len(v.Sr)}
    return [*_uniaxial(c["uniaxial"]), _plane_strain(c["cylinder"]),
            *_minima(c["isostatic"], c["closed_die"]), *_helle(c["isostatic"]),
            _iso_vs_cd(c["isostatic"], c["closed_die"]),
            *_areas(c["isostatic"], c["closed_die"]), *_inside(surf), _corner(surf),
            _plateaus(surf)]


# -- the report ------------------------------------------------------------------------------------

_VERDICT = {True: "yes", False: "**no**", None: "not checked"}


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(rows) -> list[str]:
    lines = ["| quantity | paper (section) | ours | difference | bound | within? |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        ours = r["ours"] if r["within"] is not None or r["ours"] != "-" else r["note"] or "-"
        lines.append("| " + " | ".join(_cell(x) for x in (
            r["quantity"], f"{r['paper']} (sec. {r['section']})", ours, r["difference"],
            r["bound"], _VERDICT[r["within"]])) + " |")
    return lines


def _rel(path, base: Path) -> str:
    return Path(os.path.relpath(Path(path), base)).as_posix()


def _figures(figures, base: Path) -> list[str]:
    lines = []
    for f in figures:
        lines += [f"### {f.name}", "", f.caption, ""]
        if Path(f.png).exists():
            lines += [f"![{f.name}]({_rel(f.png, base)})", ""]
        if f.csv is not None:
            lines += [f"Data: [{Path(f.csv).name}]({_rel(f.csv, base)})", ""]
        if f.missing:
            lines += [f"Missing: {'; '.join(f.missing)}.", ""]
    return lines


def _runs(info) -> list[str]:
    runs = info.get("runs", [])
    if not runs:
        return []
    lines = ["## Runs", "", "| run | status | increments | wall time (s) | note |",
             "|---|---|---|---|---|"]
    for r in runs:
        note = "reused" if r.get("reused") else _cell(r.get("message", ""))[:120]
        lines.append(f"| {r['name']} | {r['status']} | {r['increments']} | "
                     f"{r['wall_time_s']:.1f} | {note} |")
    return lines + [""]


def write_report(path, rows, figures, run_info) -> Path:
    """report.md: what was run, the table of numbers, where we disagree, the figures."""
    path = Path(path)
    base = path.parent
    bad = [r for r in rows if r["within"] is False]
    good = [r for r in rows if r["within"] is True]
    unchecked = [r for r in rows if r["within"] is None]
    missing = [f for f in figures if f.missing]
    failed = [r for r in run_info.get("runs", []) if r.get("status") != "completed"]
    lines = ["# Ogbonna & Fleck (1995) reproduced by powdercompact", "",
             f"Mode: {run_info.get('mode', '?')}; mesh level {run_info.get('mesh_level', '?')}; "
             f"{len(run_info.get('runs', []))} runs ({len(failed)} not completed); "
             f"wall time {run_info.get('wall_time_s', 0):.0f} s.", "",
             f"Of {len(rows)} numbers the paper states: {len(good)} agree within their bound, "
             f"{len(bad)} do not, {len(unchecked)} could not be checked with these runs.", "",
             "Sign conventions: Figs. 4-11 and the history files give stresses as compressive "
             "magnitudes (positive in compression); Figs. 12 and 14-16 negate them "
             "(compression negative) to lie beside eqs. 15 and 16, and their CSV columns end "
             "in `_signed`.", "", "## Where we disagree with the paper", ""]
    lines += [f"- {r['quantity']}: the paper says {r['paper']} (sec. {r['section']}); we get "
              f"{r['ours']} (bound: {r['bound']})." + (f" {r['note']}." if r["note"] else "")
              for r in bad] or ["- Nowhere, among the numbers that could be checked."]
    if unchecked:
        lines += ["", "Not checked (the runs needed are missing or too short):", ""]
        lines += [f"- {r['quantity']}: {r['note'] or 'no data'}." for r in unchecked]
    lines += ["", "## Numbers the paper states", "", *_table(rows), ""]
    if missing:
        lines += ["## Figures with missing data", ""]
        lines += [f"- {f.name}: {'; '.join(f.missing)}" for f in missing] + [""]
    lines += ["## Figures", "", *_figures(figures, base), *_runs(run_info)]
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines).rstrip() + "\n")
    return path
