"""Figs. 10a-11b (proportional straining paths against Ez) and Fig. 12 (isodensity curves)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from powdercompact.paper.figures.colours import density_marker
from powdercompact.paper.figures.common import (
    SIGNED_NOTE,
    Curve,
    FigureResult,
    columns,
    fe_curve,
    signed,
)
from powdercompact.paper.figures.drawing import _need, draw

# -- Figs. 10 and 11: proportional paths against Ez ----------------------------------------------

def _paths_figure(paths: Mapping[float, object], png, name, key, title, ylabel, caption,
                  expected: Sequence[float] = ()) -> FigureResult:
    missing, curves = [], []
    for psi in sorted(set(paths) | set(expected)):
        c = columns(paths.get(psi))
        if not _need(c, f"psi = {psi:g} pi run", missing, (key,)):
            continue
        if np.nanmax(np.abs(c["Ez"])) < 1e-9:
            continue  # radial straining (psi = pi): Ez stays 0, nothing to draw against it
        curves.append(fe_curve(f"psi = {psi:g} pi", paths.get(psi), key, -c["Ez"], path=psi))
    note = "psi = pi (Ez = 0) not drawn" if 1.0 in paths else None
    return draw(png, name, title, "-Ez", ylabel, curves, missing, caption, note=note)


def fig10a(paths, png, expected=()) -> FigureResult:
    return _paths_figure(paths, png, "fig10a", "pz_sy",
                         "Fig. 10a  axial contact pressure, proportional straining",
                         "pz_bar / sigma_y", "Mean axial contact pressure against the axial "
                         "strain for proportional paths dEz = dEr tan psi.", expected)


def fig10b(paths, png, expected=()) -> FigureResult:
    return _paths_figure(paths, png, "fig10b", "Sz_sy",
                         "Fig. 10b  macroscopic axial stress, proportional straining",
                         "Sz / sigma_y (compression positive)", "Macroscopic axial stress "
                         "against the axial strain for proportional paths.", expected)


def fig11a(paths, png, expected=()) -> FigureResult:
    return _paths_figure(paths, png, "fig11a", "pr_sy",
                         "Fig. 11a  radial contact pressure, proportional straining",
                         "pr_bar / sigma_y", "Mean radial contact pressure against the axial "
                         "strain for proportional paths.", expected)


def fig11b(paths, png, expected=()) -> FigureResult:
    return _paths_figure(paths, png, "fig11b", "Sr_sy",
                         "Fig. 11b  macroscopic radial stress, proportional straining",
                         "Sr / sigma_y (compression positive)", "Macroscopic radial stress "
                         "against the axial strain for proportional paths.", expected)


# -- Fig. 12: isodensity curves ------------------------------------------------------------------

def fig12(curves_by_density: Mapping[float, np.ndarray] | None, png,
          expected: Sequence[float] = (0.7, 0.8, 0.95)) -> FigureResult:
    """Isodensity curves (Sm, S) at each density; input (n, 2) arrays, history convention."""
    missing, curves = [], []
    data = curves_by_density or {}
    for d in sorted(set(data) | set(expected)):
        pts = data.get(d)
        if pts is None or len(pts) == 0:
            missing.append(f"isodensity {d:g}")
            continue
        pts = np.asarray(pts, float).reshape(-1, 2)
        order = np.argsort(pts[:, 1])  # along the curve, by S
        curves.append(Curve(f"density {d:g}", signed(pts[order, 0]), signed(pts[order, 1]),
                            {"color": "k", "marker": density_marker(d), "ms": 3}))
    return draw(png, "fig12", "Fig. 12  isodensity curves", "Sm / sigma_y", "S / sigma_y",
                curves, missing, "Locus in (Sm, S) where proportional paths reach each density.",
                note=SIGNED_NOTE)
