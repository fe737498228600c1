"""Checks of sec. 4.4: the yield surfaces against eqs. 15-16, the corner and the plateaus."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from powdercompact.comparators import MODELS
from powdercompact.paper.figures import DENSITY_0
from powdercompact.paper.report.common import _no_data, _row

# -- yield surfaces (sec. 4.4) ---------------------------------------------------------------------

# The corner check (sec. 4.4): normals within 5 % of |loading point| count as one point's; a
# fan of 10 deg is 1.7 times the 5.7 deg by which the normal of a circle of radius |loading
# point| turns over that distance either side of a point, so a smooth surface does not pass.
CORNER_RADIUS, CORNER_FAN = 0.05, 10.0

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


def corner_span(s, radius: float = CORNER_RADIUS) -> tuple[int, float] | None:
    """(n, degrees): the fan of strain-rate normals at the loading point and the angle it
    spans. Its members: the loading point itself, with the loading strain rate as its normal
    when ``s.loading_normal`` is known (the precompact yields there as it is made, and by
    normality its plastic strain rate is a normal of the surface there), and every probe whose
    yield point lies within ``radius`` |loading point| of it. A smooth surface has one normal
    per point; a corner takes a fan of normals at (nearly) one point (sec. 4.4)."""
    if s.loading is None or s.normals is None or len(s.normals) != len(s.Sr):
        return None
    load = np.asarray(s.loading, float)
    dist = np.hypot(s.Sr - load[0], s.Sz - load[1])
    near = dist <= radius * max(np.hypot(*load), 1e-12)
    n = s.normals[near]
    own = getattr(s, "loading_normal", None)
    if own is not None and np.all(np.isfinite(own)):
        n = np.vstack([np.asarray(own, float).reshape(1, 2), n])
    if len(n) < 2:
        return len(n), math.nan
    ref = n.mean(axis=0)
    # angles measured from the mean normal, so that the spread never crosses the branch cut
    ang = np.degrees(np.arctan2(ref[0] * n[:, 1] - ref[1] * n[:, 0], n @ ref))
    return len(n), float(np.ptp(ang))


def _corner(surfaces) -> dict:
    """The corner of every surface at its loading point: a fan of normals of at least
    CORNER_FAN degrees there (:func:`corner_span`). A surface whose probes all yield farther
    than CORNER_RADIUS from its loading point, or only along the loading path, shows no fan
    there: that counts against the paper's statement ("at all densities, a corner exists at
    the loading point"); the row is left unchecked only without any surface."""
    q, sec, paper = ("normals fanned at the loading point", "4.4",
                     "corner at the loading point, at every density")
    bound = (f"a fan >= {CORNER_FAN:g} deg within {CORNER_RADIUS:.0%} of the loading point, "
             "every surface")
    spans = {k: corner_span(s) for k, s in surfaces.items()}
    spans = {k: v for k, v in spans.items() if v is not None}
    if not spans:
        return _no_data(q, sec, paper, bound, "no yield surface with normals and loading point")
    text = "; ".join(f"{k[0]} {k[1]:g}: {n} normals, " + ("no fan" if math.isnan(a) else
                                                           f"{a:.0f} deg")
                     for k, (n, a) in sorted(spans.items()))
    fanned = [k for k, (_, a) in spans.items() if np.isfinite(a) and a >= CORNER_FAN]
    others = sorted(k for k in spans if k not in fanned)
    note = (f"a fan at the loading point on {len(fanned)} of {len(spans)} surfaces"
            + (f"; none on {', '.join(f'{k[0]} {k[1]:g}' for k in others)}: there no probe "
               f"whose normal differs by {CORNER_FAN:g} deg from the loading strain rate yields "
               f"within {CORNER_RADIUS:.0%} of the loading point (docs/validation.md, the "
               "corner)" if others else ""))
    return _row(q, sec, paper, text, f"{len(fanned)} of {len(spans)} surfaces", bound,
                not others, note, value=len(fanned) / len(spans))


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
