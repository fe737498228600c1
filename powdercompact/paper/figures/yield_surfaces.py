"""Figs. 14-16: the probed yield surfaces of the precompacts beside eqs. 15 and 16."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from powdercompact.cells.measures_2d import mean_and_deviatoric
from powdercompact.paper.figures.colours import MODEL_COLOURS, density_marker
from powdercompact.paper.figures.common import SIGNED_NOTE, Curve, FigureResult, SurfaceData
from powdercompact.paper.figures.drawing import draw

# -- Figs. 14-16: yield surfaces ----------------------------------------------------------------

_MODEL_LS = {"fleck": "--", "gurson": "-."}  # inside the model's stated validity


def surface_curve(s: SurfaceData, plane: str, label: str, style: dict) -> Curve:
    """The FE yield points of ``s`` around the origin, coloured by its precompaction path."""
    if plane == "rz":
        x, y = s.Sr, s.Sz
    else:
        x, y = s.Sm, s.S
    order = np.argsort(np.arctan2(y, x))  # around the origin, so the line follows the surface
    extra = {}
    if s.normals is not None and len(s.normals) == len(x):
        extra = {"n_2Er": s.normals[order, 0], "n_Ez": s.normals[order, 1]}
    return Curve(label, x[order], y[order],
                 {"marker": density_marker(s.density), "ms": 3, **style}, extra, path=s.kind)


def model_curves(models: Mapping[str, object], densities: Sequence[float], plane: str,
                 styles: Mapping[str, str] | None = None) -> list[Curve]:
    """Fleck (eq. 15) and Gurson (eq. 16) at each density, compression negative; dotted
    outside a model's stated validity."""
    quantity = "yield_surface_rz(density)" if plane == "rz" else "yield_surface(density)"
    out = []
    for name, model in models.items():
        for d in densities:
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                u, v = model.predict(quantity, d, extrapolate=True)
            inside = bool(np.all(model.in_validity(quantity, d)))
            tag = "" if inside else " (outside stated validity)"
            ls = {**_MODEL_LS, **(styles or {})}.get(name, "--") if inside else ":"
            out.append(Curve(f"{name} density {d:g}{tag}", np.ravel(u), np.ravel(v),
                             {"color": MODEL_COLOURS.get(name, "0.3"), "ls": ls, "lw": 0.9}))
    return out


def _surface_figure(surfaces, keys, png, name, title, plane, models, caption,
                    arrows: bool = False) -> FigureResult:
    missing, curves = [], []
    for kind, d in keys:
        s = surfaces.get((kind, d))
        if s is None:
            missing.append(f"{kind} precompact {d:g}")
            continue
        curves.append(surface_curve(s, plane, f"FE {kind} precompact, density {d:g}", {}))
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
                lx, ly = s.loading if plane == "rz" else mean_and_deviatoric(s.loading[1],
                                                                             s.loading[0])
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
