"""Figs. 4a, 4b, 6a and 6b: the uniaxial sphere and the plane-strain cylinder."""

from __future__ import annotations

import numpy as np

from powdercompact.paper.figures.colours import MODEL_COLOURS
from powdercompact.paper.figures.common import (
    PLANE_STRAIN_PZ,
    Curve,
    FigureResult,
    columns,
    fe_curve,
)
from powdercompact.paper.figures.drawing import _hline, _need, draw
from powdercompact.paper.slipline import block_pressure

# -- Fig. 4: uniaxial geometry -------------------------------------------------------------------

def fig4a(uniaxial, png) -> FigureResult:
    """a/R0, H/R0 and R/R0 against -Ez, uniaxial compression (Sr = 0)."""
    c, missing, curves = columns(uniaxial), [], []
    if _need(c, "uniaxial run", missing, ("a_R0", "H_R0", "R_R0")):
        x = -c["Ez"]
        styles = (("a_R0", "-"), ("H_R0", "--"), ("R_R0", "-."))  # one path, three lengths
        curves = [fe_curve(f"FE {q[0]}/R0", uniaxial, q, x, style={"ls": ls}, path="uniaxial")
                  for q, ls in styles]
    return draw(png, "fig4a", "Fig. 4a  uniaxial compression: particle geometry",
                "-Ez = -ln(H/R0)", "length / R0", curves, missing,
                "Contact radius a, half height H and mid-section radius R (over R0) against "
                "the axial strain, uniaxial compression.")


def fig4b(uniaxial, png, laptev=None) -> FigureResult:
    """a/R0 and a/H against -Ez, FE beside Laptev and Ulyanov's eq. 8."""
    c, missing, curves = columns(uniaxial), [], []
    if _need(c, "uniaxial run", missing, ("a_R0", "H_R0")):
        x, h = -c["Ez"], c["H_R0"]
        curves = [fe_curve("FE a/R0", uniaxial, "a_R0", x, path="uniaxial"),
                  fe_curve("FE a/H", uniaxial, "a_R0", x, c["a_R0"] / h, {"ls": "-."},
                           path="uniaxial")]
        if laptev is not None:
            a = np.asarray(laptev.predict("a_R0(H_R0)", h, extrapolate=True), float)
            k = MODEL_COLOURS["laptev"]
            curves += [Curve("Laptev eq. 8 a/R0", x, a, {"color": k, "ls": "--"}),
                       Curve("Laptev eq. 8 a/H", x, a / h, {"color": k, "ls": ":"})]
        else:
            missing.append("Laptev model (not installed)")
    return draw(png, "fig4b", "Fig. 4b  contact radius: FE and Laptev & Ulyanov (eq. 8)",
                "-Ez = -ln(H/R0)", "a/R0, a/H", curves, missing,
                "Contact radius a/R0 and a/H against the axial strain; FE (solid) and "
                "eq. 8 (dashed, dotted) evaluated at the FE's H/R0.")


# -- Fig. 6: contact pressure, sphere and cylinder -----------------------------------------------

def fig6a_sphere(uniaxial, png) -> FigureResult:
    """pz_bar and Sz over sigma_y against -Ez for the sphere in uniaxial compression."""
    c, missing, curves = columns(uniaxial), [], []
    if _need(c, "uniaxial run", missing, ("pz_sy", "Sz_sy")):
        x = -c["Ez"]
        curves = [fe_curve("FE sphere pz_bar/sigma_y", uniaxial, "pz_sy", x, path="uniaxial"),
                  fe_curve("FE sphere Sz/sigma_y", uniaxial, "Sz_sy", x,
                           style={"ls": "--"}, path="uniaxial")]
    return draw(png, "fig6a_sphere", "Fig. 6a  sphere, uniaxial: contact pressure and Sz",
                "-Ez", "stress / sigma_y (compression positive)", curves, missing,
                "Mean axial contact pressure and macroscopic axial stress against the axial "
                "strain, sphere in uniaxial compression.", decorate=_hline(1.0, "sigma_y"))


def fig6a_cylinder(cylinder, png, uniaxial=None) -> FigureResult:
    """pz_bar/sigma_y against -Ez for the plane-strain cylinder (and the sphere beside it)."""
    c, s, missing, curves = columns(cylinder), columns(uniaxial), [], []
    if _need(c, "plane-strain cylinder run", missing, ("pz_sy",)):
        curves.append(fe_curve("FE cylinder (plane strain) pz_bar/sigma_y", cylinder, "pz_sy",
                               -c["Ez"], path="cylinder"))
    if s is not None and "pz_sy" in s:
        curves.append(fe_curve("FE sphere pz_bar/sigma_y", uniaxial, "pz_sy", -s["Ez"],
                               path="uniaxial"))
    return draw(png, "fig6a_cylinder", "Fig. 6a  cylinder between plates (plane strain)",
                "-Ez", "pz_bar / sigma_y", curves, missing,
                "Mean contact pressure of a plane-strain cylinder between frictionless plates, "
                "with the sphere's; the line is the plane-strain yield strength 2/sqrt(3).",
                decorate=_hline(PLANE_STRAIN_PZ, "2/sqrt(3)", ls=":"))


def fig6b(uniaxial, cylinder, png) -> FigureResult:
    """pz_bar/sigma_y against a/H for sphere and cylinder, beside the slip-line solution for
    a block between opposed flat dies (:mod:`powdercompact.paper.slipline`)."""

    missing, curves = [], []
    for label, h, path in (("sphere", uniaxial, "uniaxial"),
                           ("cylinder (plane strain)", cylinder, "cylinder")):
        c = columns(h)
        if _need(c, f"{label} run", missing, ("pz_sy", "a_R0", "H_R0")):
            curves.append(fe_curve(f"FE {label}", h, "pz_sy", c["a_R0"] / c["H_R0"],
                                   path=path))
    a_h = np.linspace(0.0, 1.0, 201)[1:]
    curves.append(Curve("slip-line block (Prandtl; Hill 1950)", a_h, block_pressure(a_h),
                        {"color": MODEL_COLOURS["slipline"], "ls": "--"}))

    def decorate(ax):
        ax.axhline(PLANE_STRAIN_PZ, color="grey", ls=":", lw=0.8, label="2/sqrt(3)")
        ax.axhline(1.0, color="grey", lw=0.8, label="sigma_y")

    return draw(png, "fig6b", "Fig. 6b  contact pressure against a/H", "a/H",
                "pz_bar / sigma_y", curves, missing,
                "Mean contact pressure against contact radius over half height, with the "
                "slip-line solution for a rigid-perfectly-plastic block of height 2H between "
                "opposed frictionless dies of half-width a (dashed; 2k (1 + pi/2) while the "
                "dies' fields do not interact, Hill's field for a/H > 0.115).",
                decorate=decorate)
