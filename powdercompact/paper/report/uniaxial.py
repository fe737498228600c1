"""Checks of sec. 4.1: the uniaxial sphere, Laptev's eq. 8 and the plane-strain cylinder."""

from __future__ import annotations

import math

import numpy as np

from powdercompact.paper.figures import PLANE_STRAIN_PZ
from powdercompact.paper.report.common import EARLY, _at, _no_data, _row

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
                 bool(2.5 <= early <= 3.5) if np.isfinite(early) else None, value=early)]
    p0, p1, x1 = _at(x, pz, EARLY), float(pz[np.isfinite(pz)][-1]), float(x[-1])
    rows.append(_row("uniaxial pz_bar/sigma_y falls towards 1", sec, "falls from about 3 to 1",
                     f"{p0:.3g} at -Ez 0.01 -> {p1:.3g} at -Ez {x1:.2g}", f"{p1 - 1:+.3g}",
                     "falls; end value > 0.9 (qualitative)",
                     bool(p1 < p0 and p1 > 0.9) if np.isfinite(p0) else None, value=p1))
    rises = np.all(np.diff(sz) >= -0.01 * np.nanmax(np.abs(sz)))
    rows.append(_row("uniaxial Sz/sigma_y rises towards 1", sec, "rises from 0 towards 1",
                     f"{sz[0]:.2g} -> {sz[-1]:.3g} at -Ez {x1:.2g}", f"{sz[-1] - 1:+.3g}",
                     "rises; end <= 1.05 (qualitative)",
                     bool(rises and sz[-1] <= 1.05 and sz[-1] > sz[0]), value=sz[-1]))
    small = x < 0.1
    dev = float(np.max(np.abs(c["R_R0"][small] - 1))) if small.any() else math.nan
    rows.append(_row("uniaxial max |R/R0 - 1| for -Ez < 0.1", "4.1.1", "R/R0 ~ 1",
                     f"{dev:.2g}", f"{dev:.2g}", "< 0.01 (qualitative)",
                     bool(dev < 0.01) if np.isfinite(dev) else None,
                     f"R/R0 = {c['R_R0'][-1]:.3f} at -Ez {x1:.2g}", value=dev))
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
                bool(np.all(ratio > 1)), value=(ratio.min(), ratio.max()))


def _plane_strain(c) -> dict:
    q, sec, paper = "plane-strain pz_bar/sigma_y at -Ez 0.3", "4.1.2", "near 2/sqrt(3) = 1.155"
    bound = "within 3 % of 2/sqrt(3)"
    if c is None:
        return _no_data(q, sec, paper, bound, "no plane-strain cylinder run")
    v = _at(-c["Ez"], c["pz_sy"], 0.3 - 1e-9)
    if not np.isfinite(v):
        return _no_data(q, sec, paper, bound, f"run ends at -Ez = {-c['Ez'].min():.2g}")
    d = v / PLANE_STRAIN_PZ - 1
    return _row(q, sec, paper, f"{v:.3f}", f"{d:+.1%}", bound, bool(abs(d) <= 0.03), value=v)
