"""The sphere octant with a fine surface layer (powdercompact.mesh.octant_layer): conforming
1-to-2 sheets, the surface of the finer level over the coarse level's interior, node sets,
meshio round trip, and the scene's [mesh] surface_refinement for kind = "sphere3d"."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from powdercompact.elements import get_family
from powdercompact.mesh import SphereOctant, SurfaceLayerOctant, read_mesh, write_mesh
from powdercompact.mesh.solid import boundary_faces
from powdercompact.runner import run_scene
from powdercompact.runner.build import build_mesh
from powdercompact.scene import Scene, SceneError

CASES = [("H8", 0, 2), ("H8", 0, 4), ("H8", 1, 2), ("H27", 0, 2)]


@pytest.mark.parametrize(("element", "level", "refinement"), CASES)
def test_refined_octant_is_conforming_with_its_sets(element, level, refinement):
    """det J > 0 at every point of the full Gauss rule and of a 4^3 rule; no hanging node: every
    boundary face lies on a symmetry plane or on the sphere (a face of a non-conforming
    junction would be a boundary face inside the body), and those are the face sets;
    the sets are SphereOctant's: x, y, z = 0 exactly, |X| = R0 (1e-12), one node per pole."""
    R0 = 2.0
    mesh = SurfaceLayerOctant(R0, level, element, grading=4.0, surface_refinement=refinement)
    assert mesh.jacobians().min() > 0.0
    assert mesh.jacobians(get_family(element).quadrature(4)[0]).min() > 0.0
    X = mesh.nodes
    for k, a in enumerate("xyz"):
        np.testing.assert_array_equal(mesh.node_sets[f"{a}0"], np.flatnonzero(X[:, k] == 0.0))
        np.testing.assert_allclose(X[mesh.node_sets[f"pole_{a}"]], [R0 * np.eye(3)[k]],
                                   atol=1e-14)
    rho = np.linalg.norm(X, axis=1)
    np.testing.assert_array_equal(mesh.node_sets["surface"],
                                  np.flatnonzero(np.abs(rho - R0) <= 1e-12 * R0))
    faces = boundary_faces(mesh.cells, element)
    assert sum(len(mesh.face_sets[k]) for k in ("x0", "y0", "z0", "surface")) == len(faces)
    n_fine = 2 ** (level + 1) * refinement
    assert len(mesh.face_sets["surface"]) == 3 * n_fine**2


@pytest.mark.parametrize(("element", "level", "refinement"), [("H8", 0, 4), ("H8", 1, 2),
                                                             ("H27", 0, 2)])
def test_surface_is_the_finer_levels_and_the_core_the_coarse_ones(element, level, refinement):
    """The surface nodes are those of the unrefined octant at level + log2(refinement) (the
    same side grading of finer uniform parameters; 1e-12), and the nodes inside the core (|X|
    below 0.3 R0: the core's corners are 0.5 R0 on the axes, 0.55 R0 on the face diagonals,
    0.61 R0 on the body diagonal) are those of the level itself: the interior is not refined."""
    k = int(np.log2(refinement))
    mesh = SurfaceLayerOctant(1.0, level, element, grading=4.0, surface_refinement=refinement)
    fine, coarse = SphereOctant(1.0, level + k, element, 4.0), SphereOctant(1.0, level, element,
                                                                             4.0)
    mine = mesh.nodes[mesh.node_sets["surface"]]
    theirs = fine.nodes[fine.node_sets["surface"]]
    assert len(mine) == len(theirs)
    assert cKDTree(theirs).query(mine)[0].max() < 1e-12

    def core(m):
        return m.nodes[np.linalg.norm(m.nodes, axis=1) < 0.3]

    assert len(core(mesh)) == len(core(coarse))
    assert cKDTree(core(coarse)).query(core(mesh))[0].max() < 1e-12
    assert mesh.n_cells < fine.n_cells


def test_refined_octant_volume_converges_with_the_surface():
    """H8 at level 0 with refinement 2, 4, 8: the volume error (the faceted surface) falls as
    the surface spacing squared; measured 2.40e-2, 6.20e-3, 1.56e-3 (orders 1.95, 1.99; the
    unrefined level 0 is 7.8e-2); asserted within 0.25 of 2."""
    errors = [abs(SurfaceLayerOctant(1.0, 0, "H8", 4.0, surface_refinement=r).volume()
                  / (np.pi / 6) - 1) for r in (2, 4, 8)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - 2.0) <= 0.25), (errors, rates)


@pytest.mark.parametrize("element", ["H8", "H27"])
def test_refined_octant_meshio_round_trip(tmp_path, element):
    """write_mesh then read_mesh (.vtu) gives back the nodes bit for bit, the cells and the
    node sets."""
    mesh = SurfaceLayerOctant(1.0, 0, element, surface_refinement=2)
    write_mesh(mesh, tmp_path / "octant.vtu")
    back = read_mesh(tmp_path / "octant.vtu")
    np.testing.assert_array_equal(back.nodes, mesh.nodes)
    np.testing.assert_array_equal(back.cells, mesh.cells)
    for k, v in mesh.node_sets.items():
        np.testing.assert_array_equal(back.node_sets[k], v)


def test_refined_octant_bad_arguments():
    with pytest.raises(ValueError, match=r"one of \(1, 2, 4, 8\) for the octant, got 3"):
        SurfaceLayerOctant(1.0, 0, surface_refinement=3)
    with pytest.raises(ValueError, match="surface_rows must be an integer >= 1"):
        SurfaceLayerOctant(1.0, 0, surface_refinement=2, surface_rows=0)
    one = SurfaceLayerOctant(1.0, 1, surface_refinement=1)
    np.testing.assert_array_equal(one.nodes, SphereOctant(1.0, 1).nodes)


def _scene(mesh):
    return Scene.model_validate({"geometry": {"kind": "sphere3d"}, "mesh": mesh,
                                 "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]}})


def test_scene_surface_refinement_of_the_octant():
    """[mesh] surface_refinement builds the refined octant for kind = "sphere3d" and is kept
    in the scene as run; 16 (allowed for the quarter disk) is refused for the octant with the
    allowed values."""
    scene = _scene({"level": 0, "surface_refinement": 2})
    mesh = build_mesh(scene)
    assert isinstance(mesh, SurfaceLayerOctant) and mesh.surface_refinement == 2
    assert scene.to_dict()["mesh"]["surface_refinement"] == 2
    assert type(build_mesh(_scene({"level": 0}))) is SphereOctant
    with pytest.raises(SceneError, match=r'surface_refinement: 16 is not a surface refinement '
                                         r'of kind = "sphere3d"; allowed: 1, 2, 4, 8'):
        _scene({"level": 0, "surface_refinement": 16})


def _uniaxial(mesh):
    scene = Scene.model_validate({
        "geometry": {"kind": "sphere3d"}, "mesh": mesh,
        "material": {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0},
        "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.01}]}})
    run = run_scene(scene)
    assert run.status == "completed"
    return {k: run.columns[k][-1] for k in ("a_R0", "Sz_sy")}


def test_the_surface_layer_brings_the_contact_to_the_finer_levels():
    """Uniaxial to Ez = -0.01 (J2, E/sigma_y = 1000): level 0 x 2 has level 1's surface nodes
    over level 0's interior, and its contact follows the surface. Measured (2026-12-17): a/R0
    0.1363 (level 0 x 2), 0.1360 (level 1), 0.1566 (level 0); Sz/sigma_y 0.0645, 0.0636,
    0.0453. Asserted: level 0 x 2 within 1 % (a) and 3 % (Sz) of level 1, level 0 more than
    10 % from it in both."""
    fine, refined, coarse = (_uniaxial(m) for m in ({"level": 1},
                                                   {"level": 0, "surface_refinement": 2},
                                                   {"level": 0}))
    for key, tol in (("a_R0", 0.01), ("Sz_sy", 0.03)):
        assert abs(refined[key] / fine[key] - 1.0) <= tol, (key, refined, fine)
        assert abs(coarse[key] / fine[key] - 1.0) > 0.10, (key, coarse, fine)
