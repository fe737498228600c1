"""The Scene root model: every table, the checks across tables, and the table map."""

from __future__ import annotations

import math
from typing import Any

from pydantic import BaseModel, Field, ValidationError, ValidationInfo, model_validator

from powdercompact.cells.measures_2d import (
    FULL_DENSITY,
    bounded_volume,
    density_at,
    particle_volume,
)
from powdercompact.cells.measures_3d import LATTICE_FRICTION, initial_density
from powdercompact.contact import WALLS
from powdercompact.errors import plain
from powdercompact.loadpaths.paths import LOADPATHS
from powdercompact.materials import MATERIALS
from powdercompact.scene.accuracy import Accuracy, accuracy_problems
from powdercompact.scene.base import _given, _Table
from powdercompact.scene.errors import SceneError, _nested, describe
from powdercompact.scene.geometry import (
    DEFAULT_PRESSURE,
    MESH_KEYS,
    MESH_KEYS_USED,
    SOLID_ELEMENTS,
    Geometry,
    MeshSpec,
)
from powdercompact.scene.material import Kinematics, MaterialSpec
from powdercompact.scene.output import FRICTION_FIELDS, Output
from powdercompact.scene.plugins import owners
from powdercompact.scene.stages import Load, Stage
from powdercompact.scene.stepping import Stepping
from powdercompact.scene.targets import target_problems
from powdercompact.scene.walls import Walls

# The axisymmetric sphere's default discretisation: level 1 with the surface refined 8 times and
# the contact events held implicitly, more accurate and cheaper on the three calibrated paths
# than the level-3 unrefined mesh with landed events before it, and on their Pareto fronts but
# for knob runs of its own that win by a tooth's phase at one point (docs/accuracy.md).
SPHERE_DEFAULTS = {"mesh": {"level": 1, "surface_refinement": 8},
                   "stepping": {"contact_events": "implicit"}}
WITHOUT = {"top": "Sz = 0", "lateral": "Sr = 0"}  # what a path without the wall leaves free


def _nan(value) -> bool:
    """A density that is not reported (nan; None is the plane's, known)."""
    return value is not None and math.isnan(value)


class SceneInfo(_Table):
    """`[scene]`: the run's name and description (docs/scene.md, "[scene]")."""

    name: str | None = Field(None, min_length=1, max_length=200)
    description: str | None = Field(None, max_length=10000)


class Scene(_Table):
    """A validated scene. Build it with :func:`load_scene` or :meth:`Scene.model_validate`."""

    scene: SceneInfo = Field(default_factory=SceneInfo)
    geometry: Geometry = Field(default_factory=Geometry)
    mesh: MeshSpec = Field(default_factory=MeshSpec)
    accuracy: Accuracy | None = None
    material: MaterialSpec = Field(default_factory=MaterialSpec)
    kinematics: Kinematics = Field(default_factory=Kinematics)
    walls_table: Walls = Field(default_factory=Walls, alias="walls")
    load: Load
    stepping: Stepping = Field(default_factory=Stepping)
    output: Output = Field(default_factory=Output)

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any) -> Scene:
        """Validate a scene given as a dict; every problem is reported in one SceneError.

        ``context`` may carry ``base_dir`` (mesh files are found relative to it), ``stem``
        (the default scene name) and ``source`` (the file named in the error). Numpy numbers
        (a Python caller's ``np.arange`` of levels) are taken as the numbers they are.
        """
        context = kwargs.get("context") or {}
        try:
            return super().model_validate(plain(obj), **kwargs)
        except ValidationError as exc:
            raise SceneError(describe(exc, cls), context.get("source")) from None

    @property
    def stages(self) -> list[Stage]:
        return self.load.stage

    def walls(self) -> tuple[str, ...]:
        """The walls this scene has: a subset of ("top", "lateral"), in that order."""
        return tuple(w for w in ("top", "lateral") if getattr(self.walls_table, w) is not False)

    def wall_shapes(self) -> dict[str, tuple[type, dict[str, Any]]]:
        """{label: (wall class, parameters)} of every wall given a [walls.<label>] table: the
        ``shapes=`` of UnitCellModel (a wall not named is the unit cell's plane)."""
        return {w: (t.wall_class, t.parameters.model_dump()) for w in ("top", "lateral")
                if (t := self.walls_table.shape(w)) is not None}

    def wall_friction(self) -> dict[str, Any]:
        """{label: Friction} of every wall whose [walls.<label>] table gives it friction (the
        ``friction=`` of UnitCellModel; a wall not named there is frictionless)."""
        return {w: t.law for w in ("top", "lateral")
                if (t := self.walls_table.shape(w)) is not None and t.law.active}

    def to_dict(self) -> dict[str, Any]:
        """The scene as run, every default filled in (for run.json); loads back unchanged."""
        data = self.model_dump(mode="json", by_alias=True, exclude_none=True)
        for key in MESH_KEYS:
            if key not in MESH_KEYS_USED[self.geometry.kind]:
                del data["mesh"][key]
        if self.geometry.kind != "sphere" and data["mesh"].get("surface_refinement") == 1:
            del data["mesh"]["surface_refinement"]  # as scenes and checkpoints before it
        return data

    @model_validator(mode="after")
    def _across_tables(self, info: ValidationInfo) -> Scene:
        if self.scene.name is None:
            self.scene.name = (info.context or {}).get("stem") or "scene"
        problems = self._element_problems() + accuracy_problems(self)
        self._sphere_defaults()
        problems += (self._idle_mesh_keys() + self._wall_problems() + self._array_problems()
                     + self._stage_problems() + self._frame_problems()
                     + self._friction_fields())
        if problems:
            raise ValueError("\n".join(problems))
        return self

    def _sphere_defaults(self) -> None:
        """The sphere's discretisation where the scene leaves it open (SPHERE_DEFAULTS); an
        `[accuracy]` table has chosen it already."""
        if self.geometry.kind != "sphere" or self.accuracy is not None:
            return
        for table, defaults in SPHERE_DEFAULTS.items():
            for key, value in defaults.items():
                if not _given(getattr(self, table), key):
                    setattr(getattr(self, table), key, value)

    def _element_problems(self) -> list[str]:
        """A 3D cell takes hexahedra (default H8 with its pressure), the 2D kinds do not."""
        solid = self.geometry.kind == "sphere3d"
        if solid and not _given(self.mesh, "element"):
            self.mesh.element = "H8"
            if not _given(self.mesh, "pressure"):
                self.mesh.pressure = DEFAULT_PRESSURE["H8"]
        if solid and not _given(self.mesh, "focus") and self.geometry.array in ("bcc", "fcc"):
            # their contacts start on the patch edges and the body diagonal, where the poles'
            # grading has its largest cells (BCC Sz at level 1: 0.0672 with the poles', 0.1399
            # with the contacts' grading; docs/theory.md section 11)
            self.mesh.focus = "contacts"
        hexa = self.mesh.element in SOLID_ELEMENTS
        if solid and not hexa:
            return [f'[mesh] element: kind = "sphere3d" is meshed with hexahedra; allowed: '
                    f'{", ".join(SOLID_ELEMENTS)} (got {self.mesh.element!r})']
        if solid and hexa:
            return self.mesh.octant_problems()
        if hexa and not solid:
            return [f'[mesh] element: {self.mesh.element!r} is a hexahedron, for kind = '
                    f'"sphere3d" (kind is "{self.geometry.kind}"); allowed: Q4, Q8, Q9, T3, T6']
        return []

    def _idle_mesh_keys(self) -> list[str]:
        """A [mesh] key that the geometry ignores is refused rather than silently unused."""
        uses = MESH_KEYS_USED[self.geometry.kind]
        return [f'[mesh] {k}: has no effect with geometry kind = "{self.geometry.kind}"'
                for k in MESH_KEYS if _given(self.mesh, k) and k not in uses]

    def _wall_problems(self) -> list[str]:
        """Resolve the walls from the load paths (the walls each declares); refuse an explicit
        setting that contradicts them."""
        paths = [s.load_path() for s in self.stages]
        many = len(paths) > 1
        problems = []
        for wall in ("top", "lateral"):
            users = [(n, p) for n, p in enumerate(paths, 1) if wall in p.walls]
            shape = self.walls_table.shape(wall)
            given = True if shape is not None else getattr(self.walls_table, wall)
            if shape is not None and not users:
                kinds = sorted({p.name for p in paths if not p.force_controlled})
                problems.append(f'[walls.{wall}] shape = "{shape.shape}": no stage has a {wall} '
                                f"wall ({', '.join(kinds) or 'unload only'}: {WITHOUT[wall]})")
                given = None
            elif shape is not None:
                problems += self._shape_problems(wall, shape)
                continue
            if given is False and users:
                n, p = users[0]
                verb = "holds" if p.holds(wall) else "drives"
                problems.append(f"[walls] {wall} = false: {p.name} {verb} the {wall} wall"
                                + (f" (load.stage {n})" if many else ""))
            elif given is True and not users:
                kinds = sorted({p.name for p in paths if not p.force_controlled})
                problems.append(f"[walls] {wall} = true: " + (
                    f"a {kinds[0]} path has no {wall} wall ({WITHOUT[wall]})" if len(kinds) == 1
                    else f"no stage has a {wall} wall ({', '.join(kinds) or 'unload only'})"))
            setattr(self.walls_table, wall, bool(users))
        return problems

    def _friction_fields(self) -> list[str]:
        """The friction's VTK fields: added to the default fields when a wall has friction,
        refused when asked for without one."""
        if self.wall_friction():
            if not _given(self.output, "fields"):
                self.output.fields = [*self.output.fields, *FRICTION_FIELDS]
            return []
        return [f"[output] fields: {f!r} is a field of walls with friction; no wall of this "
                'scene has one ([walls.<label>] friction = "sticking" or {coulomb = mu})'
                for f in self.output.fields if f in FRICTION_FIELDS]

    def _shape_problems(self, wall: str, shape) -> list[str]:
        """A shape placed where the unit cell's wall would be, in the scene's section: refused
        by name where it does not exist (a sphere in plane strain, or as the lateral wall)."""
        solid = self.geometry.kind == "sphere3d"
        try:
            placed = shape.placed(wall, self.geometry.radius, solid)
            placed.check_section(self.geometry.section)
        except (TypeError, ValueError) as exc:
            return [f'[walls.{wall}] shape = "{shape.shape}": {exc}']
        if solid and self.geometry.array in ("bcc", "fcc") and shape.law.active:
            return [f'[walls.{wall}] friction: array = "{self.geometry.array}": '
                    f"{LATTICE_FRICTION}"]
        try:
            shape.with_friction(placed)
        except ValueError as exc:
            return [f"[walls.{wall}] friction: {exc}"]
        return []

    def _array_problems(self) -> list[str]:
        """A BCC or FCC cell runs the paths that drive both strains: a free strain (uniaxial,
        radial, unloading) is not determined by its frictionless contacts (docs/theory.md
        section 11)."""
        if self.geometry.array not in ("bcc", "fcc"):
            return []
        free = [f'[load.stage {n}] kind: array = "{self.geometry.array}" runs the paths that '
                f"drive both strains (isostatic, closed_die, proportional); {s.kind} leaves a "
                "strain free, and every nearest contact of the array pushes along that strain "
                "too, so with frictionless planes the free strain is not determined "
                "(docs/theory.md section 11, \"BCC and FCC\")"
                for n, s in enumerate(self.stages, 1)
                if set(s.load_path().walls) != {"top", "lateral"}]
        # the approach 1 - H/R0 is a wall's; the array's contact planes sit at L0 e^E, L0 != R0
        delta = [f'[load.stage {n}] to_delta_R0: array = "{self.geometry.array}" has no top '
                 "wall whose approach is 1 - H/R0 (its contact planes move with the cell, "
                 "docs/theory.md section 11); allowed: to_Ez, to_density, to_Sz_sy"
                 for n, s in enumerate(self.stages, 1) if s.to_delta_R0 is not None]
        return free + delta

    def _stage_problems(self) -> list[str]:
        """Order of stages and reachability of their targets, before any work (the exact
        particle's volume; the model's is checked again once it is built)."""
        initial = 1.0 if self.geometry.kind == "rectangle" else None  # it fills its cell
        if self.geometry.array in ("bcc", "fcc"):
            initial = initial_density(self.geometry.array)
        kinematic, walled = self._walled_density()
        if not kinematic and (self.geometry.kind in ("sphere", "cylinder") or _nan(walled)):
            initial = walled  # the exact particle's (or nan: not reported)
        return target_problems(self.stages, self.geometry.section, initial,
                               self.perfectly_plastic, kinematic)

    def _walled_density(self) -> tuple[bool, float | None]:
        """(whether the density is eq. 1's function of the strains: plane walls only; the
        exact particle's density in the undeformed cell between its walls, nan where they do
        not close it, measures_2d.bounded_volume; None: the plane's)."""
        R0, section = self.geometry.radius, self.geometry.section
        walls = {}
        for label in ("top", "lateral"):
            shape = self.walls_table.shape(label)
            if shape is None:
                continue
            try:
                walls[label] = shape.placed(label, R0)
            except (TypeError, ValueError):  # refused by _shape_problems, by name
                return True, None
        if all(w.cell_gap(R0, section) == 0.0 for w in walls.values()):
            return True, None
        cell = bounded_volume(R0, R0, section, walls.get("top"), walls.get("lateral"))
        return False, (math.nan if cell is None else particle_volume(R0, section) / cell)

    def _frame_problems(self, initial: float | None = None) -> list[str]:
        """Frames at densities the cell starts above (or at which its pores are closed)."""
        if initial is None:
            initial = 1.0 if self.geometry.kind == "rectangle" else density_at(
                0.0, 0.0, self.geometry.section)
            if self.geometry.array in ("bcc", "fcc"):
                initial = initial_density(self.geometry.array)
            kinematic, walled = self._walled_density()
            if not kinematic and (self.geometry.kind in ("sphere", "cylinder") or _nan(walled)):
                initial = walled
        if self.output.vtk_at_density and math.isnan(initial):
            return ["[output] vtk_at_density: the density is not reported for this cell: its "
                    "top wall is narrower than the cell (or a shape that does not give its "
                    "cap), so the walls do not close it; use vtk_at_Ez"]
        return [f"[output] vtk_at_density (item {i}): must exceed the initial density "
                f"{initial:.4g} and be below {FULL_DENSITY:g} (got {d!r})"
                for i, d in enumerate(self.output.vtk_at_density, 1)
                if not initial < d < FULL_DENSITY]

    @property
    def perfectly_plastic(self) -> bool:
        """A perfectly plastic material (J2 without hardening): the limit-analysis bounds hold."""
        return self.material.perfectly_plastic


def keys_by_table() -> dict[str, list[str]]:
    """Every key a scene may hold, by TOML table path ("" the root): the tables' own fields
    and, for [material], [[load.stage]] and [walls.top] / [walls.lateral], the keys the
    installed classes declare."""
    out: dict[str, list[str]] = {}

    def walk(path: str, model: type[BaseModel]) -> None:
        out[path] = [f.alias or n for n, f in model.model_fields.items()]
        for n, f in model.model_fields.items():
            inner = _nested(f.annotation)
            if inner is not None:
                walk(f"{path}.{f.alias or n}".lstrip("."), inner)

    walk("", Scene)
    for table, registry in (("material", MATERIALS), ("load.stage", LOADPATHS),
                            ("walls.top", WALLS), ("walls.lateral", WALLS)):
        out[table] += [k for k in owners(registry, "") if k not in out[table]]
    return out
