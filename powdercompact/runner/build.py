"""Build a scene's parts: its mesh, material and UnitCellModel, load stages, solver options."""

from __future__ import annotations

import math

import numpy as np

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.cells.model_3d import CubicCellModel, LatticeCellModel
from powdercompact.errors import PowderCompactError
from powdercompact.loadpaths.stops import StopRule, stop_rule
from powdercompact.mesh import MeshError, MeshFile, QuarterDisk, Rectangle, SphereOctant, read_mesh
from powdercompact.mesh.octant_layer import SurfaceLayerOctant
from powdercompact.mesh.surface_layer import SurfaceLayerDisk
from powdercompact.solver.newton import NewtonOptions
from powdercompact.solver.stepping import StepOptions

SURFACE_SETS = ("axis", "symmetry", "surface")


class ModelBuildError(PowderCompactError, ValueError):
    """A scene that validates but cannot be made into a model (a mesh file that does not fit)."""


# -- model -------------------------------------------------------------------------------------

def build_mesh(scene):
    """The mesh the scene describes, with ordered node sets "axis", "symmetry", "surface"."""

    g, m = scene.geometry, scene.mesh
    if g.kind in ("sphere", "cylinder"):
        if m.surface_refinement > 1:
            return SurfaceLayerDisk(g.radius, m.level, m.element, m.grading,
                                    surface_refinement=m.surface_refinement)
        return QuarterDisk(g.radius, m.level, m.element, m.grading)
    if g.kind == "sphere3d":
        if m.surface_refinement > 1:
            return SurfaceLayerOctant(g.radius, m.level, m.element, m.grading, focus=m.focus,
                                      surface_refinement=m.surface_refinement)
        return SphereOctant(g.radius, m.level, m.element, m.grading, focus=m.focus)
    if g.kind == "rectangle":
        return _rectangle_mesh(g, m)
    return _file_mesh(g.file, m.element)


def _with_surface(nodes, cells, element, node_sets, surface, source):
    """A MeshFile renumbered so that the surface nodes come last, in the order given.

    The model reads the surface as a sorted node set and takes its order as the order along the
    surface (from the equator to the pole), as the built-in quarter disk numbers it.
    """

    surface = np.asarray(surface, dtype=np.int64)
    rest = np.setdiff1d(np.arange(len(nodes)), surface)
    order = np.concatenate([rest, surface])
    new = np.empty_like(order)
    new[order] = np.arange(len(order))
    sets = {k: new[np.asarray(v, dtype=np.int64)] for k, v in node_sets.items()}
    sets["surface"] = new[surface]
    return MeshFile(np.asarray(nodes)[order], new[np.asarray(cells, dtype=np.int64)], element,
                    sets, source=source)


def _rectangle_mesh(g, m):
    """A rectangle [0, width] x [0, height]: axis = left, symmetry = bottom, and the surface
    the walls act on = the right side (bottom to top) then the top (right to left)."""

    if not (math.isclose(g.width, g.radius, rel_tol=1e-12)
            and math.isclose(g.height, g.radius, rel_tol=1e-12)):
        raise ModelBuildError(
            f"[geometry] rectangle {g.width:g} x {g.height:g}: the walls start at R0 = "
            f"{g.radius:g} and the load paths scale R0, so width and height must both equal "
            "radius for now")
    rect = Rectangle(g.width, g.height, m.nx, m.ny, m.element)
    X, sets = rect.nodes, rect.node_sets
    right = sets["right"][np.argsort(X[sets["right"], 1], kind="stable")]
    top = sets["top"][np.argsort(-X[sets["top"], 0], kind="stable")]
    surface = np.concatenate([right, top[~np.isin(top, right)]])
    node_sets = dict(sets, axis=sets["left"], symmetry=sets["bottom"])
    return _with_surface(X, rect.cells, rect.element, node_sets, surface, source="rectangle")


def _file_mesh(path, element):
    """A mesh file of the [mesh] element family with node sets axis, symmetry and surface."""

    try:
        mesh = read_mesh(path, element=element)
    except MeshError as exc:
        raise ModelBuildError(f"[geometry] file: {exc}") from None
    missing = [s for s in SURFACE_SETS if s not in mesh.node_sets]
    if missing:
        raise ModelBuildError(f"[geometry] file: {path} lacks the node sets {', '.join(missing)} "
                              f"(has: {', '.join(sorted(mesh.node_sets)) or 'none'}); "
                              "a unit-cell mesh needs axis (r = 0), symmetry (z = 0), surface")
    surf = mesh.node_sets["surface"]
    x = mesh.nodes[surf]
    angle = np.arctan2(x[:, 1], x[:, 0])  # equator (0) to pole (pi/2)
    try:
        return _with_surface(mesh.nodes, mesh.cells, mesh.element,
                             {k: v for k, v in mesh.node_sets.items() if k != "surface"},
                             surf[np.argsort(angle, kind="stable")], source=str(path))
    except MeshError as exc:
        raise ModelBuildError(f"[geometry] file: {exc}") from None


def build_material(scene):
    """The registered material of [material], built from the parameters it declares."""
    spec = scene.material
    try:
        return spec.build()
    except (TypeError, ValueError) as exc:
        raise ModelBuildError(f"[material] model {spec.model!r}: {exc}") from None


def build_model(scene):
    """The UnitCellModel of a scene: mesh, material, section, strain, pressure, walls and the
    shape of each wall given a [walls.<label>] table (the registered class and its keys); a
    sphere3d scene the CubicCellModel (simple cubic: plane walls) or the LatticeCellModel
    (bcc, fcc: lattice contact planes) of its array."""

    if scene.geometry.kind == "sphere3d":
        cls = CubicCellModel if scene.geometry.array == "simple_cubic" else LatticeCellModel
        return cls(build_mesh(scene), build_material(scene), R0=scene.geometry.radius,
                   strain=scene.kinematics.strain, pressure=scene.mesh.pressure,
                   walls=scene.walls(), array=scene.geometry.array,
                   friction=scene.wall_friction())
    return UnitCellModel(build_mesh(scene), build_material(scene), R0=scene.geometry.radius,
                         section=scene.geometry.section, strain=scene.kinematics.strain,
                         pressure=scene.mesh.pressure, walls=scene.walls(),
                         shapes=scene.wall_shapes(), friction=scene.wall_friction())


def build_stage(stage):
    """(LoadPath, StopRule) of one [[load.stage]]: the registered path of its kind, built from
    the keys it declares; a stage without a stop key gets an empty stop rule."""
    stop = stage.stop
    return stage.load_path(), (stop_rule(**{stop[0]: stop[1]}) if stop else StopRule())


def build_stages(scene):
    """[(LoadPath, StopRule)] for every stage of the scene, in order."""
    return [build_stage(s) for s in scene.stages]


def solver_options(scene, model):
    """(NewtonOptions, StepOptions) from [stepping]; the floors scale with E R0^2 and R0."""

    st = scene.stepping
    newton = NewtonOptions(tol=st.tolerance, max_iterations=st.max_iterations,
                           force_floor=model.force_floor, length_floor=model.length_floor)
    stepping = StepOptions(initial=st.initial_increment, max=st.max_increment,
                           min=st.min_increment, growth=st.growth, cutback=st.cutback,
                           max_cutbacks=st.max_cutbacks, contact_events=st.contact_events)
    return newton, stepping
