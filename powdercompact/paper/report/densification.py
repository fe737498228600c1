"""Checks of secs. 4.2 and 4.2.1: mean stress against density (eq. 9) and the contact areas."""

from __future__ import annotations

import numpy as np

from powdercompact.paper.figures import DENSITY_0
from powdercompact.paper.report.common import _no_data, _row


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
                         bool(np.all(np.abs(r - 1) <= 0.3)), note, value=(r.min(), r.max())))
    else:
        rows.append(_no_data(q1, sec, "agrees", b1, "isostatic run does not reach 0.69-0.75"))
    if high.any():
        r = py[high] / sm[high]
        rows.append(_row(q2, sec, "over-predicts", f"{r.min():.2f} to {r.max():.2f} "
                         f"(density {d[high].min():.2f}-{d[high].max():.2f})",
                         f"{r.min() - 1:+.0%} at least", b2, bool(np.all(r > 1.1)), note,
                         value=(r.min(), r.max())))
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
                bool(np.all(diff > 0)), value=(diff.min(), diff.max()))


def _areas(iso, cd) -> list[dict]:
    sec = "4.2.1"
    q1, b1 = "isostatic Ar > Az", "all increments past density 0.68"
    if iso is None:
        rows = [_no_data(q1, sec, "throughout", b1, "no isostatic run")]
    else:
        past = iso["density"] >= 0.68
        frac = float(np.mean(iso["Ar_A0"][past] > iso["Az_A0"][past])) if past.any() else 0
        rows = [_row(q1, sec, "throughout", f"{frac:.0%} of increments",
                     f"{1 - frac:.0%} not", b1, bool(past.any() and frac == 1.0), value=frac)]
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
                        bool(abs(x - 0.8) <= 0.03), value=x)]
