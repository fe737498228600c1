"""The paper's figures from our runs: one small function per figure, PNG plus the plotted CSV.

Every function takes histories (a :class:`~powdercompact.runner.History` or a plain dict of
column arrays, as :func:`powdercompact.io.history.read_history` returns) or yield surfaces, and
the PNG path; it writes the PNG and, beside it, a CSV of exactly what was drawn, both
atomically, and returns a :class:`FigureResult`. Data that is not there (a run that failed or
that quick mode does not make) is named in ``FigureResult.missing`` and in the figure's title;
the figure is still written with whatever is available, so the report can show and list it.

Sign conventions. The history columns (and so Figs. 4-11 here) hold stresses as compressive
magnitudes: ``Sz_sy``, ``Sr_sy``, ``Sm_sy`` >= 0 in compression, ``S_sy`` = Sz - Sr. The
comparator yield surfaces (eqs. 15, 16) are signed, compression negative, as the paper draws
its yield-surface figures. Figs. 12 and 14-16 therefore negate the FE stresses explicitly
(:func:`signed`) and their CSV columns carry the suffix ``_signed`` (compression negative);
each of those figures says so in a legend note.

CSV layout ("long"): one row per plotted point, column ``series`` (the legend label) then the
figure's x and y columns (``CSV_COLUMNS``), then any extra columns (normals on Fig. 14).
Units: lengths over R0, stresses over sigma_y, areas over A0 = 4 pi R0^2.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from powdercompact.io.atomic import atomic_open, atomic_path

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
}


@dataclass
class FigureResult:
    """One written figure: its PNG and CSV, a caption, and what data it lacks (empty: none)."""

    name: str
    png: Path
    csv: Path | None  # None: a picture with no plotted data (Fig. 5)
    caption: str
    missing: list[str] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return not self.missing


@dataclass
class Curve:
    """One plotted line: legend label, x, y, matplotlib style and extra CSV columns."""

    label: str
    x: np.ndarray
    y: np.ndarray
    style: dict = field(default_factory=dict)
    extra: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class SurfaceData:
    """A probed yield surface in the comparators' convention (compression negative).

    ``Sr``, ``Sz`` (n,) yield points over sigma_y; ``normals`` (n, 2) strain-rate directions
    (2 dEr, dEz) at them; ``loading`` (Sr, Sz) of the precompaction loading point;
    ``yield_strains`` (n,) macroscopic strain of each probe at yield (plateau), if known.
    """

    kind: str
    density: float
    Sr: np.ndarray
    Sz: np.ndarray
    normals: np.ndarray | None = None
    loading: np.ndarray | None = None
    yield_strains: np.ndarray | None = None

    @property
    def Sm(self) -> np.ndarray:
        return (2.0 * self.Sr + self.Sz) / 3.0

    @property
    def S(self) -> np.ndarray:
        return self.Sz - self.Sr


# -- adapting inputs -----------------------------------------------------------------------------

def columns(history) -> dict[str, np.ndarray] | None:
    """The column arrays of a History, a dict of arrays, or None (no such run / no rows)."""
    if history is None:
        return None
    cols = getattr(history, "columns", history)
    if not cols or len(next(iter(cols.values()))) == 0:
        return None
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}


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
    strains = yield_strains if yield_strains is not None else _first_attr(
        obj, ("yield_strains", "plateau_strains"))
    if strains is not None:
        strains = np.asarray(strains, float).ravel()
        strains = strains[keep] if len(strains) == len(keep) else strains
    return SurfaceData(kind, float(density), sign * sr[keep], sign * sz[keep], normals,
                       None if loading is None else sign * np.asarray(loading, float).reshape(2),
                       strains)


# -- drawing -------------------------------------------------------------------------------------

def _new_axes():
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8))
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def _title(title: str, missing: Sequence[str]) -> str:
    if not missing:
        return title
    return f"{title}\n[missing: {'; '.join(missing)}]"


def _write_csv(path: Path, header: Sequence[str], curves: Sequence[Curve]) -> None:
    with atomic_open(path, newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        extra = header[3:]
        for c in curves:
            for i in range(len(c.x)):
                more = [repr(float(c.extra[k][i])) if k in c.extra else "nan" for k in extra]
                writer.writerow([c.label, repr(float(c.x[i])), repr(float(c.y[i])), *more])


def draw(png, name: str, title: str, xlabel: str, ylabel: str, curves: Sequence[Curve],
         missing: Sequence[str], caption: str, note: str | None = None,
         decorate=None) -> FigureResult:
    """Plot ``curves`` into ``png`` and write the CSV beside it; the common end of every figure.

    ``decorate(ax)`` adds what is not a data curve (reference lines, arrows).
    """
    png = Path(png)
    fig, ax = _new_axes()
    for c in curves:
        ax.plot(c.x, c.y, label=c.label, **c.style)
    if decorate is not None:
        decorate(ax)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(_title(title, missing), fontsize=9)
    ax.grid(True, alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if note:
        handles.append(ax.plot([], [], " ")[0])
        labels.append(note)
    if len(handles) > 5:  # many lines: beside the axes, off the data
        fig.set_size_inches(9.6, 4.8)
        ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1))
    elif handles:
        ax.legend(handles, labels, fontsize=7, loc="best")
    if not curves:
        ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center")
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=120)
    csv_path = png.with_suffix(".csv")
    _write_csv(csv_path, CSV_COLUMNS[name], curves)
    return FigureResult(name, png, csv_path, caption, list(missing))


def _need(cols, label: str, missing: list[str], keys: Sequence[str] = ()) -> bool:
    """True if ``cols`` has the keys; else note ``label`` as missing."""
    if cols is None or any(k not in cols for k in keys):
        missing.append(label)
        return False
    return True


def _hline(value: float, label: str, **style):
    def decorate(ax):
        ax.axhline(value, color="grey", lw=0.8, label=label, **style)
    return decorate


# -- Fig. 4: uniaxial geometry -------------------------------------------------------------------

def fig4a(uniaxial, png) -> FigureResult:
    """a/R0, H/R0 and R/R0 against -Ez, uniaxial compression (Sr = 0)."""
    c, missing, curves = columns(uniaxial), [], []
    if _need(c, "uniaxial run", missing, ("a_R0", "H_R0", "R_R0")):
        x = -c["Ez"]
        curves = [Curve(f"FE {q[0]}/R0", x, c[q]) for q in ("a_R0", "H_R0", "R_R0")]
    return draw(png, "fig4a", "Fig. 4a  uniaxial compression: particle geometry",
                "-Ez = -ln(H/R0)", "length / R0", curves, missing,
                "Contact radius a, half height H and mid-section radius R (over R0) against "
                "the axial strain, uniaxial compression.")


def fig4b(uniaxial, png, laptev=None) -> FigureResult:
    """a/R0 and a/H against -Ez, FE beside Laptev and Ulyanov's eq. 8."""
    c, missing, curves = columns(uniaxial), [], []
    if _need(c, "uniaxial run", missing, ("a_R0", "H_R0")):
        x, h = -c["Ez"], c["H_R0"]
        curves = [Curve("FE a/R0", x, c["a_R0"], {"color": "C0"}),
                  Curve("FE a/H", x, c["a_R0"] / h, {"color": "C1"})]
        if laptev is not None:
            a = np.asarray(laptev.predict("a_R0(H_R0)", h, extrapolate=True), float)
            curves += [Curve("Laptev eq. 8 a/R0", x, a, {"color": "C0", "ls": "--"}),
                       Curve("Laptev eq. 8 a/H", x, a / h, {"color": "C1", "ls": "--"})]
        else:
            missing.append("Laptev model (not installed)")
    return draw(png, "fig4b", "Fig. 4b  contact radius: FE and Laptev & Ulyanov (eq. 8)",
                "-Ez = -ln(H/R0)", "a/R0, a/H", curves, missing,
                "Contact radius a/R0 and a/H against the axial strain; FE (solid) and "
                "eq. 8 (dashed) evaluated at the FE's H/R0.")


# -- Fig. 6: contact pressure, sphere and cylinder -----------------------------------------------

def fig6a_sphere(uniaxial, png) -> FigureResult:
    """pz_bar and Sz over sigma_y against -Ez for the sphere in uniaxial compression."""
    c, missing, curves = columns(uniaxial), [], []
    if _need(c, "uniaxial run", missing, ("pz_sy", "Sz_sy")):
        x = -c["Ez"]
        curves = [Curve("FE sphere pz_bar/sigma_y", x, c["pz_sy"]),
                  Curve("FE sphere Sz/sigma_y", x, c["Sz_sy"])]
    return draw(png, "fig6a_sphere", "Fig. 6a  sphere, uniaxial: contact pressure and Sz",
                "-Ez", "stress / sigma_y (compression positive)", curves, missing,
                "Mean axial contact pressure and macroscopic axial stress against the axial "
                "strain, sphere in uniaxial compression.", decorate=_hline(1.0, "sigma_y"))


def fig6a_cylinder(cylinder, png, uniaxial=None) -> FigureResult:
    """pz_bar/sigma_y against -Ez for the plane-strain cylinder (and the sphere beside it)."""
    c, s, missing, curves = columns(cylinder), columns(uniaxial), [], []
    if _need(c, "plane-strain cylinder run", missing, ("pz_sy",)):
        curves.append(Curve("FE cylinder (plane strain) pz_bar/sigma_y", -c["Ez"], c["pz_sy"]))
    if s is not None and "pz_sy" in s:
        curves.append(Curve("FE sphere pz_bar/sigma_y", -s["Ez"], s["pz_sy"], {"ls": "--"}))
    return draw(png, "fig6a_cylinder", "Fig. 6a  cylinder between plates (plane strain)",
                "-Ez", "pz_bar / sigma_y", curves, missing,
                "Mean contact pressure of a plane-strain cylinder between frictionless plates, "
                "with the sphere's; the line is the plane-strain yield strength 2/sqrt(3).",
                decorate=_hline(PLANE_STRAIN_PZ, "2/sqrt(3)", ls=":"))


def fig6b(uniaxial, cylinder, png) -> FigureResult:
    """pz_bar/sigma_y against a/H for sphere and cylinder."""
    missing, curves = [], []
    for label, h in (("sphere", uniaxial), ("cylinder (plane strain)", cylinder)):
        c = columns(h)
        if _need(c, f"{label} run", missing, ("pz_sy", "a_R0", "H_R0")):
            curves.append(Curve(f"FE {label}", c["a_R0"] / c["H_R0"], c["pz_sy"]))

    def decorate(ax):
        ax.axhline(PLANE_STRAIN_PZ, color="grey", ls=":", lw=0.8, label="2/sqrt(3)")
        ax.axhline(1.0, color="grey", lw=0.8, label="sigma_y")

    return draw(png, "fig6b", "Fig. 6b  contact pressure against a/H", "a/H",
                "pz_bar / sigma_y", curves, missing,
                "Mean contact pressure against contact radius over half height; the paper's "
                "slip-line solution for a block is not drawn (no closed form here).",
                note="slip-line block solution not drawn", decorate=decorate)


# -- Figs. 7 and 8: isostatic and closed die against density -------------------------------------

def _two_paths(isostatic, closed_die, keys, missing):
    out = {}
    for label, h in (("isostatic", isostatic), ("closed die", closed_die)):
        c = columns(h)
        if _need(c, f"{label} run", missing, keys):
            out[label] = c
    return out


def fig7(isostatic, closed_die, png, helle=None) -> FigureResult:
    """Sm/sigma_y against density, isostatic and closed die, with Helle's eq. 9."""
    missing = []
    paths = _two_paths(isostatic, closed_die, ("Sm_sy",), missing)
    curves = [Curve(f"FE {k}", c["density"], c["Sm_sy"]) for k, c in paths.items()]
    if helle is not None:
        d = np.linspace(2.0 / 3.0, 0.95, 60)
        for d0, ls in ((DENSITY_0, "--"), (2.0 / 3.0, ":")):
            py = np.asarray(helle.predict("Py_sy(density)", d, density_0=d0, extrapolate=True))
            py = np.where(d >= d0, py, np.nan)
            curves.append(Curve(f"Helle eq. 9, density_0 = {d0:.3g}", d, py,
                                {"color": "k", "ls": ls}))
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
    curves = []
    for i, (k, c) in enumerate(paths.items()):
        curves += [Curve(f"FE {k} Ar/A0", c["density"], c["Ar_A0"], {"color": f"C{i}"}),
                   Curve(f"FE {k} Az/A0", c["density"], c["Az_A0"],
                         {"color": f"C{i}", "ls": "--"})]
    return draw(png, "fig8a", "Fig. 8a  radial and axial contact areas", "density",
                "area / A0 (A0 = 4 pi R0^2)", curves, missing,
                "Radial (annulus, Ar = 4 pi R b) and axial (Az = pi a^2) contact areas over "
                "A0 against relative density.")


def fig8b(isostatic, closed_die, png, helle=None) -> FigureResult:
    """As against density, isostatic and closed die, with Helle's eq. 12."""
    missing = []
    paths = _two_paths(isostatic, closed_die, ("As",), missing)
    curves = [Curve(f"FE {k}", c["density"], c["As"]) for k, c in paths.items()]
    if helle is not None:
        d = np.linspace(DENSITY_0, 0.95, 60)
        curves.append(Curve(f"Helle eq. 12, density_0 = {DENSITY_0:g}", d,
                            np.asarray(helle.predict("As(density)", d, density_0=DENSITY_0,
                                                     extrapolate=True)), {"color": "k",
                                                                          "ls": "--"}))
    else:
        missing.append("Helle model (not installed)")
    return draw(png, "fig8b", "Fig. 8b  specific contact area", "density",
                "As = (Ar + 2 Az) / A0", curves, missing,
                "Specific contact area (top and bottom contacts plus the annulus, over A0) "
                "against relative density, with eq. 12.")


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
        curves.append(Curve(f"psi = {psi:g} pi", -c["Ez"], c[key]))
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
                            {"marker": "o", "ms": 3}))
    return draw(png, "fig12", "Fig. 12  isodensity curves", "Sm / sigma_y", "S / sigma_y",
                curves, missing, "Locus in (Sm, S) where proportional paths reach each density.",
                note=SIGNED_NOTE)


# -- Figs. 14-16: yield surfaces ----------------------------------------------------------------

def _surface_curves(s: SurfaceData, plane: str, label: str, style: dict) -> Curve:
    if plane == "rz":
        x, y = s.Sr, s.Sz
    else:
        x, y = s.Sm, s.S
    order = np.argsort(np.arctan2(y, x))  # around the origin, so the line follows the surface
    extra = {}
    if s.normals is not None and len(s.normals) == len(x):
        extra = {"n_2Er": s.normals[order, 0], "n_Ez": s.normals[order, 1]}
    return Curve(label, x[order], y[order], {"marker": "o", "ms": 3, **style}, extra)


def model_curves(models: Mapping[str, object], densities: Sequence[float], plane: str,
                 styles: Mapping[str, str] | None = None) -> list[Curve]:
    """Fleck (eq. 15) and Gurson (eq. 16) at each density, compression negative; dotted
    outside a model's stated validity."""
    quantity = "yield_surface_rz(density)" if plane == "rz" else "yield_surface(density)"
    out = []
    for i, (name, model) in enumerate(models.items()):
        for d in densities:
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                u, v = model.predict(quantity, d, extrapolate=True)
            inside = bool(np.all(model.in_validity(quantity, d)))
            tag = "" if inside else " (outside stated validity)"
            ls = (styles or {}).get(name, "--") if inside else ":"
            out.append(Curve(f"{name} density {d:g}{tag}", np.ravel(u), np.ravel(v),
                             {"color": f"C{6 + i}", "ls": ls, "lw": 0.9}))
    return out


def _surface_figure(surfaces, keys, png, name, title, plane, models, caption,
                    arrows: bool = False) -> FigureResult:
    missing, curves = [], []
    for i, (kind, d) in enumerate(keys):
        s = surfaces.get((kind, d))
        if s is None:
            missing.append(f"{kind} precompact {d:g}")
            continue
        curves.append(_surface_curves(s, plane, f"FE {kind} precompact, density {d:g}",
                                      {"color": f"C{i}"}))
    densities = sorted({d for _, d in keys})
    curves += model_curves(models, densities, plane)
    xl, yl = (("Sr / sigma_y", "Sz / sigma_y") if plane == "rz"
              else ("Sm / sigma_y", "S / sigma_y"))
    present = [surfaces[k] for k in keys if surfaces.get(k) is not None]

    def decorate(ax):
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        for s in present:
            if s.loading is not None:
                lx, ly = s.loading if plane == "rz" else (
                    (2 * s.loading[0] + s.loading[1]) / 3, s.loading[1] - s.loading[0])
                ax.plot([lx], [ly], "k*", ms=8)
        if arrows:
            for s in present:
                if s.normals is None:
                    continue
                n = s.normals / np.linalg.norm(s.normals, axis=1, keepdims=True)
                span = max(np.ptp(s.Sr), np.ptp(s.Sz), 1e-9) * 0.15
                # the strain-rate vector (2 dEr, dEz) drawn in (Sr, Sz) space: normality
                ax.quiver(s.Sr, s.Sz, n[:, 0] * span, n[:, 1] * span, angles="xy",
                          scale_units="xy", scale=1, width=0.003, color="grey")

    note = SIGNED_NOTE + "; * loading point"
    if not models:
        missing.append("Fleck / Gurson models (not installed)")
    return draw(png, name, title, xl, yl, curves, missing, caption, note=note,
                decorate=decorate)


def fig14(surfaces, png, models, density: float = 0.8) -> FigureResult:
    keys = [("isostatic", density), ("closed_die", density)]
    return _surface_figure(surfaces, keys, png, "fig14",
                           f"Fig. 14  yield surfaces of precompacts, density {density:g}",
                           "rz", models, "Yield surfaces of isostatic and closed-die "
                           f"precompacts at density {density:g} in (Sr, Sz), with the "
                           "strain-rate direction (2 dEr, dEz) at each yield point.",
                           arrows=True)


def fig15(surfaces, png, models, plane: str, densities=(0.7, 0.8, 0.9)) -> FigureResult:
    keys = [(k, d) for k in ("isostatic", "closed_die") for d in densities]
    name, where = ("fig15a", "(Sr, Sz)") if plane == "rz" else ("fig15b", "(Sm, S)")
    return _surface_figure(surfaces, keys, png, name,
                           f"Fig. 15{name[-1]}  yield surfaces in {where}", plane, models,
                           f"Yield surfaces of isostatic and closed-die precompacts at "
                           f"densities {', '.join(f'{d:g}' for d in densities)} in {where}.")


def fig16(surfaces, png, models, kind: str, densities=(0.7, 0.8, 0.9)) -> FigureResult:
    name = "fig16a" if kind == "isostatic" else "fig16b"
    keys = [(kind, d) for d in densities]
    label = kind.replace("_", " ")
    return _surface_figure(surfaces, keys, png, name,
                           f"Fig. 16{name[-1]}  {label} precompacts against eqs. 15 and 16",
                           "ms", models, f"Yield surfaces of {label} precompacts in (Sm, S) "
                           "beside Fleck et al. (eq. 15) and Gurson (eq. 16).")
