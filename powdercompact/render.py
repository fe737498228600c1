"""Headless PNG pictures of frames: the paper's Fig. 5 views.

- :func:`render_frame` - the deformed quadrant coloured and contoured by a field (default the
  effective plastic strain, Fig. 5b/5c), with a colour bar and the rigid walls as thick lines;
  a revolved 3D frame is shown as the solid with the front half cut away.
- :func:`render_shapes` - outlines of the quadrant at several strains on one set of axes
  (Fig. 5a). This is a line plot with axes and a legend, so it is drawn with matplotlib (Agg)
  rather than VTK.
- :func:`render_run` - every ``.pvd`` series of a run directory, PNGs beside each series.

VTK renders off-screen through EGL (no X server); pyvista is imported only inside the
functions that draw, after the environment is set. Every PNG is written through
:func:`powdercompact.io.atomic.atomic_path`, so a failed render leaves no file behind.
"""

from __future__ import annotations

import os
from pathlib import Path

import meshio
import numpy as np

from powdercompact.io.atomic import atomic_path
from powdercompact.io.pvd import read_pvd
from powdercompact.io.revolve import linear_section
from powdercompact.io.vtk_frames import Frame, frame_from_meshio, read_frame

SECTION_TYPES = {"triangle", "triangle6", "quad", "quad8", "quad9"}
EDGES = {"triangle": [(0, 1), (1, 2), (2, 0)], "quad": [(0, 1), (1, 2), (2, 3), (3, 0)]}


def _pyvista():
    """pyvista set up for off-screen rendering through EGL."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista

    pyvista.OFF_SCREEN = True
    return pyvista


def _save_png(image: np.ndarray, png_path) -> Path:
    """Write an (h, w, 3|4) uint8 image atomically as PNG."""
    import matplotlib.image

    png_path = Path(png_path)
    with atomic_path(png_path) as tmp:
        matplotlib.image.imsave(tmp, image, format="png")
    return png_path


def _section_mesh(frame: Frame) -> meshio.Mesh:
    """The deformed section as linear cells at (r, z, 0), fields attached (plain arrays)."""
    sec = linear_section(frame)
    points = np.column_stack([sec.points, np.zeros(len(sec.points))])
    return meshio.Mesh(points, sec.blocks, point_data=sec.point_data, cell_data=sec.cell_data)


def _load(source) -> Frame | meshio.Mesh:
    """A Frame or mesh as is; a .vtu path as a Frame (section) or a meshio mesh (3D solid)."""
    if isinstance(source, Frame | meshio.Mesh):
        return source
    mesh = meshio.read(source, file_format="vtu")
    if all(block.type in SECTION_TYPES for block in mesh.cells):
        return frame_from_meshio(mesh)
    return mesh


def _wall_lines(pv, walls, r_max: float, z_max: float):
    """Thick-line geometry of the rigid walls; they span the part and meet at the corner."""
    r_hi = max([r_max] + [pos for n, pos in walls if n == "r"]) * 1.03
    z_hi = max([z_max] + [pos for n, pos in walls if n == "z"]) * 1.03
    for normal, pos in walls:
        if normal == "r":
            yield pv.Line((pos, 0.0, 0.0), (pos, z_hi, 0.0))
        else:
            yield pv.Line((0.0, pos, 0.0), (r_hi, pos, 0.0))


def _scalar_grid(pv, mesh: meshio.Mesh, field: str | None):
    """pyvista grid with ``field`` as point data (cell fields averaged to nodes for contours)."""
    grid = pv.from_meshio(mesh)
    if field is None:
        return grid
    if field not in grid.point_data and field not in grid.cell_data:
        raise KeyError(f"no field {field!r}; available: {sorted(grid.array_names)}")
    if field not in grid.point_data:
        grid = grid.cell_data_to_point_data(pass_cell_data=True)
    return grid


def _draw_section(pv, plotter, frame: Frame, field, walls: bool, n_levels: int = 10):
    grid = _scalar_grid(pv, _section_mesh(frame), field)
    bar = {"title": field or "", "position_x": 0.2, "position_y": 0.04, "width": 0.6}
    if field is None:
        plotter.add_mesh(grid, color="lightsteelblue", show_edges=True)
    else:
        plotter.add_mesh(
            grid,
            scalars=field,
            preference="point",
            cmap="viridis",
            n_colors=n_levels,
            scalar_bar_args=bar,
        )
        lo, hi = grid.get_data_range(field, preference="point")
        levels = np.linspace(lo, hi, n_levels + 1)[1:-1]  # the edges between colour bands
        lines = grid.contour(isosurfaces=levels, scalars=field)
        if lines.n_points:
            plotter.add_mesh(lines, color="black", line_width=1.5)
    plotter.add_mesh(
        grid.extract_feature_edges(
            boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=False
        ),
        color="black",
        line_width=2,
    )
    if walls:
        r_max, z_max = grid.points[:, :2].max(axis=0)
        for line in _wall_lines(pv, frame.walls, float(r_max), float(z_max)):
            plotter.add_mesh(line, color="dimgray", line_width=8)
    plotter.view_xy()
    plotter.enable_parallel_projection()
    plotter.reset_camera()
    plotter.camera.zoom(0.9)


def _draw_solid(pv, plotter, mesh: meshio.Mesh, field):
    grid = _scalar_grid(pv, mesh, field)
    cut = grid.clip(normal=(0.0, 1.0, 0.0), origin=(0.0, 0.0, 0.0))  # keeps y <= 0
    kwargs = {"scalars": field, "preference": "point", "cmap": "viridis"} if field else {}
    plotter.add_mesh(cut, **kwargs)
    plotter.view_isometric()


def render_frame(
    frame_or_vtu_path,
    png_path,
    *,
    field: str | None = "eff_plastic_strain",
    walls: bool = True,
    window_size=(900, 900),
    title: str | None = None,
) -> Path:
    """Render one frame (a Frame, a revolved meshio mesh, or a .vtu from write_vtu) to a PNG.

    A section is drawn as the deformed quadrant in the (r, z) plane, r to the right and z up,
    coloured in ``n_colors`` bands of ``field`` with black contour lines (cell fields are
    averaged to the nodes first), the outline and the walls; ``field=None`` draws the mesh.
    A revolved solid is drawn from an isometric view with the half y > 0 cut away.
    Raises KeyError for an unknown field, and then writes nothing.
    """
    pv = _pyvista()
    data = _load(frame_or_vtu_path)
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    try:
        plotter.set_background("white")
        if isinstance(data, Frame):
            _draw_section(pv, plotter, data, field, walls)
            time = data.time
        else:
            _draw_solid(pv, plotter, data, field)
            time = float(np.ravel(data.field_data.get("TimeValue", [0.0]))[0])
        text = title if title is not None else f"{field or 'mesh'}   load {time:.4g}"
        plotter.add_text(text, position="upper_left", font_size=12, color="black")
        image = plotter.screenshot(None, return_img=True)
    finally:
        plotter.close()
    return _save_png(image, png_path)


def outline(frame: Frame, *, deformed: bool = True) -> np.ndarray:
    """(m, 2, 2) boundary segments of the section: the edges that belong to one cell only."""
    sec = linear_section(frame, deformed=deformed)
    edges = np.vstack([conn[:, EDGES[kind]].reshape(-1, 2) for kind, conn in sec.blocks])
    keys, counts = np.unique(np.sort(edges, axis=1), axis=0, return_counts=True)
    return sec.points[keys[counts == 1]]  # (m, 2 ends, 2 coords)


def render_shapes(frames, png_path, *, labels=None, scale: float = 1.0) -> Path:
    """Overlay the outlines of the particle at several strains (Fig. 5a); the reference shape of
    the first frame in grey. Coordinates are divided by ``scale`` (pass R0 for r/R0, z/R0)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    frames = list(frames)
    labels = labels or [f"load {f.time:.3g}" for f in frames]
    fig = Figure(figsize=(6, 6), dpi=150)
    ax = fig.add_subplot()
    ax.add_collection(
        LineCollection(
            outline(frames[0], deformed=False) / scale,
            colors="0.7",
            linewidths=1.0,
            label="reference",
        )
    )
    colours = matplotlib.colormaps["viridis"](np.linspace(0, 0.9, len(frames)))
    for frame, colour, label in zip(frames, colours, labels, strict=True):
        ax.add_collection(
            LineCollection(outline(frame) / scale, colors=[colour], linewidths=1.5, label=label)
        )
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("r" if scale == 1.0 else "r / R0")
    ax.set_ylabel("z" if scale == 1.0 else "z / R0")
    ax.legend(loc="upper right", fontsize=8)
    png_path = Path(png_path)
    with atomic_path(png_path) as tmp:
        fig.savefig(tmp, format="png")
    return png_path


def render_run(run_dir, *, field: str = "eff_plastic_strain", n_shapes: int = 6) -> list[Path]:
    """Render every .pvd series under ``run_dir``; return the PNGs written.

    For each series ``name.pvd``: ``name.png`` shows its last frame (``field`` if the frame has
    it, else the plain mesh); a section series also gets ``name_shapes.png`` with up to
    ``n_shapes`` outlines evenly spaced through the run.
    """
    written = []
    for pvd in sorted(Path(run_dir).rglob("*.pvd")):
        entries = read_pvd(pvd)
        if not entries:
            continue
        last = _load(entries[-1][1])
        names = last.cell_data.keys() | last.point_data.keys()
        png = pvd.with_suffix(".png")
        written.append(render_frame(last, png, field=field if field in names else None))
        if isinstance(last, Frame):
            pick = np.unique(np.linspace(0, len(entries) - 1, n_shapes).round().astype(int))
            frames = [read_frame(entries[i][1]) for i in pick]
            written.append(render_shapes(frames, pvd.with_name(f"{pvd.stem}_shapes.png")))
    return written
