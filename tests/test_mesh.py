"""Meshes: geometry (areas, circles, grading), sets, orientation, checks and meshio round trips."""

import meshio
import numpy as np
import pytest
from scipy.spatial import cKDTree

from powdercompact.mesh import (
    Mesh,
    MeshError,
    QuarterAnnulus,
    QuarterDisk,
    Rectangle,
    read_mesh,
    write_mesh,
)

FAMILIES = ["Q4", "Q8", "Q9", "T3", "T6"]


def observed_order(h, err):
    """Slope of the least-squares line through (log h, log err)."""
    return np.polyfit(np.log(h), np.log(err), 1)[0]


def test_quarter_disk_area_converges_at_second_order():
    # straight-sided cells inscribe the arc: error = sum R0^2 (dtheta - sin dtheta)/2 ~ n^-2
    meshes = [QuarterDisk(level=L) for L in range(5)]
    err = [np.pi / 4 - m.area() for m in meshes]
    assert all(e > 0 for e in err)  # inscribed polygon: always less than the disk
    assert abs(observed_order([1.0 / m.n for m in meshes], err) - 2.0) < 0.3


def test_quarter_annulus_area_converges_at_second_order():
    a, b = 1.0, 2.0
    meshes = [QuarterAnnulus(a, b, 2 * 2**L, 4 * 2**L, radial_ratio=2.0) for L in range(5)]
    err = [np.pi * (b**2 - a**2) / 4 - m.area() for m in meshes]
    assert abs(observed_order([1.0 / m.n_theta for m in meshes], err) - 2.0) < 0.3


@pytest.mark.parametrize("element", FAMILIES)
@pytest.mark.parametrize("R0", [1.0, 2.5])
def test_surface_nodes_lie_on_the_circle(element, R0):
    for level in range(4):
        m = QuarterDisk(R0=R0, level=level, element=element)
        r2 = np.sum(m.nodes[m.node_sets["surface"]] ** 2, axis=1)
        assert np.max(np.abs(r2 / R0**2 - 1.0)) < 1e-14
        s = 2 if element in ("Q8", "Q9", "T6") else 1
        assert len(m.node_sets["surface"]) == 2 * s * m.n + 1


@pytest.mark.parametrize("element", FAMILIES)
def test_annulus_circles_and_sets(element):
    a, b = 0.5, 1.5
    m = QuarterAnnulus(a, b, 3, 5, element, radial_ratio=0.5)
    for name, radius in (("inner", a), ("outer", b)):
        r = np.linalg.norm(m.nodes[m.node_sets[name]], axis=1)
        assert np.max(np.abs(r / radius - 1.0)) < 1e-14
    assert np.all(m.nodes[m.node_sets["axis"], 0] == 0.0)
    assert np.all(m.nodes[m.node_sets["symmetry"], 1] == 0.0)
    r = np.linalg.norm(m.nodes, axis=1)
    assert r.min() > a * (1 - 1e-14) and r.max() < b * (1 + 1e-14)


@pytest.mark.parametrize("element", FAMILIES)
def test_quarter_disk_node_sets(element):
    m = QuarterDisk(R0=2.0, level=2, element=element)
    X, sets = m.nodes, m.node_sets
    np.testing.assert_array_equal(sets["axis"], np.flatnonzero(X[:, 0] == 0.0))
    np.testing.assert_array_equal(sets["symmetry"], np.flatnonzero(X[:, 1] == 0.0))
    np.testing.assert_array_equal(X[sets["pole"]], [[0.0, 2.0]])
    np.testing.assert_array_equal(X[sets["equator"]], [[2.0, 0.0]])
    angle = np.arctan2(X[sets["surface"], 1], X[sets["surface"], 0])
    assert np.all(np.diff(angle) > 0)  # sorted ids run from the equator to the pole
    assert sets["surface"][0] == sets["equator"][0] and sets["surface"][-1] == sets["pole"][0]


def all_meshes():
    for element in FAMILIES:
        for level in range(4):
            yield QuarterDisk(level=level, element=element)
        yield Rectangle(2.0, 1.0, 6, 4, element, distortion=0.3, seed=3, x_grading=3.0)
        yield QuarterAnnulus(1.0, 3.0, 4, 6, element, radial_ratio=3.0)


def test_every_cell_counter_clockwise_and_no_duplicate_nodes():
    for m in all_meshes():
        assert np.all(m.corner_cross() > 0), m
        assert np.all(m.cell_areas() > 0), m
        assert len(cKDTree(m.nodes).query_pairs(1e-12)) == 0, m


def test_edge_sets_chain_counter_clockwise():
    # consecutive edges share a node; the outward normal (t_y, -t_x) leaves the region
    for m in all_meshes():
        for name, e in m.edge_sets.items():
            np.testing.assert_array_equal(e[1:, 0], e[:-1, 1], err_msg=f"{m} {name}")
        if isinstance(m, QuarterDisk):
            e = m.edge_sets["surface"]
            t = m.nodes[e[:, 1]] - m.nodes[e[:, 0]]
            mid = 0.5 * (m.nodes[e[:, 1]] + m.nodes[e[:, 0]])
            assert np.all(t[:, 1] * mid[:, 0] - t[:, 0] * mid[:, 1] > 0)
            assert e[0, 0] == m.node_sets["equator"][0] and e[-1, 1] == m.node_sets["pole"][0]


@pytest.mark.parametrize("element", ["Q4", "Q8"])
@pytest.mark.parametrize("level", [1, 3])
def test_arc_grading_factor(element, level):
    # geometric cells along the arc: (cell at 45 deg)/(cell at pole) = G^((n-1)/n) exactly
    G = 3.0
    m = QuarterDisk(level=level, element=element, grading=G)
    e = m.edge_sets["surface"]
    theta = np.arctan2(m.nodes[:, 1], m.nodes[:, 0])
    dtheta = theta[e[:, 1]] - theta[e[:, 0]]
    at_45 = np.flatnonzero(np.isclose(theta[e[:, 1]], np.pi / 4))[0]
    assert dtheta[-1] == pytest.approx(dtheta.min())
    assert dtheta[at_45] / dtheta[-1] == pytest.approx(G ** ((m.n - 1) / m.n), rel=1e-12)
    # first cell at the pole as documented: (pi/4)(G^(1/n) - 1)/(G - 1) of arc
    assert dtheta[-1] == pytest.approx(np.pi / 4 * (G ** (1 / m.n) - 1) / (G - 1), rel=1e-12)


def test_refinement_is_nested():
    coarse, fine = QuarterDisk(level=1), QuarterDisk(level=2)
    dist, _ = cKDTree(fine.nodes).query(coarse.nodes)
    assert dist.max() < 1e-14


def test_cell_counts_per_level():
    assert [QuarterDisk(level=L).n_cells for L in range(4)] == [12, 48, 192, 768]


@pytest.mark.parametrize("element", FAMILIES)
def test_rectangle_distorted_tiles_the_region(element):
    m = Rectangle(2.0, 1.5, 5, 4, element, origin=(1.0, -1.0), distortion=0.3, seed=7)
    assert m.area() == pytest.approx(3.0, rel=1e-13)  # straight sides tile the rectangle
    X = m.nodes
    for name, axis, value in (("left", 0, 1.0), ("right", 0, 3.0), ("bottom", 1, -1.0),
                              ("top", 1, 0.5)):
        np.testing.assert_array_equal(X[m.node_sets[name], axis], value)
    if element in ("Q8", "Q9"):  # midside nodes at the midpoints of the moved corners
        for a, b, mid in ((0, 1, 4), (1, 2, 5), (2, 3, 6), (3, 0, 7)):
            c = m.cells
            np.testing.assert_allclose(X[c[:, mid]], 0.5 * (X[c[:, a]] + X[c[:, b]]), atol=1e-15)


def test_rectangle_x_grading():
    m = Rectangle(1.0, 1.0, 6, 2, x_grading=4.0)
    x = np.unique(m.nodes[:, 0])
    assert (x[-1] - x[-2]) / (x[1] - x[0]) == pytest.approx(4.0, rel=1e-12)


def test_check_names_an_inverted_cell():
    m = QuarterDisk(level=1)
    m.cells[7] = m.cells[7, ::-1]
    with pytest.raises(MeshError, match=r"cell 7 is inverted"):
        m.check()


class _Arrays(Mesh):
    """A mesh from literal arrays, as a user subclass would make one."""

    def __init__(self, nodes, cells, element="Q4", node_sets=None):
        self._arrays = (np.asarray(nodes, float), np.asarray(cells), node_sets or {}, {})
        super().__init__(element)

    def _build(self):
        return self._arrays


SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


def test_check_names_a_degenerate_cell():
    nodes = SQUARE + [[2, 0], [2, 0]]  # cell 1 collapses onto the segment (1, 0)-(2, 0)
    with pytest.raises(MeshError, match=r"cell 1 is degenerate"):
        _Arrays(nodes, [[0, 1, 2, 3], [1, 4, 5, 1]])


def test_check_unused_nodes_and_bad_sets():
    with pytest.raises(MeshError, match="not used by any cell"):
        _Arrays(SQUARE + [[5, 5]], [[0, 1, 2, 3]])
    with pytest.raises(MeshError, match="node set 'top' names node 9"):
        _Arrays(SQUARE, [[0, 1, 2, 3]], node_sets={"top": [2, 9]})


def test_check_midside_far_off_its_edge():
    m = QuarterDisk(level=0, element="Q8")
    mid = m.cells[3, 5]
    m.nodes[mid] += 10.0
    with pytest.raises(MeshError, match=f"cell 3: midside node {mid}"):
        m.check()


ROUND_TRIPS = [(e, "vtu") for e in FAMILIES] + [(e, x) for e in ("Q8", "T6")
                                                 for x in ("vtk", "msh", "inp")]


@pytest.mark.parametrize(("element", "ext"), ROUND_TRIPS)
def test_meshio_round_trip(element, ext, tmp_path):
    m = QuarterDisk(level=1, element=element)
    path = tmp_path / f"disk.{ext}"
    write_mesh(m, path)
    back = read_mesh(path)
    assert back.element == element
    np.testing.assert_array_equal(back.nodes, m.nodes)
    np.testing.assert_array_equal(back.cells, m.cells)
    assert back.node_sets.keys() == m.node_sets.keys()
    for name in m.node_sets:
        np.testing.assert_array_equal(back.node_sets[name], m.node_sets[name])
    assert back.edge_sets.keys() == m.edge_sets.keys()  # rebuilt from the node sets
    for name in m.edge_sets:
        np.testing.assert_array_equal(back.edge_sets[name], m.edge_sets[name])


def test_read_mesh_refuses_mixed_cells_and_3d(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], float)
    mixed = meshio.Mesh(pts, [("quad", [[0, 1, 2, 3]]), ("triangle", [[1, 4, 2]])])
    mixed.write(tmp_path / "mixed.vtu")
    with pytest.raises(MeshError, match=r"found cell types \['quad', 'triangle'\]"):
        read_mesh(tmp_path / "mixed.vtu")
    pts[2, 2] = 0.1
    meshio.Mesh(pts[:4], [("quad", [[0, 1, 2, 3]])]).write(tmp_path / "bent.vtu")
    with pytest.raises(MeshError, match="z coordinates are not all zero"):
        read_mesh(tmp_path / "bent.vtu")
    write_mesh(Rectangle(element="Q9"), tmp_path / "q9.vtu")
    with pytest.raises(MeshError, match=r"quad9 cells \(Q9\), not Q8"):
        read_mesh(tmp_path / "q9.vtu", element="Q8")
