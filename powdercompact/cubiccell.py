"""Measures of the simple cubic cell in 3D: the sphere octant between three symmetry planes and
three rigid frictionless walls normal to x, y and z (docs/theory.md section 11).

The cell's octant is [0, Lx] x [0, Ly] x [0, Lz]; the wall normal to axis k is at L_k (the
particle's extent along k when the stage has no such wall). Per wall: the octant's force F_k,
the semi-axes of its contact patch along the two other axes (measured on the two surface
meridians through the pole, as in the axisymmetric cell: unitcell.contact_extent), the
octant's share of the patch area A_k = pi a_m a_n / 4, the mean contact pressure p_k = F_k / A_k
and the macroscopic stress Sigma_k = F_k / (L_m L_n) (the whole wall's load over the cell's
face, 4 F_k / (4 L_m L_n)). Stresses are compressive magnitudes, strains E_k = ln(L_k / R0).
"""

from __future__ import annotations

import math

import numpy as np

from powdercompact.unitcell import contact_extent

AXES = "xyz"
# the wall normal to each axis, with its normal into the particle
INWARD = {"x": (-1.0, 0.0, 0.0), "y": (0.0, -1.0, 0.0), "z": (0.0, 0.0, -1.0)}
# the unit cell's wall names (what the load paths drive) -> the cubic cell's walls
FROM_PATH = {"top": ("z",), "lateral": ("x", "y")}
ARRAYS = ("simple_cubic",)


def initial_density(array: str = "simple_cubic") -> float:
    """The density of the undeformed array of touching spheres: pi / 6 for simple cubic."""
    if array != "simple_cubic":
        raise ValueError(f"array {array!r}: built are {', '.join(ARRAYS)}")
    return math.pi / 6.0


def meridians(X, surface, node_sets) -> dict:
    """{(k, m): surface nodes on the meridian from pole k towards pole m}: the surface nodes
    in the plane x_j = 0 (j the third axis), ordered by their reference angle from axis k."""
    out = {}
    R = np.linalg.norm(X[surface], axis=1)
    for k in range(3):
        for m in range(3):
            if m == k:
                continue
            j = 3 - k - m
            on = np.isin(surface, node_sets[f"{AXES[j]}0"])
            nodes = surface[on]
            angle = np.arccos(np.clip(X[nodes, k] / R[on], -1.0, 1.0))
            out[(AXES[k], AXES[m])] = nodes[np.argsort(angle, kind="stable")]
    return out


def patch_semi_axes(wall, held, x, lines, k) -> tuple[float, float]:
    """Semi-axes of wall k's contact patch along the two other axes (between nodes)."""
    out = []
    for m in AXES:
        if m == k:
            continue
        nodes = lines[(k, m)]
        out.append(contact_extent(x[nodes, AXES.index(m)], wall.gap(x[nodes]),
                                  np.isin(nodes, held)))
    return out[0], out[1]


def measures(R0, x, walls, lines, poles, volume) -> dict:
    """The cubic cell's quantities (dict) for one state.

    x: current nodal positions (n, 3); walls: {"x" | "y" | "z": (wall, held nodes, force per
    held node)} of the engaged walls; lines: :func:`meridians`; poles: {axis: node at the
    pole}, whose coordinate is L_k without a wall; volume: the meshed octant's reference
    volume (density = volume / (Lx Ly Lz)).
    """
    L = {k: (walls[k][0].position if k in walls else float(x[poles[k], i]))
         for i, k in enumerate(AXES)}
    out = {f"E{k}": math.log(L[k] / R0) for k in AXES}
    out["Er"] = 0.5 * (out["Ex"] + out["Ey"])
    out.update(H_R0=L["z"] / R0, R_R0=math.exp(out["Er"]), density=volume / math.prod(L.values()))
    radius = {}
    for k in AXES:
        m, n = (c for c in AXES if c != k)
        F, area = 0.0, 0.0
        if k in walls:
            wall, held, force = walls[k]
            F = float(force.sum())
            a_m, a_n = patch_semi_axes(wall, held, x, lines, k)
            area = math.pi * a_m * a_n / 4.0
            radius[k] = math.sqrt(a_m * a_n)
        out[f"L{k}"] = 4.0 * F  # the whole wall: four octants share its contact
        out[f"p{k}"] = F / area if area > 0 else (np.nan if k in walls else 0.0)
        out[f"S{k}"] = F / (L[m] * L[n])
        out[f"A{k}_A0"] = area / (math.pi * R0**2)  # the patch (4 octants) over 4 pi R0^2
    return _axial_and_lateral(out, radius, R0)


def _axial_and_lateral(out, radius, R0) -> dict:
    """The axisymmetric cell's names of the cubic measures: z is axial (a, pz, Sz), the mean of
    x and y lateral (b, pr, Sr); Sm = (Sx + Sy + Sz) / 3, S = Sz - Sr, As the contact area of
    the six patches over the sphere's surface."""
    out["a"] = radius.get("z", 0.0)
    out["b"] = 0.5 * (radius.get("x", 0.0) + radius.get("y", 0.0))
    out.update(a_R0=out["a"] / R0, b_R0=out["b"] / R0, Lz=out["Lz"], Lr=out["Lx"] + out["Ly"])
    out["pr"] = 0.5 * (out["px"] + out["py"])
    out["Sr"] = 0.5 * (out["Sx"] + out["Sy"])
    out["Sm"] = (out["Sx"] + out["Sy"] + out["Sz"]) / 3.0
    out["S"] = out["Sz"] - out["Sr"]
    out["As"] = 2.0 * (out["Ax_A0"] + out["Ay_A0"] + out["Az_A0"])
    return out
