"""Output fields of one converged increment as plain arrays (what a VTK frame carries).

Pure functions of an :class:`powdercompact.driver.Increment`; nothing is stored, and
:func:`frame_fields` computes only the fields asked for (the Cauchy stress once, if any
stress field is asked for).

Conventions (docs/architecture.md): tensors (e, q, 3, 3) in the order (r, z, theta)
(plane strain: (x, y, out-of-plane)); cell fields are volume-weighted averages over the
quadrature points of each cell:

- stress-type fields (Cauchy stress, von Mises, pressure) are current-configuration densities,
  so they are averaged with the current volume weights J dV (dV = ``geom.dV``, the reference
  weight; J = 1 at small strain): <sigma> = sum_q sigma J dV / sum_q J dV;
- the effective plastic strain is a material quantity, averaged with the reference dV.

Signs: ``stress`` is the Cauchy stress with tension > 0 as (rr, zz, tt, rz); ``pressure`` is
the mean pressure -tr(sigma)/3, **positive in compression** (unlike ``ElementResponse.pressure``,
which is tension > 0); ``contact_pressure`` is the wall's normal traction, positive in
compression. With a wall with friction, ``slip`` is each node's accumulated slip on its walls
(length) and ``tangential_traction`` the walls' tangential traction on the particle along +r on
the top wall, +z on the lateral (solver.friction's tangent t; 0 off contact).
"""

from __future__ import annotations

import numpy as np

from powdercompact.elements import get_family
from powdercompact.materials.base import equivalent_plastic_strain
from powdercompact.scene.output import FRICTION_FIELDS  # only with a wall with friction

I3 = np.eye(3)
CELL_FIELDS = ("stress", "von_mises", "pressure", "eff_plastic_strain")
POINT_FIELDS = ("displacement", "contact_status", "contact_pressure")
DEFAULT_FIELDS = POINT_FIELDS + CELL_FIELDS  # what a frame carries unless told
FIELDS = DEFAULT_FIELDS + FRICTION_FIELDS
# contact_status: 0 free, 1 on a z = const wall, 2 on an r = const wall, 3 both, 4 on any
# other wall (tilted or curved), added to the others' codes
STATUS_CODE = {"z": 1, "r": 2, None: 4}


# -- stresses -------------------------------------------------------------------------------------
def deformation_gradient(inc) -> np.ndarray:
    """F = I + H (e, q, 3, 3) at the increment's displacement."""
    return I3 + inc.model.system.gradient(inc.cell.u)


def cauchy_stress(inc) -> np.ndarray:
    """Cauchy stress sigma (e, q, 3, 3): P F^T / J at finite strain, P itself at small strain.

    ``inc.response.P`` is the first Piola stress including the volumetric part (the mixed
    element's projected pressure where it has one).
    """
    P = inc.response.P
    if not inc.model.system.kinematics.finite:
        return P
    F = deformation_gradient(inc)
    J = np.linalg.det(F)  # (e, q)
    return np.einsum("eqik,eqjk->eqij", P, F) / J[..., None, None]


def current_weights(inc) -> np.ndarray:
    """Current volume weights J dV (e, q) (dV at small strain)."""
    dV = inc.model.system.geom.dV
    if not inc.model.system.kinematics.finite:
        return dV
    return np.linalg.det(deformation_gradient(inc)) * dV


def cell_average(values: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """sum_q w v / sum_q w per cell: values (e, q, ...) and weights (e, q) -> (e, ...)."""
    values = np.asarray(values)
    w = weights.reshape(weights.shape + (1,) * (values.ndim - 2))  # (e, q, 1, ...)
    return (values * w).sum(axis=1) / w.sum(axis=1)


def stress_components(sigma: np.ndarray) -> np.ndarray:
    """(..., 3, 3) symmetric tensors -> (..., 4) components (rr, zz, tt, rz)."""
    return np.stack(
        [sigma[..., 0, 0], sigma[..., 1, 1], sigma[..., 2, 2], sigma[..., 0, 1]], axis=-1
    )


def von_mises(sigma: np.ndarray) -> np.ndarray:
    """sqrt(3/2 s : s) with s = dev sigma, (..., 3, 3) -> (...)."""
    s = sigma - np.trace(sigma, axis1=-2, axis2=-1)[..., None, None] * I3 / 3.0
    return np.sqrt(1.5 * np.einsum("...ij,...ij->...", s, s))


def mean_pressure(sigma: np.ndarray) -> np.ndarray:
    """-tr(sigma) / 3 (...), positive in compression."""
    return -np.trace(sigma, axis1=-2, axis2=-1) / 3.0


def eff_plastic_strain(inc) -> np.ndarray:
    """Cell average (reference dV) of the paper's sqrt(2/3 eps_p : eps_p), (e,).

    A material without a plastic strain in its state (no "eps_p") gives zeros.
    """
    state = inc.cell.material
    dV = inc.model.system.geom.dV
    if "eps_p" not in state:
        return np.zeros(len(dV))
    return cell_average(equivalent_plastic_strain(state), dV)


# -- contact --------------------------------------------------------------------------------------
def contact_status(inc) -> np.ndarray:
    """(n,) int32 per node: 0 free, 1 on a z = const wall (the unit cell's top), 2 on an
    r = const wall (its lateral one), 3 both; 4 is added for any other wall."""
    status = np.zeros(len(inc.model.mesh.nodes), dtype=np.int32)
    for label, wall in inc.model.walls.items():
        status[inc.cell.active.get(label, [])] += STATUS_CODE[wall.axis]
    return status


def surface_edges(model) -> np.ndarray:
    """The surface's edges (m, 2 or 3) as (start, end[, mid]).

    The mesh edge set whose nodes are the model's surface nodes; failing that, edges chained
    from the surface node ids in order (linear pairs, or (2i, 2i+2, 2i+1) for quadratic cells).
    """
    mesh, surface = model.mesh, np.asarray(model.surface)
    for edges in mesh.edge_sets.values():
        if np.array_equal(np.unique(edges), np.unique(surface)):
            return edges
    if mesh.cells.shape[1] in (6, 8, 9):
        return np.stack([surface[0:-1:2], surface[2::2], surface[1::2]], axis=1)
    return np.stack([surface[:-1], surface[1:]], axis=1)


def tributary_areas(model, x: np.ndarray, wall) -> np.ndarray:
    """(n,) area of the wall that each surface node carries, in the configuration ``x`` (n, 2).

    The consistent (shape-function) area A_a = sum_edges int N_a rho |dt/dxi| dxi, where t is
    the coordinate along the wall's tangent at the point (r for a z = const wall, z for an
    r = const one; the wall's tangent (ContactWall.tangent) in general) and rho = 2 pi r
    in axisymmetry (full revolution, as the nodal forces are) or 1 in plane strain (per unit
    thickness). On a linear edge (i, j) node i gets 2 pi |t_j - t_i| (2 r_i + r_j) / 6: to first
    order the "2 pi r_i times half the adjacent edge lengths along the wall", but exact for a
    uniform pressure and non-zero at the pole r = 0, where that rule would give 0. The areas of
    all nodes sum to the exact projected area (pi r_max^2 for the top wall). Non-surface nodes: 0.
    """
    edges = surface_edges(model)  # (m, k)
    line = get_family(model.mesh.element).edge  # the sympy-derived L2/L3 edge functions
    xi, w = line.quadrature(3)  # exact: N (deg 2) * r (deg 2) * dt/dxi (deg 1) = 5
    N, dN = line.shape(xi), line.dshape(xi)  # (g, k)
    xe = x[edges]  # (m, k, 2)
    dx = np.einsum("mkc,gk->mgc", xe, dN)  # (m, g, 2) dx/dxi
    tan = wall.tangent(np.einsum("mkc,gk->mgc", xe, N).reshape(-1, 2)).reshape(dx.shape)
    dt = np.abs(dx[..., 0] * tan[..., 0] + dx[..., 1] * tan[..., 1])  # (m, g) along the wall
    rho = 2 * np.pi * (x[edges, 0] @ N.T) if model.section == "axisymmetric" else 1.0
    per_node = np.einsum("g,ga,mg->ma", w, N, rho * dt)  # (m, k)
    areas = np.zeros(len(x))
    np.add.at(areas, edges, per_node)
    return areas


def current_positions(inc) -> np.ndarray:
    """(n, 2) nodal positions X + u."""
    return inc.model.mesh.nodes + inc.cell.u.reshape(-1, 2)


def contact_pressure(inc) -> np.ndarray:
    """(n,) normal contact pressure (> 0 compressive): nodal wall force / tributary area.

    Zero off contact; a node held by both walls gets the larger of its two pressures.
    """
    x = current_positions(inc)
    p = np.zeros(len(x))
    for label, wall in inc.model.walls.items():
        nodes = np.asarray(inc.cell.active.get(label, []), dtype=np.int64)
        if not len(nodes):
            continue
        force = wall.normal_forces(inc.f_int, nodes, x)
        p[nodes] = np.maximum(p[nodes], force / tributary_areas(inc.model, x, wall)[nodes])
    return p


def slip(inc) -> np.ndarray:
    """(n,) the slip each node has accumulated on the walls with friction (CellState.friction;
    summed over the walls of a node held by two), length."""
    out = np.zeros(len(inc.model.mesh.nodes))
    for label, wall in inc.model.walls.items():
        key = f"{label}.slip"
        if key in inc.cell.friction:
            np.add.at(out, wall.candidates, inc.cell.friction[key])
    return out


def tangential_traction(inc) -> np.ndarray:
    """(n,) the tangential traction of the walls with friction on the held nodes: the nodal
    tangential reaction t_T (NewtonResult.friction) over the tributary area; 0 elsewhere."""
    x = current_positions(inc)
    out = np.zeros(len(x))
    for label, (nodes, _, _, t_T, _) in (inc.friction or {}).items():
        wall = inc.model.walls[label]
        out[nodes] += t_T / tributary_areas(inc.model, x, wall)[nodes]
    return out


# -- all together ---------------------------------------------------------------------------------
def frame_fields(inc, fields=DEFAULT_FIELDS) -> tuple[dict, dict]:
    """(point_data, cell_data) of the asked-for ``fields`` (see :data:`FIELDS`).

    ``"displacement"`` is not returned here: a frame always carries it (it places the nodes).
    """
    unknown = set(fields) - set(FIELDS)
    if unknown:
        raise ValueError(f"unknown fields {sorted(unknown)}; available: {list(FIELDS)}")
    point, cell = {}, {}
    if "contact_status" in fields:
        point["contact_status"] = contact_status(inc)
    if "contact_pressure" in fields:
        point["contact_pressure"] = contact_pressure(inc)
    if "slip" in fields:
        point["slip"] = slip(inc)
    if "tangential_traction" in fields:
        point["tangential_traction"] = tangential_traction(inc)
    cell |= _cell_fields(inc, fields, stress_components)  # stress (e, 4)
    return point, cell


def _cell_fields(inc, fields, layout) -> dict:
    """The cell averages asked for among stress (laid out by ``layout`` from (e, 3, 3)),
    von_mises, pressure and eff_plastic_strain; the stresses are computed only when asked."""
    cell = {}
    if {"stress", "von_mises", "pressure"} & set(fields):
        sigma, w = cauchy_stress(inc), current_weights(inc)  # (e, q, 3, 3), (e, q)
        if "stress" in fields:
            cell["stress"] = layout(cell_average(sigma, w))
        if "von_mises" in fields:
            cell["von_mises"] = cell_average(von_mises(sigma), w)
        if "pressure" in fields:
            cell["pressure"] = cell_average(mean_pressure(sigma), w)
    if "eff_plastic_strain" in fields:
        cell["eff_plastic_strain"] = eff_plastic_strain(inc)
    return cell


# -- the 3D cells ----------------------------------------------------------------------------------

def solid_fields(inc, fields=DEFAULT_FIELDS) -> tuple[dict, dict]:
    """(point_data, cell_data) of a 3D cell's increment: ``stress`` (e, 6) as (xx, yy, zz, xy,
    yz, xz), ``von_mises``, ``pressure``, ``eff_plastic_strain`` as in 2D, and
    ``contact_status`` the sum of 1, 2, 4 for a node held by the wall normal to x, y, z, and
    with friction ``slip`` as in 2D (``contact_pressure`` and ``tangential_traction`` are
    section fields, with tributary lengths: not written in 3D)."""
    point, cell = {}, {}
    if "contact_status" in fields:
        status = np.zeros(len(inc.model.mesh.nodes), dtype=np.int64)
        for bit, label in enumerate("xyz"):
            status[inc.cell.active.get(label, [])] += 1 << bit
        point["contact_status"] = status
    if "slip" in fields and inc.cell.friction:
        point["slip"] = slip(inc)
    cell |= _cell_fields(inc, fields, _solid_stress_components)
    return point, cell


def _solid_stress_components(s: np.ndarray) -> np.ndarray:
    """(e, 6) as (xx, yy, zz, xy, yz, xz) from (e, 3, 3)."""
    return np.stack([s[:, 0, 0], s[:, 1, 1], s[:, 2, 2], s[:, 0, 1], s[:, 1, 2], s[:, 0, 2]],
                    axis=-1)
