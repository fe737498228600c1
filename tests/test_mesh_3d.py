"""The hexahedral meshes: SolidMesh checks, Box, the graded sphere octant, the shell octant and
their meshio round trip (powdercompact.mesh.solid, box, octant, meshio_io)."""

from __future__ import annotations

import numpy as np
import pytest

from powdercompact.elements import get_family
from powdercompact.mesh import Box, MeshError, ShellOctant, SphereOctant, read_mesh, write_mesh
from powdercompact.mesh.solid import SolidMeshFile

ELEMENTS = ["H8", "H27"]


@pytest.mark.parametrize("element", ELEMENTS)
@pytest.mark.parametrize("level", [0, 1])
def test_octant_sets_and_positive_jacobians(element, level):
    """Sphere octant: det J > 0 at every point of the full Gauss rule (and of a 4^3 rule);
    the symmetry-plane sets hold exactly the nodes with x, y or z = 0, the surface set the nodes
    with |X| = R0 (1e-12), one node at each pole; 4 n^3 cells, n = 2^(L+1)."""
    R0 = 2.0
    mesh = SphereOctant(R0, level, element)
    n = 2 ** (level + 1)
    assert mesh.n_cells == 4 * n**3
    assert mesh.jacobians().min() > 0.0
    assert mesh.jacobians(get_family(element).quadrature(4)[0]).min() > 0.0
    X = mesh.nodes
    assert X.min() >= 0.0 and np.linalg.norm(X, axis=1).max() <= R0 * (1 + 1e-12)
    for k, a in enumerate("xyz"):
        np.testing.assert_array_equal(mesh.node_sets[f"{a}0"], np.flatnonzero(X[:, k] == 0.0))
        pole = mesh.nodes[mesh.node_sets[f"pole_{a}"]]
        np.testing.assert_allclose(pole, [R0 * np.eye(3)[k]], atol=1e-14)
    rho = np.linalg.norm(X, axis=1)
    np.testing.assert_array_equal(mesh.node_sets["surface"],
                                  np.flatnonzero(np.abs(rho - R0) <= 1e-12 * R0))
    per_face = get_family(element).face.n_nodes
    for name in ("x0", "y0", "z0", "surface"):
        faces = mesh.face_sets[name]
        assert faces.shape == (3 * n**2, per_face)
        assert np.isin(faces, mesh.node_sets[name]).all()


def test_octant_grading_refines_towards_poles_and_surface():
    """Level 2 (n = 8), grading G = 3, radial grading 1.5: along the surface arc in the plane
    y = 0 from the z pole to 45 degrees the cell arcs grow geometrically, last over first exactly
    G^((n-1)/n) = 3^(7/8) (the equiangular patch map is linear in angle there; 1e-10), the same
    from the x pole; along the x axis the patch cells shrink from the core to the surface by
    1.5^(7/8)."""
    mesh = SphereOctant(1.0, 2, "H8", grading=3.0, radial_grading=1.5)
    X = mesh.nodes
    arc_nodes = np.intersect1d(mesh.node_sets["surface"], mesh.node_sets["y0"])
    phi = np.sort(np.arctan2(X[arc_nodes, 0], X[arc_nodes, 2]))  # 0 at the z pole
    arcs = np.diff(phi)
    assert len(arcs) == 16
    assert arcs[7] / arcs[0] == pytest.approx(3.0 ** (7 / 8), rel=1e-10)
    assert arcs[8] / arcs[15] == pytest.approx(3.0 ** (7 / 8), rel=1e-10)
    axis = np.intersect1d(mesh.node_sets["y0"], mesh.node_sets["z0"])
    x = np.sort(X[axis, 0])
    radial = np.diff(x[x >= 0.5 - 1e-12])  # the patch, from the core corner to the x pole
    assert len(radial) == 8
    assert radial[0] / radial[-1] == pytest.approx(1.5 ** (7 / 8), rel=1e-10)


@pytest.mark.parametrize(("element", "order"), [("H8", 2.0), ("H27", 4.0)])
def test_octant_volume_converges(element, order):
    """The meshed volume approaches pi R0^3 / 6 as h^2 (H8: straight-sided cells cut the
    sphere) and h^4 (H27: quadratic surface); measured levels 0, 1, 2: H8 7.8e-2, 2.1e-2,
    5.5e-3 (orders 1.9, 1.97), H27 1.6e-3, 1.0e-4, 6.5e-6 (3.9, 4.0); asserted within 0.25."""
    errors = [abs(SphereOctant(1.0, L, element).volume() / (np.pi / 6) - 1) for L in (0, 1, 2)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - order) <= 0.25), (errors, rates)


@pytest.mark.parametrize("element", ELEMENTS)
def test_shell_octant_sets(element):
    """Shell octant a = 1, b = 2: inner and outer sets on their spheres, 3 n^2 m cells, the
    face sets "inner"/"outer" with outward normals pointing to / away from the centre."""
    mesh = ShellOctant(1.0, 2.0, 2, 3, element)
    assert mesh.n_cells == 3 * 4 * 3 and mesh.jacobians().min() > 0
    rho = np.linalg.norm(mesh.nodes, axis=1)
    np.testing.assert_allclose(rho[mesh.node_sets["inner"]], 1.0, atol=1e-14)
    np.testing.assert_allclose(rho[mesh.node_sets["outer"]], 2.0, atol=1e-14)
    face = get_family(element).face
    for name, sign in (("inner", -1.0), ("outer", 1.0)):
        Xf = mesh.nodes[mesh.face_sets[name]]
        t = np.einsum("gaj,nai->ngij", face.dshape(np.zeros((1, 2))), Xf)[:, 0]
        normal = np.cross(t[..., 0], t[..., 1])
        centre = Xf[:, :4].mean(axis=1)
        assert np.all(sign * np.sum(normal * centre, axis=1) > 0)


@pytest.mark.parametrize("element", ELEMENTS)
@pytest.mark.parametrize("ext", [".vtu", ".vtk", ".msh", ".inp"])
def test_meshio_round_trip(tmp_path, element, ext):
    """write_mesh then read_mesh gives back the nodes (bit for bit), cells, node sets and the
    face sets rebuilt from them; Abaqus .inp has no 27-node hexahedron in meshio (refused)."""
    mesh = SphereOctant(1.0, 0, element)
    path = tmp_path / f"octant{ext}"
    if ext == ".inp" and element == "H27":
        with pytest.raises(KeyError):
            write_mesh(mesh, path)
        assert not path.exists()
        return
    write_mesh(mesh, path)
    back = read_mesh(path)
    assert isinstance(back, SolidMeshFile) and back.element == element
    np.testing.assert_array_equal(back.nodes, mesh.nodes)
    np.testing.assert_array_equal(back.cells, mesh.cells)
    assert back.node_sets.keys() == mesh.node_sets.keys()
    for k, v in mesh.node_sets.items():
        np.testing.assert_array_equal(back.node_sets[k], v)
    for k, v in mesh.face_sets.items():
        np.testing.assert_array_equal(back.face_sets[k], v)
    with pytest.raises(MeshError, match="not Q4"):
        read_mesh(path, element="Q4")


def test_box_and_errors():
    """Box volume is exact (1e-14) even distorted (flat faces, interior nodes moved); an
    inverted cell, a bad family and a bad face set are refused with the offending item named."""
    for element in ELEMENTS:
        mesh = Box((1.0, 2.0, 3.0), (2, 3, 2), element, distortion=0.3, seed=2)
        assert mesh.volume() == pytest.approx(6.0, rel=1e-14)
        assert {k: len(v) for k, v in mesh.face_sets.items()} == {
            "x0": 6, "x1": 6, "y0": 4, "y1": 4, "z0": 6, "z1": 6}
    mesh = Box(element="H8")
    cells = mesh.cells.copy()
    cells[3] = cells[3][[4, 5, 6, 7, 0, 1, 2, 3]]  # upside down: det J < 0
    with pytest.raises(MeshError, match="cell 3 has det J"):
        SolidMeshFile(mesh.nodes, cells, "H8")
    with pytest.raises(MeshError, match="unknown hexahedral family 'H20'"):
        SolidMeshFile(mesh.nodes, mesh.cells, "H20")
    with pytest.raises(MeshError, match=r"\(n_cells, 27\)"):
        SolidMeshFile(mesh.nodes, mesh.cells, "H27")
