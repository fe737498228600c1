"""Measures of the simple cubic cell in 3D: the sphere octant between three symmetry planes and
three rigid walls normal to x, y and z, frictionless unless said (docs/theory.md section 11;
their friction's measures: :func:`friction_measures_3d`).

The cell's octant is [0, Lx] x [0, Ly] x [0, Lz]; the wall normal to axis k is at L_k (the
particle's extent along k when the stage has no such wall). Per wall: the octant's force F_k,
the semi-axes of its contact patch along the two other axes (measured on the two surface
meridians through the pole, as in the axisymmetric cell: measures_2d.contact_extent), the
octant's share of the patch area A_k = pi a_m a_n / 4, the mean contact pressure p_k = F_k / A_k
and the macroscopic stress Sigma_k = F_k / (L_m L_n) (the whole wall's load over the cell's
face, 4 F_k / (4 L_m L_n)). Stresses are compressive magnitudes, strains E_k = ln(L_k / R0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from powdercompact.cells.measures_2d import DISSIPATION_COLUMN, FRICTION_COLUMNS, contact_extent

AXES = "xyz"
# the wall normal to each axis, with its normal into the particle
INWARD = {"x": (-1.0, 0.0, 0.0), "y": (0.0, -1.0, 0.0), "z": (0.0, 0.0, -1.0)}
# the unit cell's wall names (what the load paths drive) -> the cubic cell's walls
FROM_PATH = {"top": ("z",), "lateral": ("x", "y")}
ARRAYS = ("simple_cubic", "bcc", "fcc")
# why the BCC and FCC cells refuse friction (the model and the scene say it by these words)
LATTICE_FRICTION = ("friction is for the simple cubic cell's plane walls; the contacts of this "
                    "array are lattice planes that turn with the cell's stretch, so the slip "
                    "relative to them is not a translation along a fixed plane; allowed: "
                    'friction = "none"')


@dataclass(frozen=True)
class Lattice:
    """A cubic array of touching spheres of radius 1 for loading along the cube axes.

    half_side: a0 / 2, the cell's half side L0 at the start (over R0); per_cell: particles per
    cube a^3; families: {name: ((label, m), ...)} the neighbours whose contact planes lie in
    the octant, the neighbour's centre at c = m * L (L the current half-sides); count: {name:
    contacts of the family per particle}. The nearest neighbours touch at the start, the
    second ones (along the cube axes, at a) lie beyond 2 R0 there (docs/theory.md section 11).
    """

    half_side: float
    per_cell: int
    families: dict
    count: dict

    def share(self, family: str) -> float:
        """The fraction of one contact's patch inside the octant: count / (8 x planes there)."""
        return self.count[family] / (8.0 * len(self.families[family]))


AXIS_PLANES = tuple((k, tuple(2.0 if j == i else 0.0 for j in range(3)))
                    for i, k in enumerate(AXES))
LATTICES = {
    "simple_cubic": Lattice(1.0, 1, {"nearest": AXIS_PLANES}, {"nearest": 6}),
    "bcc": Lattice(2.0 / math.sqrt(3.0), 2,
                   {"nearest": (("n111", (1.0, 1.0, 1.0)),), "second": AXIS_PLANES},
                   {"nearest": 8, "second": 6}),
    "fcc": Lattice(math.sqrt(2.0), 4,
                   {"nearest": (("n110", (1.0, 1.0, 0.0)), ("n101", (1.0, 0.0, 1.0)),
                                ("n011", (0.0, 1.0, 1.0))), "second": AXIS_PLANES},
                   {"nearest": 12, "second": 6}),
}


def initial_density(array: str = "simple_cubic") -> float:
    """The density of the undeformed array of touching spheres: the particles of one cube
    over its volume, per_cell (4/3) pi / (2 L0)^3: pi / 6 (simple cubic), pi sqrt(3) / 8 =
    0.6802 (BCC), pi / (3 sqrt 2) = 0.7405 (FCC)."""
    if array not in LATTICES:
        raise ValueError(f"array {array!r}: built are {', '.join(ARRAYS)}")
    lat = LATTICES[array]
    return lat.per_cell * (4.0 / 3.0) * math.pi / (2.0 * lat.half_side) ** 3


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


# 2 x 2 Gauss points of the face's corner quadrilateral: exact for its bilinear N_a |J|
_GAUSS = np.array([-1.0, 1.0]) / math.sqrt(3.0)
_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])  # Q4 order


def patch_area(x, faces, held, axis: int | None) -> float:
    """The measured area of a contact patch on the wall normal to ``axis``: the held nodes'
    shares of the surface faces projected on the wall, sum over faces of int sum_(a held) N_a
    dA (the bilinear quadrilateral of each face's corners; faces (m, 4 or 9) as the mesh's
    face set). A face wholly held counts whole, and the shares are the nodal areas that the
    nodal contact pressures lambda_a / A_a live on, so F / area is their mean. ``axis`` None:
    the faces' own (deformed, unprojected) area instead, as the free surface takes it."""
    corners = faces[:, :4]
    on = np.isin(corners, held).astype(np.float64)  # (m, 4)
    touched = on.any(axis=1)
    if not touched.any():
        return 0.0
    xs = x[corners[touched]]  # (f, 4, 3)
    if axis is not None:
        xs = xs[:, :, [i for i in range(3) if i != axis]]  # projected on the wall
    total = 0.0
    for xi in _GAUSS:
        for eta in _GAUSS:
            N = 0.25 * (1 + _CORNERS[:, 0] * xi) * (1 + _CORNERS[:, 1] * eta)  # (4,)
            dN = 0.25 * np.stack([_CORNERS[:, 0] * (1 + _CORNERS[:, 1] * eta),
                                  _CORNERS[:, 1] * (1 + _CORNERS[:, 0] * xi)])  # (2, 4)
            J = np.einsum("pa,fac->fpc", dN, xs)  # (f, 2, 2 or 3)
            if axis is not None:
                detJ = np.abs(J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0])
            else:
                detJ = np.linalg.norm(np.cross(J[:, 0], J[:, 1]), axis=1)
            total += float((detJ * (on[touched] @ N)).sum())
    return total


def measures(R0, x, walls, lines, poles, volume, faces=None) -> dict:
    """The cubic cell's quantities (dict) for one state.

    x: current nodal positions (n, 3); walls: {"x" | "y" | "z": (wall, held nodes, force per
    held node)} of the engaged walls; lines: :func:`meridians`; poles: {axis: node at the
    pole}, whose coordinate is L_k without a wall; volume: the meshed octant's reference
    volume (density = volume / (Lx Ly Lz)); faces: the surface face set, for the patch that
    has reached its face's edge.

    Impingement: once a patch's semi-axis reaches the cell face's edge (a_m = L_m: the patch
    meets the neighbouring wall) it is no ellipse any more, and its area is the measured one
    (:func:`patch_area`), a = sqrt(4 area / pi) its equivalent radius and p = F / area.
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
            if faces is not None and impinged(a_m, a_n, L[m], L[n]):
                area = patch_area(x, faces, held, AXES.index(k))
                radius[k] = math.sqrt(4.0 * area / math.pi)
        out[f"L{k}"] = 4.0 * F  # the whole wall: four octants share its contact
        out[f"p{k}"] = F / area if area > 0 else (np.nan if k in walls else 0.0)
        out[f"S{k}"] = F / (L[m] * L[n])
        out[f"A{k}_A0"] = area / (math.pi * R0**2)  # the patch (4 octants) over 4 pi R0^2
    if faces is not None:
        out.update(free_surface_3d(x, faces, [w[1] for w in walls.values()], R0))
    return _axial_and_lateral(out, radius, R0)


def free_surface_3d(x, faces, held_sets, R0) -> dict:
    """The octant's deformed surface (the faces' corner quadrilaterals) and its part out of
    contact, both over A0 = 4 pi R0^2 for the whole sphere (eight octants), and psi_free =
    free / surface: the contact part is the held nodes' shares of the faces (a node held by
    two walls counted once), so contact + free = surface."""
    every = np.arange(len(x))
    whole = patch_area(x, faces, every, None)
    held = np.unique(np.concatenate([np.asarray(h, dtype=np.int64) for h in held_sets]
                                    or [np.zeros(0, np.int64)]))
    contact = patch_area(x, faces, held, None)
    A0 = 4.0 * math.pi * R0**2
    return {"Asurf_A0": 8.0 * whole / A0, "Afree_A0": 8.0 * (whole - contact) / A0,
            "psi_free": (whole - contact) / whole}


def impinged(a_m, a_n, L_m, L_n) -> bool:
    """Whether a patch with semi-axes (a_m, a_n) has reached the edge of its cell face
    [0, L_m] x [0, L_n] (to 1e-9 relative: contact_extent gives the corner's coordinate)."""
    return a_m >= L_m * (1.0 - 1e-9) or a_n >= L_n * (1.0 - 1e-9)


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


# -- BCC and FCC (and the simple cubic cell through the same planes) ---------------------------
FAMILY_INDEX = {"nearest": "1", "second": "2"}


def contact_lines(X, surface, direction) -> list[list[np.ndarray]]:
    """The surface node lines through the contact point R0 ``direction`` (reference X), per
    plane through the line of centres: [[half-line, ...] per plane], each half-line ordered
    outwards from the point. The mirror planes x_k = 0 that hold the point are used (the
    cube cell's meridians of a pole); where they are fewer than two, the planes x_i = x_j
    holding it are added (the patch edges through the BCC and FCC points)."""
    p = np.asarray(direction, dtype=np.float64)
    p = p / np.linalg.norm(p)
    mirrors = [np.eye(3)[k] for k in range(3) if abs(p[k]) < 1e-12]
    diagonals = [(np.eye(3)[i] - np.eye(3)[j]) / math.sqrt(2.0) for i in range(3)
                 for j in range(i + 1, 3) if abs(p[i] - p[j]) < 1e-12]
    planes = mirrors if len(mirrors) >= 2 else mirrors + diagonals
    Xs = X[surface]
    out = []
    for q in planes:
        on = np.abs(Xs @ q) <= 1e-9 * np.abs(Xs).max()
        t = np.cross(q, p)
        halves = []
        for side in (1.0, -1.0):
            nodes = surface[on & (side * (Xs @ t) >= -1e-12)]
            angle = np.arccos(np.clip(X[nodes] @ p / np.linalg.norm(X[nodes], axis=1), -1, 1))
            nodes = nodes[np.argsort(angle, kind="stable")]
            if len(nodes) >= 3 and angle.min() < 1e-6:  # arccos near 1: ~1e-8 at the point
                halves.append(nodes)
        if halves:
            out.append(halves)
    return out


def contact_radius(wall, x, lines, held) -> float:
    """One contact's equivalent radius: per plane the geometric mean of its half-lines' edges
    (measures_2d.contact_extent: between nodes from g^(2/3), the coordinate the distance from the
    current line of centres), then the geometric mean over the planes (sqrt(a_x a_y) at a
    pole, as the cube cell's patch_semi_axes)."""
    c = wall.centre()
    n = c / np.linalg.norm(c)
    per_plane = []
    for halves in lines:
        edges = []
        for nodes in halves:
            xs = x[nodes]
            coord = np.linalg.norm(xs - np.outer(xs @ n, n), axis=1)
            edges.append(contact_extent(coord, wall.gap(xs), np.isin(nodes, held)))
        per_plane.append(math.prod(edges) ** (1.0 / len(edges)))
    return math.prod(per_plane) ** (1.0 / len(per_plane)) if per_plane else 0.0


def lattice_measures(R0, lattice, L, x, walls, volume) -> dict:
    """The quantities (dict) of the octant of a cubic array with lattice contact planes.

    L: the cell's current half-sides (3,); x: current nodal positions (n, 3); walls: {label:
    (wall, held nodes, lambda per held node, family, contact radius)}; volume: the meshed
    octant's reference volume. Strains E_k = ln(L_k / L0); density = per_cell x 8 volume /
    (2L)^3; Sigma_ii = (8 / V_cell) sum over the held nodes of R_i x_i (R = lambda n, the
    wall's force on the particle; compressive magnitudes); per family (index 1 nearest, 2
    second): the contacts touching per particle n, one contact's equivalent radius a over R0
    (the mean of the family's), their area per particle over 4 pi R0^2 (A_A0), the mean
    pressure p = force / area (each contact's force the octant's over its share), the
    pressure's asymmetry about the line of centres m (docs/theory.md section 11), one
    contact's overlap delta = R0 - |c| / 2 (the mean over the family's planes, over R0) and
    force F (the mean over its touching contacts); Sk_work =
    (8 / V_cell) sum lambda n_k (c_k - x_k), the stress whose power is the walls' over dE_k
    (equal to Sigma_kk where the pressure is symmetric about each line of centres).
    """
    L = np.asarray(L, dtype=np.float64)
    E = np.log(L / (lattice.half_side * R0))
    out = {f"E{k}": float(E[i]) for i, k in enumerate(AXES)}
    out["Er"] = 0.5 * (out["Ex"] + out["Ey"])
    out.update(H_R0=math.exp(out["Ez"]), R_R0=math.exp(out["Er"]),
               density=lattice.per_cell * volume / float(np.prod(L)))
    moment = np.zeros(3)  # sum of R_i x_i over the held nodes
    work = np.zeros(3)  # sum of lambda dg/dE_i: what the stretch's power sees
    fam = {f: {"F": 0.0, "A": 0.0, "touch": 0, "m": 0.0, "delta": []}
           for f in lattice.families}
    for wall, held, lam, f, radius in walls.values():
        # the plane bisects the line of centres c: its approach to the centre is R0 - |c| / 2
        fam[f]["delta"].append(R0 - 0.5 * float(np.linalg.norm(wall.centre())))
        if not len(held):
            continue
        xs = x[held]
        c = wall.centre()
        n = c / np.linalg.norm(c)  # the plane's own normal, also on the mirror planes
        moment -= (lam[:, None] * n * xs).sum(axis=0)  # R = -lambda n on the particle
        work += (lam[:, None] * n * (c - xs)).sum(axis=0)
        share = lattice.share(f)
        F, A = float(lam.sum()) / share, math.pi * radius**2  # one whole contact
        rec = fam[f]
        rec["F"] += F
        rec["A"] += A
        rec["touch"] += 1
        rec["m"] = max(rec["m"], pressure_asymmetry(wall, xs, lam, A))
    S = -(lattice.per_cell / float(np.prod(L))) * moment
    out.update({f"S{k}": float(S[i]) for i, k in enumerate(AXES)})
    W = (lattice.per_cell / float(np.prod(L))) * work
    out.update({f"S{k}_work": float(W[i]) for i, k in enumerate(AXES)})
    out["Sr"] = 0.5 * (out["Sx"] + out["Sy"])
    out["Sm"] = float(S.mean())
    out["S"] = out["Sz"] - out["Sr"]
    out["As"] = 0.0
    for f, rec in fam.items():
        i = FAMILY_INDEX[f]
        touching = lattice.count[f] * rec["touch"] / len(lattice.families[f])
        whole = rec["A"] / rec["touch"] if rec["touch"] else 0.0  # one contact's mean area
        out[f"n{i}"] = touching
        out[f"A{i}_A0"] = touching * whole / (4.0 * math.pi * R0**2)
        out[f"a{i}_R0"] = math.sqrt(whole / math.pi) / R0
        out[f"p{i}"] = rec["F"] / rec["A"] if rec["A"] > 0 else 0.0
        out[f"m{i}"] = rec["m"]
        out[f"delta{i}_R0"] = float(np.mean(rec["delta"])) / R0 if rec["delta"] else np.nan
        out[f"F{i}"] = rec["F"] / rec["touch"] if rec["touch"] else 0.0  # one contact's
        out["As"] += out[f"A{i}_A0"]
    out["a_R0"], out["pz"] = out["a1_R0"], out["p1"]  # the unit cell's names: the nearest
    return out


def pressure_asymmetry(wall, xs, lam, area) -> float:
    """|first moment of the contact forces about the line of centres| / (force x radius) of
    one whole contact (a = sqrt(area / pi)): zero when the pressure is symmetric about the line
    (inversion about the contact point requires it). The octant's part of a patch cut by
    mirror planes through the contact point (c_k = 0) is completed by reflection, which
    cancels the moment's k component."""
    F = float(lam.sum())
    if F <= 0 or area <= 0:
        return 0.0
    c = wall.centre()
    n = c / np.linalg.norm(c)
    xi = xs - 0.5 * c
    xi -= np.outer(xi @ n, n)  # in the plane, from the foot of the line of centres
    M = (lam[:, None] * xi).sum(axis=0)
    M[c == 0.0] = 0.0  # the whole patch's moment and force are the octant's / share alike
    return float(np.linalg.norm(M) / (F * math.sqrt(area / math.pi)))


def friction_measures_3d(R0, sy, volume, history, results) -> dict:
    """The measures of the walls with friction per wall family (FRICTION_COLUMNS: "top" the
    wall normal to z, "lateral" those normal to x and y), from the slip history
    (driver.CellState.friction) and the increment's friction ({label: (nodes, states, w_T,
    t_T, t_N)}, solver.friction_3d): T / F = sum |t_T| / sum t_N over the family's held nodes
    (the friction coefficient the contacts mobilise, mu while every node slips: in the plane
    the force has no one sign, so its size; nan without a held node), the largest slip a node
    has accumulated over R0, and the dissipation over sigma_y V0 (V0 the octant's volume)."""
    out, work = {}, 0.0
    for family, labels in FROM_PATH.items():
        mine = [k for k in labels if f"{k}.slip" in history]
        if not mine:
            continue
        ratio, slip = FRICTION_COLUMNS[family]
        T = N = 0.0
        for k in mine:
            held = (results or {}).get(k)
            if held is not None:
                T += float(np.sqrt(np.einsum("nk,nk->n", held[3], held[3])).sum())
                N += float(held[4].sum())
            work += float(history[f"{k}.dissipation"])
        out[ratio] = T / N if N > 0 else math.nan
        out[slip] = max(float(np.max(history[f"{k}.slip"], initial=0.0)) for k in mine) / R0
    out[DISSIPATION_COLUMN] = work / (sy * volume)
    return out
