"""Unit-cell measures of the paper's section 2 (eqs. 1-7), from one converged increment.

Stresses and pressures are reported as compressive magnitudes (positive in compression), as
the paper plots them; strains Ez = ln(H/R0), Er = ln(R/R0) are negative in compression.
"""

from __future__ import annotations

import math

import numpy as np

SECTIONS = ("axisymmetric", "plane_strain")
# the unit cell's walls: top at z = H, lateral at r = R, each with its normal into the particle
INWARD = {"top": (0.0, -1.0), "lateral": (-1.0, 0.0)}
# The history columns each of the unit cell's walls adds, per section (docs/scene.md).
WALL_COLUMNS = {
    "top": {"axisymmetric": ("delta_z_R0", "a_R0", "pz_sy", "Fz_syR02", "Az_A0"),
            "plane_strain": ("delta_z_R0", "a_R0", "pz_sy"),
            "3d": ("delta_z_R0", "a_R0", "pz_sy", "Fz_syR02", "Az_A0")},
    "lateral": {"axisymmetric": ("delta_r_R0", "b_R0", "pr_sy", "Fr_syR02", "Ar_A0"),
                "plane_strain": ("delta_r_R0", "b_R0"),
                "3d": ("delta_r_R0", "delta_x_R0", "delta_y_R0", "b_R0", "pr_sy", "px_sy",
                       "py_sy", "Fx_syR02", "Fy_syR02", "Ax_A0", "Ay_A0")},
}
# The history columns of a wall with friction (docs/scene.md): the tangential over the normal
# wall force (the friction coefficient the contact mobilises: mu while every node slips), the
# largest slip a node has accumulated, over R0; and, with any, the energy friction dissipated
# over sigma_y times the particle's volume (a number in every section).
FRICTION_COLUMNS = {"top": ("Tz_Fz", "slipz_R0"), "lateral": ("Tr_Fr", "slipr_R0")}
DISSIPATION_COLUMN = "Wf_syV0"
FULL_DENSITY = 0.999  # the pores count as closed: below the level-3 mesh's volume error (9.5e-4)


def particle_volume(R0: float, section: str) -> float:
    """The exact particle's volume in the quadrant's cell (the upper half): (2/3) pi R0^3 for
    the sphere (axisymmetric, per full revolution), pi R0^2 / 4 per unit thickness for the
    cylinder (plane strain), pi R0^3 / 6 for the octant of the cubic cell ("3d")."""
    if section == "3d":
        return math.pi * R0**3 / 6.0
    return (2.0 / 3.0) * math.pi * R0**3 if section == "axisymmetric" else math.pi * R0**2 / 4.0


def cell_volume(R: float, H: float, section: str) -> float:
    """The cell's volume over the quadrant: pi R^2 H (axisymmetric), R H (plane strain), R^2 H
    for the octant of the cubic cell with equal lateral walls ("3d")."""
    if section == "3d":
        return R**2 * H
    return math.pi * R**2 * H if section == "axisymmetric" else R * H


def bounded_volume(R: float, H: float, section: str, top=None, lateral=None) -> float | None:
    """The volume of the cell between its walls (docs/theory.md, "The cell under a curved
    wall"): cell_volume(R, H) plus what a curved top wall, its leading point at H, holds above
    the plane z = H over 0 <= r <= R (ContactWall.cell_gap). None where the walls do not close
    the cell: a top wall narrower than the cell (its gap is None) or a curved lateral wall
    (with a curved top wall too, the corner r > R, z > H would be bounded by neither)."""
    gap = 0.0 if top is None else top.cell_gap(R, section)
    side = 0.0 if lateral is None else lateral.cell_gap(H, section)
    if gap is None or side != 0.0:
        return None
    return cell_volume(R, H, section) + gap


def density_at(Er: float, Ez: float, section: str = "axisymmetric", fill: float = 1.0) -> float:
    """Relative density at strains (Er, Ez) (R = R0 e^Er, H = R0 e^Ez): the particle's volume
    over the cell's, eq. 1 with eqs. 4 and 5, (2/3) exp(-(2 Er + Ez)) for the sphere and the area
    fraction (pi/4) exp(-(Er + Ez)) for the cylinder, times ``fill``, the meshed particle's
    volume over the exact one (docs/theory.md, "Density of the discretised particle")."""
    return fill * particle_volume(1.0, section) / cell_volume(math.exp(Er), math.exp(Ez), section)


def check_wall_names(walls, known) -> None:
    """Refuse a wall name the cell does not have (``known``: its names, in the order to list)."""
    unknown = set(walls) - set(known)
    if unknown:
        raise ValueError(f"unknown walls {sorted(unknown)}; allowed: {', '.join(known)}")


def density_rate(dEr: float, dEz: float, section: str = "axisymmetric") -> float:
    """d ln(density) along the strain direction (dEr, dEz) (per unit of it): -(2 dEr + dEz) for
    the sphere's cell (and the cubic cell, Ex = Ey = Er), -(dEr + dEz) for the cylinder's (the
    logarithm of eq. 1)."""
    return -(2.0 * dEr + dEz) if section != "plane_strain" else -(dEr + dEz)


def mean_and_deviatoric(Sz, Sr):
    """(Sm, S) = ((2 Sr + Sz) / 3, Sz - Sr): the macroscopic mean stress and the deviatoric
    measure of the axisymmetric cell (docs/theory.md section 9)."""
    return (2.0 * Sr + Sz) / 3.0, Sz - Sr


def axial_and_radial(Sm, S):
    """(Sz, Sr) = (Sm + 2 S / 3, Sm - S / 3): the inverse of :func:`mean_and_deviatoric`."""
    return Sm + 2.0 * S / 3.0, Sm - S / 3.0


def contact_extent(coord, gap, active_mask):
    """Contact edge between the last node in contact and the first one out, from the gap.

    Nodes are ordered from the contact's centre outwards; coord is the coordinate along the wall.
    Near a smooth contact edge the gap grows as (coord - edge)^(3/2) (the Hertz solution;
    Johnson 1985, ch. 4); fitting g^(2/3) linearly through the first two open nodes and
    extrapolating to zero places the edge between nodes instead of snapping it to the last node
    in contact. (Exponents 2 and 1.25 gave 2.4x and 2.2x the Hertz error of 3/2: docs/theory.md.)
    """
    if not active_mask.any():
        return 0.0
    j = int(np.nonzero(active_mask)[0].max())
    if j + 1 >= len(coord):  # held to the last node: the contact covers the whole line
        return float(coord[j])
    c1 = coord[j + 1]
    # Where the fit cannot place the edge (one open node left, or the gap not opening outwards:
    # a wall more sharply curved than the node spacing), or places it on a held node at the
    # centre (coord 0: no area under a loaded node), the edge is the midpoint between the last
    # held node and the first open one, whose tributary length it is.
    mid = 0.5 * float(coord[j] + c1)
    if j + 2 >= len(coord):
        return mid
    c2 = coord[j + 2]
    g1, g2 = np.maximum(gap[j + 1], 0.0) ** (2 / 3), np.maximum(gap[j + 2], 0.0) ** (2 / 3)
    if not g2 > g1:
        return mid
    edge = float(np.clip(c1 - g1 * (c2 - c1) / (g2 - g1), coord[j], c1))
    return edge if edge > 0.0 else mid


def edge_position(coord, active_mask, edge) -> float:
    """Where a contact's edge lies along its surface line, as a fractional node index (nodes
    ordered from the contact's centre outwards, as :func:`contact_extent` takes them): j + w on
    the segment from the last held node j to the first open one, w = (edge - c_j) / (c_j+1 -
    c_j); 0 without a held node (no contact), the last index when every node is held."""
    if not active_mask.any():
        return 0.0
    j = int(np.nonzero(active_mask)[0].max())
    if j + 1 >= len(coord):
        return float(len(coord) - 1)
    span = float(coord[j + 1] - coord[j])
    w = (edge - float(coord[j])) / span if span != 0.0 else 0.0
    return j + min(max(w, 0.0), 1.0)


def revolved_area(xs, s0, s1) -> float:
    """The area swept about the axis r = 0 by the polyline xs (n, 2) (r, z) between the
    fractional node indices s0 <= s1: per straight piece from P to Q the frustum's pi (r_P +
    r_Q) |PQ| (exact for straight segments); 0 where s1 <= s0."""
    if s1 <= s0:
        return 0.0
    n = len(xs)

    def point(s):
        i = min(int(math.floor(s)), n - 2)
        return xs[i] + (s - i) * (xs[i + 1] - xs[i])

    knots = [s0, *range(int(math.floor(s0)) + 1, int(math.ceil(s1))), s1]
    pts = np.array([point(k) for k in knots])
    lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    return float(np.pi * ((pts[:-1, 0] + pts[1:, 0]) * lengths).sum())


def free_surface(xs, s_lateral, s_top) -> tuple[float, float]:
    """(the particle's current surface area, its part out of contact) of the axisymmetric
    cell's sphere, both halves: twice :func:`revolved_area` of the deformed surface line xs
    (equator to pole) over the whole line, and between the lateral contact's edge (fractional
    index s_lateral from the equator, 0 without one) and the top contact's (s_top, the last
    index without one). The contact areas are the rest: the deformed surface from the pole or
    the equator to the edge placed between nodes (docs/scene.md, "history.csv")."""
    whole = 2.0 * revolved_area(xs, 0.0, float(len(xs) - 1))
    return whole, 2.0 * revolved_area(xs, s_lateral, s_top)


def measures(R0, section, surface, x, top=None, lateral=None, equator=None, volume=None):
    """Unit-cell quantities (dict) for one state.

    surface: surface node ids ordered from the equator to the pole; x: current nodal positions
    (n, 2); top / lateral: (wall, active node ids, force per active node) or None when the scene
    has no such wall; equator: the node giving the mid-section radius when there is no lateral
    wall (default: the first surface node); volume: the particle's reference volume in the
    cell's quadrant (the meshed one; default: the exact sphere's or cylinder's). The density is
    volume over the cell's volume between its walls (:func:`bounded_volume`; nan where the walls
    do not close the cell), the fill of the solid at its stress-free density.
    """
    xs = x[surface]
    H = top[0].position if top else float(xs[:, 1].max())
    R = lateral[0].position if lateral else float(x[surface[0] if equator is None else equator, 0])
    out = {"H_R0": H / R0, "R_R0": R / R0, "Ez": np.log(H / R0), "Er": np.log(R / R0)}
    if volume is None:
        volume = particle_volume(R0, section)
    cell = bounded_volume(R, H, section, top[0] if top else None,
                          lateral[0] if lateral else None)
    out["density"] = volume / cell if cell is not None else np.nan
    Lz = Lr = a = b = 0.0
    last = float(len(surface) - 1)
    s_top, s_lateral = last, 0.0  # the free surface's ends (edge_position), from the equator
    if top:
        wall, act, force = top
        on = np.isin(surface[::-1], act)  # from the pole outwards
        a = contact_extent(xs[::-1, 0], wall.gap(xs[::-1]), on)
        s_top = last - edge_position(xs[::-1, 0], on, a)
        Lz = float(force.sum())
    if lateral:
        wall, act, force = lateral
        on = np.isin(surface, act)  # from the equator upwards
        b = contact_extent(xs[:, 1], wall.gap(xs), on)
        s_lateral = edge_position(xs[:, 1], on, b)
        Lr = 2.0 * float(force.sum())  # both halves of the annulus
    out.update(a_R0=a / R0, b_R0=b / R0, Lz=Lz, Lr=Lr)
    if section == "axisymmetric":
        out.update(_axisymmetric_stresses(R0, H, R, a, b, Lz, Lr))
        whole, free = free_surface(xs, s_lateral, s_top)
        A0 = 4.0 * np.pi * R0**2
        out.update(Asurf_A0=whole / A0, Afree_A0=free / A0, psi_free=free / whole)
    else:
        # Plane strain, per unit thickness: the quadrant's wall force acts on the half width a.
        out["pz"] = Lz / a if a > 0 else np.nan
        out["Sz"] = Lz / R
    return out


def _axisymmetric_stresses(R0, H, R, a, b, Lz, Lr):
    """Eqs. 2, 3, 6, 7 and the contact areas of docs/theory.md section 9."""
    Az, Ar, A0 = np.pi * a**2, 4.0 * np.pi * R * b, 4.0 * np.pi * R0**2
    pz = Lz / Az if a > 0 else np.nan
    pr = Lr / Ar if b > 0 else np.nan
    Sz = Lz / (np.pi * R**2)
    Sr = Lr / (4.0 * np.pi * R * H)
    Sm, S = mean_and_deviatoric(Sz, Sr)
    return {"pz": pz, "pr": pr, "Sz": Sz, "Sr": Sr, "Sm": Sm, "S": S,
            "Az_A0": Az / A0, "Ar_A0": Ar / A0, "As": (Ar + 2.0 * Az) / A0}


def friction_measures(R0, sy, volume, history, results) -> dict:
    """The measures of the walls with friction (FRICTION_COLUMNS) from the slip history
    (driver.CellState.friction) and the increment's friction ({label: (nodes, states, w_T,
    t_T, t_N)} of the held nodes, solver.friction): T / F = sum t_T / sum t_N over the held
    nodes (t_T along +r on the top wall, +z on the lateral; nan without a held node), the
    largest accumulated slip over R0, and the dissipation over sigma_y V0 (V0 the particle's
    volume, per revolution or per unit thickness as the forces are)."""
    out, work = {}, 0.0
    for key in history:
        label, _, name = key.rpartition(".")
        if name != "slip":
            continue
        ratio, slip = FRICTION_COLUMNS.get(label, (f"T{label}_F{label}", f"slip{label}_R0"))
        held = (results or {}).get(label)
        N = float(held[4].sum()) if held is not None else 0.0
        out[ratio] = float(held[3].sum()) / N if N > 0 else math.nan
        out[slip] = float(np.max(history[key], initial=0.0)) / R0
        work += float(history[f"{label}.dissipation"])
    out[DISSIPATION_COLUMN] = work / (sy * volume)
    return out
