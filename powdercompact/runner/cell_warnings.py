"""Warnings about the unit cell's measures (one line each, also in run.json).

- A wall more sharply curved than the surface where it touches: with its curvature radius
  below the spacing of the surface nodes at its leading point, the contact is carried by one or
  two nodes, and its extent a (placed between the last held node and the first open one,
  measures_2d.contact_extent) and mean pressure pz are not resolved.
- A BCC or FCC cell on a mesh whose stresses were measured to differ from the level-2 octant
  graded to the contacts by more than LATTICE_LIMIT: Sz/sigma_y at -Ez = 0.08 in closed die
  (LATTICE_SZ), with the poles' grading (the contacts start where its cells are largest) or
  below level 2.
"""

from __future__ import annotations

import math

import numpy as np

# Sz/sigma_y at -Ez = 0.08, closed die, H8/P0 octant, J2 E/sigma_y = 1000, nu = 0.3, finite
# strain, default [stepping] (docs/theory.md section 11, "The mesh near the contacts"; the
# commands there). Level 2 with focus "contacts" is the reference.
LATTICE_SZ = {
    ("bcc", 1, "poles"): 0.0672, ("bcc", 1, "contacts"): 0.1399, ("bcc", 2, "poles"): 0.1693,
    ("bcc", 2, "contacts"): 0.2023,
    ("fcc", 1, "poles"): 0.2924, ("fcc", 1, "contacts"): 0.3574, ("fcc", 2, "poles"): 0.4457,
    ("fcc", 2, "contacts"): 0.4849,
}
LATTICE_LIMIT = 0.05


def cell_warnings(scene, model) -> list[str]:
    """One line per wall of ``model`` that its surface does not resolve, and per lattice cell
    on a mesh measured to be far from its level-2 reference."""
    return _needles(model) + _lattice(scene)


def _lattice(scene) -> list[str]:
    array = scene.geometry.array
    if scene.geometry.kind != "sphere3d" or array not in ("bcc", "fcc"):
        return []
    mesh = scene.mesh
    if mesh.element != "H8" or mesh.surface_refinement != 1:
        return []  # measured for the plain H8 octant only
    if mesh.level >= 2 and mesh.focus == "contacts":
        return []  # the reference (no finer one measured)
    ref = LATTICE_SZ.get((array, 2, "contacts"))
    level = 2 if (array, 2, mesh.focus) in LATTICE_SZ and mesh.level >= 2 else 1
    got = LATTICE_SZ.get((array, level, mesh.focus))
    if ref is None or got is None:
        return []
    diff = got / ref - 1.0
    if abs(diff) <= LATTICE_LIMIT:
        return []
    where = (f"[mesh] level = {mesh.level}, focus = \"{mesh.focus}\"" if mesh.level < 2
             else f"[mesh] focus = \"{mesh.focus}\"")
    coarse = " (level 0 is coarser still)" if mesh.level == 0 else ""
    return [f"{where}: the {array.upper()} cell's stresses on this octant were measured "
            f"{100 * abs(diff):.0f} % {'below' if diff < 0 else 'above'} the level-2 octant "
            f"graded to the contacts (closed die, Sz/sigma_y at -Ez = 0.08: {got:.4g} at level "
            f"{level} against {ref:.4g}; docs/theory.md section 11){coarse}; use level = 2 "
            "with focus = \"contacts\""]


def surface_spacing(model, wall) -> float:
    """The surface node spacing where ``wall`` first touches the undeformed particle: the
    longer of the surface edges at the node nearest to it."""
    surface = np.asarray(model.surface)
    x = model.mesh.nodes[surface]
    k = int(np.argmin(wall.gap(x)))
    edges = np.linalg.norm(np.diff(x, axis=0), axis=1)
    near = [edges[i] for i in (k - 1, k) if 0 <= i < len(edges)]
    return float(max(near))


def _needles(model) -> list[str]:
    out = []
    for label, wall in getattr(model, "walls", {}).items():
        rho = getattr(wall, "curvature_radius", None)
        if rho is None or not math.isfinite(rho) or not hasattr(model, "surface"):
            continue
        h = surface_spacing(model, wall)
        if rho < h:
            out.append(f"[walls.{label}] radius = {rho:g}: the wall's curvature radius is below "
                       f"the surface node spacing where it touches ({h / model.R0:.4g} R0), so "
                       "its contact is carried by one or two nodes and the contact radius and "
                       "pressure are not resolved (a is placed between the held node and the "
                       "next); refine the surface ([mesh] surface_refinement, level) to a "
                       "spacing below the radius")
    return out
