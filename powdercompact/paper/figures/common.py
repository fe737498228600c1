"""What every figure shares: the constants, the CSV layout, the result and data types, and the
adapters from histories and yield surfaces to plain arrays (see the package docstring)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from powdercompact.cells.measures_2d import mean_and_deviatoric
from powdercompact.paper.columns import columns as columns
from powdercompact.paper.errors import band

SIGNED_NOTE = "FE stresses negated: compression negative, as eqs. 15-16"
PLANE_STRAIN_PZ = 2.0 / math.sqrt(3.0)  # plane-strain yield strength over sigma_y
DENSITY_0 = 0.64  # eqs. 9 and 12 with the random dense packing's density (paper, sec. 4.2.1)

CSV_COLUMNS: dict[str, tuple[str, ...]] = {
    "fig4a": ("series", "minus_Ez", "length_R0"),
    "fig4b": ("series", "minus_Ez", "ratio"),
    "fig6a_sphere": ("series", "minus_Ez", "stress_sy"),
    "fig6a_cylinder": ("series", "minus_Ez", "stress_sy"),
    "fig6b": ("series", "a_H", "pz_sy"),
    "fig7": ("series", "density", "Sm_sy"),
    "fig8a": ("series", "density", "area_A0"),
    "fig8b": ("series", "density", "As"),
    "fig10a": ("series", "minus_Ez", "pz_sy"),
    "fig10b": ("series", "minus_Ez", "Sz_sy"),
    "fig11a": ("series", "minus_Ez", "pr_sy"),
    "fig11b": ("series", "minus_Ez", "Sr_sy"),
    "fig12": ("series", "Sm_sy_signed", "S_sy_signed"),
    "fig14": ("series", "Sr_sy_signed", "Sz_sy_signed", "n_2Er", "n_Ez"),
    "fig15a": ("series", "Sr_sy_signed", "Sz_sy_signed"),
    "fig15b": ("series", "Sm_sy_signed", "S_sy_signed"),
    "fig16a": ("series", "Sm_sy_signed", "S_sy_signed"),
    "fig16b": ("series", "Sm_sy_signed", "S_sy_signed"),
    # the "beyond" section (paper/beyond.py): the axisymmetric cell beside the 3D cells
    **{f"beyond_pz_{p}": ("series", "minus_Ez", "pz_sy")
       for p in ("uniaxial", "closed_die", "isostatic")},
    **{f"beyond_Sm_{p}": ("series", "density", "Sm_sy")
       for p in ("uniaxial", "closed_die", "isostatic")},
    # friction at the contacts (paper/beyond.py, FRICTION_FIGURES)
    **{f"beyond_friction_{p}": ("series", "density", "Sm_sy")
       for p in ("closed_die", "isostatic")},
    **{f"beyond_friction_uniaxial_{q}": ("series", "minus_Ez", q) for q in ("a_R0", "pz_sy")},
    **{f"beyond_friction_yield_{p}": ("series", "Sm_sy_signed", "S_sy_signed")
       for p in ("isostatic", "closed_die")},
}


@dataclass
class FigureResult:
    """One written figure: its PNG and CSV, a caption, and what data it lacks (empty: none)."""

    name: str
    png: Path
    csv: Path | None  # None: a picture with no plotted data (Fig. 5)
    caption: str
    missing: list[str] = field(default_factory=list)
    # legend label -> (load path key or None, colour drawn): what the colour test reads
    series: dict[str, tuple[str | None, str]] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return not self.missing


@dataclass
class Curve:
    """One plotted line: legend label, x, y, matplotlib style and extra CSV columns;
    ``band``: the absolute half-width of its estimated discretisation error (FE curves with
    a calibrated estimate: :mod:`powdercompact.paper.errors`), drawn shaded; ``path``: the
    load path of an FE curve (:func:`~powdercompact.paper.figures.colours.path_key`), which
    sets its colour in every figure."""

    label: str
    x: np.ndarray
    y: np.ndarray
    style: dict = field(default_factory=dict)
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    band: np.ndarray | None = None
    path: str | float | None = None


def fe_curve(label: str, history, column: str, x, y=None, style=None, path=None) -> Curve:
    """An FE curve of ``column`` on load path ``path``, with its error band (none without an
    estimate)."""
    c = columns(history)
    y = c[column] if y is None else y
    return Curve(label, x, y, dict(style or {}), band=band(history, column, y), path=path)


@dataclass
class SurfaceData:
    """A probed yield surface in the comparators' convention (compression negative).

    ``Sr``, ``Sz`` (n,) yield points over sigma_y; ``normals`` (n, 2) strain-rate directions
    (2 dEr, dEz) at them; ``loading`` (Sr, Sz) of the precompaction loading point and
    ``loading_normal`` the strain-rate direction (2 dEr, dEz) of the loading there;
    ``yield_strains`` (n,) macroscopic strain of each probe at yield (plateau), if known.
    """

    kind: str
    density: float
    Sr: np.ndarray
    Sz: np.ndarray
    normals: np.ndarray | None = None
    loading: np.ndarray | None = None
    yield_strains: np.ndarray | None = None
    loading_normal: np.ndarray | None = None

    @property
    def Sm(self) -> np.ndarray:
        return mean_and_deviatoric(self.Sz, self.Sr)[0]

    @property
    def S(self) -> np.ndarray:
        return mean_and_deviatoric(self.Sz, self.Sr)[1]


# -- adapting inputs -----------------------------------------------------------------------------

def signed(values) -> np.ndarray:
    """History stresses (compression positive) in the comparators' convention: negated."""
    return -np.asarray(values, dtype=float)


def _first_attr(obj, names):
    for name in names:
        value = obj.get(name) if isinstance(obj, Mapping) else getattr(obj, name, None)
        if value is not None:
            return value
    return None


def as_surface(obj, kind: str, density: float, yield_strains=None) -> SurfaceData | None:
    """A :class:`SurfaceData` from a :class:`powdercompact.studies.probing.YieldSurface`
    (attributes ``Sr``, ``Sz``, ``normals``, ``loading_point``) or a look-alike.

    The points may also come as ``Sr_sy``/``Sz_sy`` or an (n, 2) ``points_rz``. The object's
    convention is taken from a ``compression_negative`` attribute if it has one, else from the
    sign of the mean stress (compressive states have 2 Sr + Sz > 0 in the history convention,
    which YieldSurface uses); compression-positive points are negated. Directions without a
    yield point (NaN) are left out.
    """
    if obj is None or isinstance(obj, SurfaceData):
        return obj
    sr, sz = _first_attr(obj, ("Sr", "Sr_sy")), _first_attr(obj, ("Sz", "Sz_sy"))
    if sr is None or sz is None:
        rz = _first_attr(obj, ("points_rz", "rz"))
        if rz is None:
            return None
        rz = np.asarray(rz, dtype=float).reshape(-1, 2)
        sr, sz = rz[:, 0], rz[:, 1]
    sr, sz = np.asarray(sr, float).ravel(), np.asarray(sz, float).ravel()
    keep = np.isfinite(sr) & np.isfinite(sz)
    flag = _first_attr(obj, ("compression_negative",))
    flip = (not flag) if flag is not None else bool(np.nanmean(2 * sr + sz) > 0)
    sign = -1.0 if flip else 1.0
    normals = _first_attr(obj, ("normals",))
    if normals is not None:
        normals = np.asarray(normals, float).reshape(-1, 2)
        normals = normals[keep] if len(normals) == len(keep) else None
    loading = _first_attr(obj, ("loading_point", "loading"))
    loading_normal = _first_attr(obj, ("loading_normal",))
    if loading_normal is not None:  # a direction (2 dEr, dEz): the same in both conventions
        loading_normal = np.asarray(loading_normal, float).reshape(2)
    strains = yield_strains if yield_strains is not None else _first_attr(
        obj, ("yield_strains", "plateau_strains"))
    if strains is not None:
        strains = np.asarray(strains, float).ravel()
        strains = strains[keep] if len(strains) == len(keep) else strains
    return SurfaceData(kind, float(density), sign * sr[keep], sign * sz[keep], normals,
                       None if loading is None else sign * np.asarray(loading, float).reshape(2),
                       strains, loading_normal)

