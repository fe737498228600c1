"""The unit-cell model: mesh, material, element, symmetry conditions and the walls it needs.

The unit cell is a composition of two plane walls with its own names ("top" at z = H, normal
-e_z; "lateral" at r = R, normal -e_r) and its own measures (cells/measures_2d.py); the driver, the
solver, wall control and the observers see only the ContactWall protocol and the methods
``positions``, ``where``, ``describe_positions`` and ``measure`` below. Only what is asked for
is built: a uniaxial model has no lateral wall, a radial one no top wall.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.cells.measures_2d import (
    INWARD,
    bounded_volume,
    check_wall_names,
    measures,
    particle_volume,
)
from powdercompact.contact import flat_wall
from powdercompact.solver.constraints import Constraints

WALL_NORMALS = {"top": "z", "lateral": "r"}
# the strain each wall's position stands for (H = R0 e^Ez, R = R0 e^Er): (name, component of
# the path direction (dEr, dEz))
WALL_STRAINS = {"top": ("Ez", 1), "lateral": ("Er", 0)}


def symmetry_constraints(mesh, axis="axis", symmetry="symmetry") -> Constraints:
    """u_r = 0 on the axis r = 0 and u_z = 0 on the symmetry plane z = 0 (paper, Fig. 3)."""
    dofs = np.concatenate([2 * mesh.node_sets[axis], 2 * mesh.node_sets[symmetry] + 1])
    dofs = np.unique(dofs)
    return Constraints(dofs, np.zeros(len(dofs)))


class UnitCellModel:
    """One sphere (or cylinder) quadrant between rigid walls at H and R (frictionless unless said).

    shapes: {label: (wall class, parameters)} for a wall that is not a plane (a sphere or
    cylinder punch in place of the top wall: ContactWall.facing places its leading point at
    the wall's position, so H is the punch's lowest point and the load paths drive it as they
    drive the plane); a wall not named there is the unit cell's plane.
    walls: the labels among ("top", "lateral") that this scene has; both start touching the
    particle, H = R = R0 (pole and equator). friction: {label: Friction or its scene spelling}
    for a wall that is not frictionless (contact.friction; solver.friction enforces it).
    axis, symmetry, surface name the mesh's node sets
    (a Rectangle's are "left", "bottom" and, for a top wall, "top").
    """

    def __init__(self, mesh, material, *, R0=1.0, section="axisymmetric", strain="finite",
                 pressure="P0", walls=("top", "lateral"), surface="surface", axis="axis",
                 symmetry="symmetry", H0=None, shapes=None, friction=None):
        check_wall_names(walls, WALL_NORMALS)
        self.mesh = mesh
        self.R0 = float(R0)
        self.section = section
        self.material = material
        self.system = MechanicalSystem(mesh, material, section=section, strain=strain,
                                       pressure=pressure)
        self.base = symmetry_constraints(mesh, axis, symmetry)
        self.surface = np.asarray(mesh.node_sets[surface])
        sym = mesh.node_sets[symmetry]
        self.equator = int(sym[np.argmax(mesh.nodes[sym, 0])])  # mid-section radius R, z = 0
        self.H0 = None if H0 is None else float(H0)
        start = {"top": self.R0 if H0 is None else float(H0), "lateral": self.R0}
        shapes = shapes or {}
        self.walls = {label: (flat_wall(label, self.surface, start[label], WALL_NORMALS[label])
                              if label not in shapes else
                              shapes[label][0].facing(label, self.surface, start[label],
                                                      INWARD[label], **shapes[label][1]))
                      for label in walls}
        for w in self.walls.values():
            w.check_section(section)
        check_wall_names(friction or {}, walls)
        for label, law in (friction or {}).items():
            self.walls[label].friction = law

    def wall_labels(self, names) -> tuple[str, ...]:
        """This model's walls standing for a load path's wall ``names``: the same names."""
        return tuple(names)

    # -- the unit cell's names: strains <-> wall positions, and its measures ---------------------
    def positions(self, path, start, t) -> dict:
        """Wall positions {label: H or R} at control t of ``path`` from start = (Er0, Ez0)."""
        return path.positions(self.R0, start, t)

    def where(self, path, start, t) -> str:
        """The driven strains at control ``t`` of ``path`` from ``start`` = (Er, Ez), as the user
        reads them ("Ez = -0.0263"; both strains when both walls are driven)."""
        strains = path.strains(start, t)  # a path with turning points knows its own (Er, Ez)
        parts = [f"{name} = {strains[k]:.4g}" for label, (name, k)
                 in WALL_STRAINS.items() if label in path.walls]
        return ", ".join(parts) or f"Ez = {strains[1]:.4g}"

    def describe_positions(self, positions) -> str:
        """Wall positions as strains ("Ez = -0.1, Er = -0.1")."""
        return ", ".join(f"{WALL_STRAINS[w][0]} = {np.log(p / self.R0):.4g}"
                         for w, p in positions.items() if w in WALL_STRAINS)

    def measure(self, u, f_int, active, engaged) -> dict:
        """The unit-cell measures (measures_2d.measures) of the state u with the walls ``engaged``
        (a wall the stage does not drive is no wall: Sr = 0 after a closed-die precompact)."""
        x = self.mesh.nodes + u.reshape(-1, 2)
        walls = {k: (w, active[k], w.normal_forces(f_int, active[k], x))
                 for k, w in self.walls.items() if k in engaged}
        out = measures(self.R0, self.section, self.surface, x, walls.get("top"),
                       walls.get("lateral"), self.equator, volume=self.volume)
        sy = getattr(self.material, "sigma_y", None) or 1.0
        for key in ("pz", "pr", "Sz", "Sr", "Sm", "S"):
            if key in out:
                out[f"{key}_sy"] = out[key] / sy
        # each wall's normal force over sigma_y R0^2 (the whole revolution; the lateral band's
        # both halves): the force of DEM contact laws
        out["Fz_syR02"] = out["Lz"] / (sy * self.R0**2)
        out["Fr_syR02"] = out["Lr"] / (sy * self.R0**2)
        return out

    @functools.cached_property
    def volume(self) -> float:
        """The meshed particle's reference volume in the quadrant's cell: sum of the quadrature
        weights dV (2 pi r dA in axisymmetry), what the density is computed from."""
        return float(self.system.geom.dV.sum())

    @property
    def fill(self) -> float:
        """The meshed particle's volume over the exact sphere's or cylinder's (1 - fill is the
        volume the straight-sided cells cut off the circle: 5.2 % for Q4 at level 0)."""
        return self.volume / particle_volume(self.R0, self.section)

    @property
    def initial_density(self) -> float:
        """The density of the undeformed cell (R = R0, H = H0), as the measures compute it
        (nan where the walls do not close the cell: measures_2d.bounded_volume)."""
        H0 = self.R0 if self.H0 is None else self.H0
        cell = bounded_volume(self.R0, H0, self.section, self.walls.get("top"),
                              self.walls.get("lateral"))
        return self.volume / cell if cell is not None else float("nan")

    @property
    def density_follows_strains(self) -> bool:
        """Whether the density is eq. 1's function of (Er, Ez) alone, as the load paths and the
        target checks compute it: plane walls only (a curved wall adds its cap to the cell)."""
        return all(w.cell_gap(1.0, self.section) == 0.0 for w in self.walls.values())

    def measure_notes(self) -> list[str]:
        """What run.json says about the measures of this cell: how a curved wall's cell volume
        is taken, and where the density is not reported (docs/scene.md, history.csv)."""
        top = self.walls.get("top")
        if top is None or self.density_follows_strains:
            return []
        rho = top.curvature_radius
        shape = f"the top wall ({top.name}" + (f", radius {rho:.6g} R0)" if rho else ")")
        if math.isnan(self.initial_density):
            return [f"density not reported (nan): {shape} does not close the cell of radius "
                    f"R = {self.R0:.6g} R0 (an indenter narrower than the cell, or a shape "
                    "that does not give its cap, ContactWall.cell_gap); no check (pores closed, "
                    "target reachability) rests on the density"]
        return [f"density: the cell's volume is the volume between the walls, that under the "
                f"plane z = H plus the cap {shape} holds above it over r <= R (docs/theory.md, "
                f"\"The cell under a curved wall\"); not reported (nan) at a row where R "
                "exceeds the wall's radius"]

    @property
    def penetration_tol(self) -> float:
        """How deep a node may enter a wall within a step: 5 % of the yield displacement
        (sigma_y / E) x (smallest surface edge), so a new contact never jumps the load."""
        xs = self.mesh.nodes[self.surface]
        h = float(np.linalg.norm(np.diff(xs, axis=0), axis=1).min())
        sy = getattr(self.material, "sigma_y", None) or 1e-3 * self.material.E
        return 0.05 * sy / self.material.E * h

    @property
    def length_floor(self) -> float:
        """1e-6 R0: with the relative step test sqrt(tol) x this, a correction below 1e-10 R0 is
        converged even when the displacements themselves are still tiny (the first steps)."""
        return 1e-6 * self.R0

    @property
    def force_floor(self) -> float:
        """1e-5 E R0^2: below tol times this, a residual is round-off (noise ~ 1e-13 E R0^2)."""
        return 1e-5 * float(self.material.E) * self.R0**2
