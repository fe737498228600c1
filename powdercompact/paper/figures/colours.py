"""One colour per load path, the same in every figure (Figs. 4-16).

A reader who has learnt that the isostatic path is green in Fig. 7 finds it green in Figs. 8,
10, 11 and, as the isostatic precompact, in Figs. 14-16. Every figure module names the path
of an FE curve (``Curve.path``) and :func:`~powdercompact.paper.figures.drawing.draw` colours
it from :func:`path_colour`; the closed forms and comparator models (eqs. 8, 9, 12, 15, 16, the
slip-line block) are drawn in :data:`MODEL_COLOURS`, greys and black that no path uses.

Paths are keyed by name ("uniaxial", "cylinder") or by psi/pi of a proportional path
(dEz = dEr tan psi, sec. 4.2); "isostatic" and "closed_die" are psi = 1.25 pi and 1.5 pi, the
same paths and so the same colours.
"""

from __future__ import annotations

import math

# matplotlib's tab10 colours, fixed here so that they do not follow a style's colour cycle
PATH_COLOURS: dict[str, str] = {
    "uniaxial": "#1f77b4",  # blue: the sphere between plates (Sr = 0), Figs. 4, 6
    "cylinder": "#8c564b",  # brown: the plane-strain cylinder, Fig. 6
    "psi1": "#9467bd",  # purple: radial straining (Ez = 0)
    "psi1.1": "#d62728",  # red
    "psi1.25": "#2ca02c",  # green: isostatic (Er = Ez)
    "psi1.35": "#ff7f0e",  # orange
    "psi1.5": "#17becf",  # cyan: closed die (Er = 0)
}
_PSI_OF = {"isostatic": 1.25, "closed_die": 1.5, "closed die": 1.5}
# the comparators and closed forms: not a load path, never a path's colour
MODEL_COLOURS: dict[str, str] = {"laptev": "k", "helle": "k", "slipline": "k",
                                 "fleck": "k", "gurson": "0.5"}
# yield surfaces and isodensity curves of several densities: marker per density
DENSITY_MARKERS: dict[float, str] = {0.7: "o", 0.8: "s", 0.9: "^", 0.95: "D"}


def path_key(path) -> str:
    """The canonical key of a load path: "uniaxial", "cylinder" or "psi<psi/pi>"."""
    if isinstance(path, str) and path in _PSI_OF:
        path = _PSI_OF[path]
    if isinstance(path, str):
        if path in PATH_COLOURS:
            return path
        raise ValueError(f"unknown load path {path!r}: give 'uniaxial', 'cylinder', "
                         "'isostatic', 'closed_die' or psi/pi as a number")
    psi = float(path)
    if not math.isfinite(psi):
        raise ValueError(f"psi/pi must be finite, got {path!r}")
    return f"psi{round(psi, 6):g}"


def path_colour(path) -> str:
    """The colour of load path ``path`` (see :func:`path_key`) in every figure. A
    proportional path not among the paper's five takes the 'viridis' colour of psi/pi over
    [1, 1.5] (the same for that psi in every figure, but not kept apart from the fixed ones)."""
    key = path_key(path)
    if key in PATH_COLOURS:
        return PATH_COLOURS[key]
    # lazy: matplotlib loads only when a figure is drawn
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    psi = float(key[3:])
    return to_hex(colormaps["viridis"](min(max((psi - 1.0) / 0.5, 0.0), 1.0)))


def density_marker(density: float) -> str:
    """The marker of a density's yield surface or isodensity curve ('o' for one not listed)."""
    return DENSITY_MARKERS.get(round(float(density), 6), "o")
