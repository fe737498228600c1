"""The simple cubic cell in 3D: the sphere octant, three symmetry planes, three plane walls.

The load paths speak of the unit cell's walls "top" (z = H) and "lateral" (r = R); here "top"
is the wall normal to z and "lateral" the two walls normal to x and y, moved together
(Ex = Ey = Er), so every path of loadpaths/ drives this cell unchanged (uniaxial with free
lateral walls, closed die, isostatic, proportional). The driver, wall control and the observers
see only the ContactWall protocol and the methods that UnitCellModel has
(docs/architecture.md); the measures are measures_3d.measures (docs/theory.md section 11).
"""

from __future__ import annotations

import functools

import numpy as np

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.cells.measures_2d import check_wall_names, particle_volume
from powdercompact.cells.measures_3d import (
    AXES,
    FROM_PATH,
    INWARD,
    LATTICE_FRICTION,
    LATTICES,
    contact_lines,
    contact_radius,
    friction_measures_3d,
    initial_density,
    lattice_measures,
    measures,
    meridians,
)
from powdercompact.contact import Friction, LatticePlaneWall, PlaneWall
from powdercompact.solver.constraints import Constraints


def symmetry_constraints_3d(mesh) -> Constraints:
    """u_k = 0 on the symmetry plane x_k = 0 (node sets "x0", "y0", "z0")."""
    dofs = np.unique(np.concatenate([3 * mesh.node_sets[f"{a}0"] + k
                                     for k, a in enumerate(AXES)]))
    return Constraints(dofs, np.zeros(len(dofs)))


class CubicCellModel:
    """The octant of one sphere of a simple cubic array between walls at Lx, Ly, Lz.

    walls: the unit cell's names among ("top", "lateral") this scene has; "lateral" makes the
    two walls normal to x and y. All start touching the particle at R0 (the three poles).
    friction: {name: Friction or its scene spelling} for the walls ("top", "lateral": both
    walls normal to x and y) that are not frictionless (solver.friction_3d enforces it).
    """

    section = "3d"

    def __init__(self, mesh, material, *, R0=1.0, strain="finite", pressure="P0",
                 walls=("top", "lateral"), array="simple_cubic", friction=None):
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
        self.walls = self.make_walls(walls)
        check_wall_names(friction or {}, walls)
        for name, law in (friction or {}).items():
            for k in self.wall_labels((name,)):
                self.walls[k].friction = law
        self.lines = meridians(mesh.nodes, self.surface, mesh.node_sets)
        self.poles = {k: int(mesh.node_sets[f"pole_{k}"][0]) for k in AXES}

    def make_walls(self, names) -> dict:
        """The plane walls x_k = L_k for the unit cell's wall ``names``, touching the poles."""
        return {k: PlaneWall(k, self.surface, self.R0, normal=INWARD[k])
                for k in self.wall_labels(names)}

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
        """measures_3d.measures of the state u with the walls ``engaged``; stresses also over
        sigma_y (the history's *_sy)."""
        x = self.mesh.nodes + u.reshape(-1, 3)
        walls = {k: (w, active[k], w.normal_forces(f_int, active[k], x))
                 for k, w in self.walls.items() if k in engaged}
        out = measures(self.R0, x, walls, self.lines, self.poles, self.volume,
                       self.mesh.face_sets["surface"])
        sy = getattr(self.material, "sigma_y", None) or 1.0
        for key in ("px", "py", "pz", "pr", "Sx", "Sy", "Sz", "Sr", "Sm", "S"):
            out[f"{key}_sy"] = out[key] / sy
        for k in AXES:  # the whole wall's force (four octants: one particle contact)
            out[f"F{k}_syR02"] = out[f"L{k}"] / (sy * self.R0**2)
        return out

    def friction_measures(self, history, results) -> dict:
        """The friction's history columns per wall family (measures_3d.friction_measures_3d)."""
        sy = getattr(self.material, "sigma_y", None) or 1.0
        return friction_measures_3d(self.R0, sy, self.volume, history, results)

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


class LatticeCellModel(CubicCellModel):
    """The octant of one sphere of a simple cubic, BCC or FCC array, every contact a
    contact.LatticePlaneWall (the bisector of the line of centres to a neighbour, moving with
    the macroscopic stretch; docs/theory.md section 11, "BCC and FCC").

    The cell's pose is its three half-sides L = L0 (e^Ex, e^Ey, e^Ez), L0 = a0 / 2; every
    wall's position is L. The load paths drive it as the cubic cell: "top" is Ez, "lateral"
    Ex = Ey; all the walls take part in every stage. Strain-controlled paths only: with a
    free strain (uniaxial, radial, unloading) Sigma_xx = 0 would need every nearest contact
    open (each pushes along x too), so the free strain is not determined by frictionless
    planes (docs/theory.md section 11); the model refuses those paths by name.
    """

    def __init__(self, mesh, material, *, R0=1.0, strain="finite", pressure="P0",
                 walls=("top", "lateral"), array="bcc", families=None, friction=None):
        if array not in LATTICES:
            raise ValueError(f"array {array!r}: built are {', '.join(LATTICES)}")
        if any(Friction.parse(law).active for law in (friction or {}).values()):
            raise ValueError(f"array {array!r}: {LATTICE_FRICTION}")
        self.lattice = LATTICES[array]
        self.families = tuple(families or self.lattice.families)
        self.L0 = self.lattice.half_side * float(R0)
        super().__init__(mesh, material, R0=R0, strain=strain, pressure=pressure, walls=walls,
                         array=array)
        self.contact_lines = {label: contact_lines(mesh.nodes, self.surface, m)
                              for f in self.families for label, m in self.lattice.families[f]}

    def make_walls(self, names) -> dict:
        """One LatticePlaneWall per neighbour plane of the chosen families, at L = L0."""
        self.family_of = {label: f for f in self.families
                          for label, _ in self.lattice.families[f]}
        start = np.full(3, self.L0)
        return {label: LatticePlaneWall(label, self.surface, start, m)
                for f in self.families for label, m in self.lattice.families[f]}

    def wall_labels(self, names) -> tuple[str, ...]:
        """Every wall, for a path that drives both strains; a free strain is refused."""
        if set(names) != set(FROM_PATH):
            raise ValueError(f"array {self.array!r}: a path with a free strain (walls "
                             f"{sorted(names)}) is not determined by frictionless contacts "
                             "(docs/theory.md section 11); allowed: isostatic, closed_die, "
                             "proportional")
        return tuple(self.walls)

    def positions(self, path, start, t) -> dict:
        """Every wall at the half-sides L = L0 (e^Er, e^Er, e^Ez) at control t of ``path``."""
        Er, Ez = path.strains(start, t)
        L = self.L0 * np.exp(np.array([Er, Er, Ez]))
        return {k: L for k in self.walls}

    def describe_positions(self, positions) -> str:
        L = next(iter(positions.values()))
        return ", ".join(f"E{k} = {np.log(v / self.L0):.4g}" for k, v in zip(AXES, L,
                                                                             strict=True))

    def measure(self, u, f_int, active, engaged) -> dict:
        """measures_3d.lattice_measures of the state u; stresses and pressures also over
        sigma_y (*_sy)."""
        x = self.mesh.nodes + u.reshape(-1, 3)
        walls = {k: (w, active[k], w.normal_forces(f_int, active[k], x), self.family_of[k],
                     contact_radius(w, x, self.contact_lines[k], active[k]))
                 for k, w in self.walls.items() if k in engaged}
        L = next(iter(self.walls.values())).position
        out = lattice_measures(self.R0, self.lattice, L, x, walls, self.volume)
        sy = getattr(self.material, "sigma_y", None) or 1.0
        for key in ("Sx", "Sy", "Sz", "Sr", "Sm", "S", "p1", "p2", "pz"):
            if key in out:
                out[f"{key}_sy"] = out[key] / sy
        for i in ("1", "2"):
            if f"F{i}" in out:
                out[f"F{i}_syR02"] = out[f"F{i}"] / (sy * self.R0**2)
        return out

    @property
    def initial_density(self) -> float:
        """fill x the array's density: per_cell x 8 x the octant's volume over (2 L0)^3."""
        return self.lattice.per_cell * self.volume / self.L0**3
