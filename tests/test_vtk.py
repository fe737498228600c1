"""VTK frames, .pvd series, the revolved solid and headless rendering.

Requirements checked: a frame read back with meshio is the frame (nodes, connectivity, cell
type, fields to 1e-12); the collection lists every frame in order with its time; the revolved
solid has Pappus' volume times the inscribed-polygon factor sin(dt)/dt, is closed and has no
inverted cell; renders are non-trivial PNGs of the requested size; failed writes leave nothing
under the final name.
"""

import xml.etree.ElementTree as ET

import matplotlib.image
import meshio
import numpy as np
import pytest

from powdercompact.io.pvd import PvdSeries, read_pvd
from powdercompact.io.revolve import revolve, rotate_field
from powdercompact.io.vtk_frames import Frame, read_frame, write_vtu


def quarter_disk(n: int, order: int = 1, radius: float = 1.0):
    """Structured quads on the quarter disk r, z >= 0 by the elliptical square-to-disk map
    (u, v) -> (u sqrt(1 - v^2/2), v sqrt(1 - u^2/2)); order 2 adds quad9 mid/centre nodes."""
    m = order * n + 1
    u, v = np.meshgrid(np.linspace(0, 1, m), np.linspace(0, 1, m), indexing="ij")
    nodes = radius * np.column_stack(
        [(u * np.sqrt(1 - v**2 / 2)).ravel(), (v * np.sqrt(1 - u**2 / 2)).ravel()]
    )
    g = np.arange(m * m).reshape(m, m)  # g[i, j]: node at u_i, v_j
    s = order
    i, j = np.meshgrid(np.arange(0, m - 1, s), np.arange(0, m - 1, s), indexing="ij")
    i, j = i.ravel(), j.ravel()
    if order == 1:
        return nodes, np.column_stack([g[i, j], g[i + 1, j], g[i + 1, j + 1], g[i, j + 1]]), "quad"
    cells = [
        g[i, j],
        g[i + 2, j],
        g[i + 2, j + 2],
        g[i, j + 2],
        g[i + 1, j],
        g[i + 2, j + 1],
        g[i + 1, j + 2],
        g[i, j + 1],
        g[i + 1, j + 1],
    ]
    return nodes, np.column_stack(cells), "quad9"


def make_frame(n=8, order=1, time=0.1, squash=0.15):
    """A made-up compaction state: z squashed, r bulged, with smooth fields."""
    nodes, cells, cell_type = quarter_disk(n, order)
    r, z = nodes.T
    displacement = np.column_stack([0.5 * squash * r * (1 + z**2), -squash * z])
    centroid = nodes[cells].mean(axis=1)  # (e, 2)
    rng = np.random.default_rng(0)
    stress = rng.normal(size=(len(cells), 4))
    return Frame(
        nodes=nodes,
        displacement=displacement,
        cells=cells,
        cell_type=cell_type,
        time=time,
        point_data={
            "contact_status": (z > 0.9).astype(float),
            "contact_pressure": np.where(z > 0.9, 1.0 - r**2, 0.0),
        },
        cell_data={
            "stress": stress,
            "von_mises": np.linalg.norm(stress, axis=1),
            "pressure": -stress[:, :3].mean(axis=1),
            "eff_plastic_strain": squash * np.exp(-((centroid[:, 1] - 1.0) ** 2) / 0.1),
        },
        walls=[("z", float((nodes + displacement)[:, 1].max())), ("r", 1.2)],
    )


def pappus_volume(frame: Frame) -> float:
    """2 pi int r dA over the deformed section (exact for straight-sided cells via triangles)."""
    x = frame.coordinates()[frame.cells[:, :4]]  # (e, 4, 2) corners
    total = 0.0
    for tri in (x[:, [0, 1, 2]], x[:, [0, 2, 3]]):
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        total += np.sum(area * tri[:, :, 0].mean(axis=1))
    return 2 * np.pi * total


@pytest.mark.parametrize("order", [1, 2])
def test_vtu_round_trip(tmp_path, order):
    frame = make_frame(order=order)
    path = write_vtu(frame, tmp_path / "f.vtu")
    mesh = meshio.read(path)
    assert [c.type for c in mesh.cells] == [frame.cell_type]
    np.testing.assert_array_equal(mesh.cells[0].data, frame.cells)
    np.testing.assert_allclose(mesh.points[:, :2], frame.coordinates(), atol=1e-12, rtol=0)
    np.testing.assert_array_equal(mesh.points[:, 2], 0.0)
    np.testing.assert_allclose(
        mesh.point_data["displacement"][:, :2], frame.displacement, atol=1e-12, rtol=0
    )
    for name, value in frame.point_data.items():
        np.testing.assert_allclose(mesh.point_data[name], value, atol=1e-12, rtol=0)
    for name, value in frame.cell_data.items():
        np.testing.assert_allclose(mesh.cell_data[name][0], value, atol=1e-12, rtol=0)
    back = read_frame(path)
    np.testing.assert_allclose(back.nodes, frame.nodes, atol=1e-12, rtol=0)
    assert back.time == frame.time and sorted(back.walls) == sorted(frame.walls)


def test_vtu_keeps_vtk_quadratic_type(tmp_path):
    path = write_vtu(make_frame(order=2), tmp_path / "q9.vtu")
    import pyvista

    grid = pyvista.read(path)  # VTK's own reader: the type and the time ParaView will see
    assert set(grid.celltypes) == {pyvista.CellType.BIQUADRATIC_QUAD}
    assert grid.field_data["TimeValue"][0] == 0.1


def test_pvd_lists_frames_in_order(tmp_path):
    series = PvdSeries(tmp_path, "section")
    times = [0.0, 0.05, 0.1, 0.2]
    for t in times:
        series.write(make_frame(n=3, time=t, squash=t))
    root = ET.parse(tmp_path / "section.pvd").getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    sets = root.findall("./Collection/DataSet")
    assert [float(d.get("timestep")) for d in sets] == times
    assert [d.get("file") for d in sets] == [f"section_{i:06d}.vtu" for i in range(4)]
    assert all((tmp_path / d.get("file")).exists() for d in sets)
    assert read_pvd(tmp_path / "section.pvd") == [
        (t, tmp_path / f"section_{i:06d}.vtu") for i, t in enumerate(times)
    ]
    resumed = PvdSeries(tmp_path, "section", resume=True)
    resumed.write(make_frame(n=3, time=0.3))
    assert [t for t, _ in read_pvd(tmp_path / "section.pvd")] == times + [0.3]


@pytest.mark.parametrize("n_theta", [24, 48])
def test_revolved_volume_is_pappus_times_faceting(n_theta):
    import pyvista

    frame = make_frame(n=10)
    grid = pyvista.from_meshio(revolve(frame, n_theta=n_theta))
    dt = 2 * np.pi / n_theta
    facet = np.sin(dt) / dt  # inscribed n-gon / circle: 0.99715 at 48, 0.98862 at 24
    exact = 2 * pappus_volume(frame)  # mirrored about z = 0
    assert grid.volume == pytest.approx(exact * facet, rel=1e-10)
    if n_theta == 48:
        assert abs(grid.volume / exact - 1) < 0.005
    assert grid.compute_cell_sizes()["Volume"].min() > 0  # no inverted cell
    surface = grid.extract_surface(algorithm=None)
    assert surface.n_open_edges == 0  # closed: nodes on axis and plane merged
    assert set(grid.celltypes) == {pyvista.CellType.HEXAHEDRON, pyvista.CellType.WEDGE}


@pytest.mark.parametrize(
    "section",
    [
        ("quad", [[1, 0], [2, 0], [2, 1], [1, 1]]),  # hexahedra
        ("quad", [[0, 0], [1, 0], [1, 1], [0, 1]]),  # wedges on the axis
        ("quad", [[0, 1], [1, 0], [2, 1], [1, 2]]),  # one axis node: pyramids
        ("triangle", [[1, 0], [2, 0], [1, 1]]),  # wedges
        ("triangle", [[0, 0], [1, 0.5], [1, 1]]),  # pyramids
        ("triangle", [[0, 0], [1, 0.5], [0, 1]]),  # tetrahedra
        ("quad8", [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [1, 0.5], [0.5, 1], [0, 0.5]]),
        ("triangle6", [[0, 0], [1, 0], [0, 1], [0.5, 0], [0.5, 0.5], [0, 0.5]]),
    ],
)
def test_revolved_single_cell_volume(section):
    import pyvista

    cell_type, xy = section
    xy = np.asarray(xy, float) + [0, 0.5]  # off the symmetry plane; no mirror here
    frame = Frame(xy, np.zeros_like(xy), [np.arange(len(xy))], cell_type, cell_data={"a": [2.0]})
    grid = pyvista.from_meshio(revolve(frame, n_theta=16, mirror=False))
    corners = xy[: 4 if cell_type.startswith("quad") else 3]
    tris = [corners[[0, 1, 2]]] + ([corners[[0, 2, 3]]] if len(corners) == 4 else [])
    pappus = sum(
        2
        * np.pi
        * 0.5
        * np.cross(np.append(t[1] - t[0], 0), np.append(t[2] - t[0], 0))[2]
        * t[:, 0].mean()
        for t in tris
    )
    dt = 2 * np.pi / 16
    assert grid.volume == pytest.approx(pappus * np.sin(dt) / dt, rel=1e-12)
    assert grid.compute_cell_sizes()["Volume"].min() > 0
    np.testing.assert_array_equal(grid.cell_data["a"], 2.0)


def test_revolved_displacement_is_the_section_field_rotated():
    mesh = revolve(make_frame(n=4), n_theta=8)
    x, y, z = mesh.points.T
    u = mesh.point_data["displacement"]  # (n, 3)
    r = np.hypot(x, y)
    ur = u[:, 0] * x / np.maximum(r, 1e-300) + u[:, 1] * y / np.maximum(r, 1e-300)
    np.testing.assert_allclose(u[:, 0] * y - u[:, 1] * x, 0.0, atol=1e-12)  # no hoop component
    r0, z0 = r - ur, z - u[:, 2]
    # make_frame: u_r = 0.075 r0 (1 + z0^2), u_z = -0.15 z0 (so the mirror image is odd in z0)
    np.testing.assert_allclose(ur, 0.075 * r0 * (1 + z0**2), atol=1e-12)
    np.testing.assert_allclose(u[:, 2], -0.15 * z0, atol=1e-12)


def test_rotate_field_tensor_projects_back():
    rng = np.random.default_rng(1)
    s_cyl, theta = rng.normal(size=(5, 4)), rng.uniform(0, 2 * np.pi, 5)
    xx, yy, zz, xy, yz, xz = rotate_field(s_cyl, theta).T
    sigma = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]).transpose(2, 0, 1)  # (m, 3, 3)
    c, s, o = np.cos(theta), np.sin(theta), np.zeros(5)
    e_r, e_t, e_z = np.stack([c, s, o], 1), np.stack([-s, c, o], 1), np.stack([o, o, o + 1], 1)
    proj = lambda a, b: np.einsum("mi,mij,mj->m", a, sigma, b)  # noqa: E731
    back = np.stack([proj(e_r, e_r), proj(e_z, e_z), proj(e_t, e_t), proj(e_r, e_z)], 1)
    np.testing.assert_allclose(back, s_cyl, atol=1e-12)
    np.testing.assert_allclose(proj(e_r, e_t), 0.0, atol=1e-12)


def test_failed_write_leaves_nothing(tmp_path, monkeypatch):
    def broken(path, mesh, *args, **kwargs):
        with open(path, "w") as fh:
            fh.write("<VTKFile half")
        raise OSError("disk full")

    monkeypatch.setattr(meshio, "write", broken)
    target = tmp_path / "f.vtu"
    with pytest.raises(OSError):
        write_vtu(make_frame(n=3), target)
    with pytest.raises(OSError):
        PvdSeries(tmp_path, "s").write(make_frame(n=3))
    assert list(tmp_path.iterdir()) == []


def test_render_frame_png(tmp_path):
    from powdercompact.render import render_frame

    png = render_frame(make_frame(n=12), tmp_path / "f.png", window_size=(320, 240))
    image = matplotlib.image.imread(png)
    assert image.shape[:2] == (240, 320)
    assert np.unique(image.reshape(-1, image.shape[-1]), axis=0).shape[0] > 10


def test_failed_render_leaves_no_png(tmp_path):
    from powdercompact.render import render_frame

    with pytest.raises(KeyError):
        render_frame(make_frame(n=3), tmp_path / "f.png", field="no_such_field")
    assert list(tmp_path.iterdir()) == []


def test_render_run(tmp_path):
    from powdercompact.render import render_run

    section, solid = PvdSeries(tmp_path, "section"), PvdSeries(tmp_path, "solid", revolve=12)
    for t in (0.0, 0.1, 0.2):
        frame = make_frame(n=6, time=t, squash=t)
        section.write(frame)
        solid.write(frame)
    written = render_run(tmp_path)
    assert sorted(p.name for p in written) == ["section.png", "section_shapes.png", "solid.png"]
    for p in written:
        image = matplotlib.image.imread(p)
        assert image.std() > 0
