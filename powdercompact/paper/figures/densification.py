"""Figs. 7, 8a and 8b: isostatic and closed-die compaction against relative density."""

from __future__ import annotations

import numpy as np

from powdercompact.paper.figures.colours import MODEL_COLOURS
from powdercompact.paper.figures.common import DENSITY_0, Curve, FigureResult, columns, fe_curve
from powdercompact.paper.figures.drawing import _need, draw

# -- Figs. 7 and 8: isostatic and closed die against density -------------------------------------

def _two_paths(isostatic, closed_die, keys, missing):
    out = {}
    for label, h in (("isostatic", isostatic), ("closed die", closed_die)):
        c = columns(h)
        if _need(c, f"{label} run", missing, keys):
            out[label] = c
    return out


def _runs(isostatic, closed_die) -> dict:
    return {"isostatic": isostatic, "closed die": closed_die}


_PATH = {"isostatic": "isostatic", "closed die": "closed_die"}  # label -> load path


def fig7(isostatic, closed_die, png, helle=None) -> FigureResult:
    """Sm/sigma_y against density, isostatic and closed die, with Helle's eq. 9."""
    missing = []
    paths = _two_paths(isostatic, closed_die, ("Sm_sy",), missing)
    runs = _runs(isostatic, closed_die)
    curves = [fe_curve(f"FE {k}", runs[k], "Sm_sy", c["density"], path=_PATH[k])
              for k, c in paths.items()]
    if helle is not None:
        d = np.linspace(2.0 / 3.0, 0.95, 60)
        for d0, ls in ((DENSITY_0, "--"), (2.0 / 3.0, ":")):
            py = np.asarray(helle.predict("Py_sy(density)", d, density_0=d0, extrapolate=True))
            py = np.where(d >= d0, py, np.nan)
            curves.append(Curve(f"Helle eq. 9, density_0 = {d0:.3g}", d, py,
                                {"color": MODEL_COLOURS["helle"], "ls": ls}))
    else:
        missing.append("Helle model (not installed)")
    return draw(png, "fig7", "Fig. 7  mean stress against relative density", "density",
                "Sm / sigma_y (compression positive)", curves, missing,
                "Macroscopic mean stress against relative density for isostatic and closed-die "
                "straining, with eq. 9 (Py, a positive magnitude, as the FE Sm here).",
                note="eq. 9 drawn past its validity (0.9) to 0.95")


def fig8a(isostatic, closed_die, png) -> FigureResult:
    """Ar/A0 and Az/A0 against density, isostatic and closed die."""
    missing = []
    paths = _two_paths(isostatic, closed_die, ("Ar_A0", "Az_A0"), missing)
    curves, runs = [], _runs(isostatic, closed_die)
    for k, c in paths.items():
        curves += [fe_curve(f"FE {k} Ar/A0", runs[k], "Ar_A0", c["density"], path=_PATH[k]),
                   fe_curve(f"FE {k} Az/A0", runs[k], "Az_A0", c["density"],
                            style={"ls": "--"}, path=_PATH[k])]
    return draw(png, "fig8a", "Fig. 8a  radial and axial contact areas", "density",
                "area / A0 (A0 = 4 pi R0^2)", curves, missing,
                "Radial (annulus, Ar = 4 pi R b) and axial (Az = pi a^2) contact areas over "
                "A0 against relative density.")


def fig8b(isostatic, closed_die, png, helle=None) -> FigureResult:
    """As against density, isostatic and closed die, with Helle's eq. 12."""
    missing = []
    paths = _two_paths(isostatic, closed_die, ("As",), missing)
    runs = _runs(isostatic, closed_die)
    curves = [fe_curve(f"FE {k}", runs[k], "As", c["density"], path=_PATH[k])
              for k, c in paths.items()]
    if helle is not None:
        d = np.linspace(DENSITY_0, 0.95, 60)
        curves.append(Curve(f"Helle eq. 12, density_0 = {DENSITY_0:g}", d,
                            np.asarray(helle.predict("As(density)", d, density_0=DENSITY_0,
                                                     extrapolate=True)),
                            {"color": MODEL_COLOURS["helle"], "ls": "--"}))
    else:
        missing.append("Helle model (not installed)")
    return draw(png, "fig8b", "Fig. 8b  specific contact area", "density",
                "As = (Ar + 2 Az) / A0", curves, missing,
                "Specific contact area (top and bottom contacts plus the annulus, over A0) "
                "against relative density, with eq. 12.")
