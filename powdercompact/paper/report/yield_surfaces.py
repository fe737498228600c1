"""Checks of sec. 4.4: the yield surfaces against eqs. 15-16, the corner and the plateaus."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from powdercompact.comparators import MODELS
from powdercompact.paper.figures import DENSITY_0
from powdercompact.paper.report.common import _no_data, _row

# -- yield surfaces (sec. 4.4) ---------------------------------------------------------------------

def _phi(model_fn: Callable, s, **kw) -> float:
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.nanmax(model_fn(s.Sm, s.S, s.density, **kw)))


def _inside(surfaces) -> list[dict]:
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
                         bool(max(vals.values()) < 0), value=max(vals.values())))
    above = {k: s for k, s in surfaces.items() if 0.7 < s.density <= 0.9}
    q = "max Fleck eq. 15 phi at FE yield points, density > 0.7"
    if not above:
        rows.append(_no_data(q, sec, "inside (< 0)", "< 0", "no surface at 0.7 < density <= 0.9"))
    else:
        vals = {k: _phi(f.yield_function, s, density_0=DENSITY_0) for k, s in above.items()}
        rows.append(_row(q, sec, "inside (< 0)", _list(vals),
                         f"{max(vals.values()):+.3f} (largest)", "< 0 for every surface",
                         bool(max(vals.values()) < 0), f"eq. 15 with density_0 = {DENSITY_0:g}",
                         value=max(vals.values())))
    at07 = {k: s for k, s in surfaces.items() if abs(s.density - 0.7) < 1e-9}
    q = "max Fleck eq. 15 phi at FE yield points, density 0.7"
    if not at07:
        rows.append(_no_data(q, sec, "partly outside (> 0)", "> 0", "no surface at 0.7"))
    else:
        vals = {k: _phi(f.yield_function, s, density_0=DENSITY_0) for k, s in at07.items()}
        rows.append(_row(q, sec, "partly outside (> 0)", _list(vals), "-", "> 0 (qualitative)",
                         bool(max(vals.values()) > 0), value=max(vals.values())))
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
                bool(all(a >= 10 for a in known)) if known else None, note=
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
                bool(lo >= 4e-4 and hi <= 3e-3), f"{len(strains)} probes", value=(lo, hi))
