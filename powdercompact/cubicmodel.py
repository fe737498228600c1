"""The simple cubic cell in 3D: the sphere octant, three symmetry planes, three plane walls.

The load paths speak of the unit cell's walls "top" (z = H) and "lateral" (r = R); here "top"
is the wall normal to z and "lateral" the two walls normal to x and y, moved together
(Ex = Ey = Er), so every path of loadpaths/ drives this cell unchanged (uniaxial with free
lateral walls, closed die, isostatic, proportional). The driver, wall control and the observers
see only the ContactWall protocol and the methods that UnitCellModel has
(docs/architecture.md); the measures are cubiccell.measures (docs/theory.md section 11).
"""

from __future__ import annotations

import functools

import numpy as np

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.contact import PlaneWall
from powdercompact.cubiccell import AXES, FROM_PATH, INWARD, initial_density, measures, meridians
from powdercompact.solver.constraints import Constraints
from powdercompact.unitcell import check_wall_names, particle_volume


def symmetry_constraints_3d(mesh) -> Constraints:
    """u_k = 0 on the symmetry plane x_k = 0 (node sets "x0", "y0", "z0")."""
    dofs = np.unique(np.concatenate([3 * mesh.node_sets[f"{a}0"] + k
                                     for k, a in enumerate(AXES)]))
    return Constraints(dofs, np.zeros(len(dofs)))


class CubicCellModel:
    """The octant of one sphere of a simple cubic array between walls at Lx, Ly, Lz.

    walls: the unit cell's names among ("top", "lateral") this scene has; "lateral" makes the
    two walls normal to x and y. All start touching the particle at R0 (the three poles).
    """

    section = "3d"

    def __init__(self, mesh, material, *, R0=1.0, strain="finite", pressure="P0",
                 walls=("top", "lateral"), array="simple_cubic"):
        check_wall_names(walls, FROM_PATH)
        self.array = array
        self.density0 = initial_density(array)
        self.mesh = mesh
        self.R0 = float(R0)
        self.material = material
        self.system = MechanicalSystem(mesh, material, section="3d", strain=strain,
                                       pressure=pressure)
        self.base = symmetry_constraints_3d(mesh)
        self.surface = np.asarray(mesh.node_sets["surface"])
        self.walls = {k: PlaneWall(k, self.surface, self.R0, normal=INWARD[k])
                      for k in self.wall_labels(walls)}
        self.lines = meridians(mesh.nodes, self.surface, mesh.node_sets)
        self.poles = {k: int(mesh.node_sets[f"pole_{k}"][0]) for k in AXES}

    def wall_labels(self, names) -> tuple[str, ...]:
        """This model's walls standing for the unit cell's ``names`` ("lateral" -> x, y)."""
        return tuple(k for k in AXES if any(k in FROM_PATH[n] for n in names))

    # -- the cell's names: strains <-> wall positions, and its measures ------------------------
    def positions(self, path, start, t) -> dict:
        """Wall positions {x, y, z: L} at control t of ``path`` (lateral -> x and y)."""
        out = {}
        for name, L in path.positions(self.R0, start, t).items():
            out.update({k: L for k in FROM_PATH[name]})
        return out

    def where(self, path, start, t) -> str:
        """The driven strains at ``t`` ("Ez = -0.0263"; Ex = Ey = Er with lateral walls)."""
        Er, Ez = path.strains(start, t)
        parts = [f"Ez = {Ez:.4g}"] if "top" in path.walls or not path.walls else []
        if "lateral" in path.walls:
            parts.append(f"Ex = Ey = {Er:.4g}")
        return ", ".join(parts)

    def describe_positions(self, positions) -> str:
        return ", ".join(f"E{k} = {np.log(p / self.R0):.4g}" for k, p in positions.items())

    def measure(self, u, f_int, active, engaged) -> dict:
        """cubiccell.measures of the state u with the walls ``engaged``; stresses also over
        sigma_y (the history's *_sy)."""
        x = self.mesh.nodes + u.reshape(-1, 3)
        walls = {k: (w, active[k], w.normal_forces(f_int, active[k], x))
                 for k, w in self.walls.items() if k in engaged}
        out = measures(self.R0, x, walls, self.lines, self.poles, self.volume)
        sy = getattr(self.material, "sigma_y", None) or 1.0
        for key in ("px", "py", "pz", "pr", "Sx", "Sy", "Sz", "Sr", "Sm", "S"):
            out[f"{key}_sy"] = out[key] / sy
        return out

    @functools.cached_property
    def volume(self) -> float:
        """The meshed octant's reference volume (sum of the quadrature weights)."""
        return float(self.system.geom.dV.sum())

    @property
    def fill(self) -> float:
        """The meshed octant's volume over the exact one, pi R0^3 / 6."""
        return self.volume / particle_volume(self.R0, "3d")

    @property
    def initial_density(self) -> float:
        """fill x pi / 6: the octant over the cube R0^3."""
        return self.volume / self.R0**3

    @property
    def penetration_tol(self) -> float:
        """5 % of the yield displacement times the smallest edge of the surface faces."""
        corners = self.mesh.face_sets["surface"][:, :4]
        x = self.mesh.nodes[corners]
        h = float(np.linalg.norm(x - np.roll(x, 1, axis=1), axis=2).min())
        sy = getattr(self.material, "sigma_y", None) or 1e-3 * self.material.E
        return 0.05 * sy / self.material.E * h

    @property
    def length_floor(self) -> float:
        return 1e-6 * self.R0

    @property
    def force_floor(self) -> float:
        return 1e-5 * float(self.material.E) * self.R0**2
