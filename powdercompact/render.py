"""Headless PNG pictures of frames: the paper's Fig. 5 views.

- :func:`render_frame` - the deformed quadrant coloured and contoured by a field (default the
  effective plastic strain, Fig. 5b/5c), with a colour bar, the rigid walls as thick lines and,
  for the plastic strain, the elastic-plastic boundary (:func:`yield_line`) as a red line;
  titled with the frame's Ez and density. A revolved 3D frame is shown as the solid with the
  front half cut away.
- :func:`render_shapes` - outlines of the quadrant at several strains on one set of axes
  (Fig. 5a). This is a line plot with axes and a legend, so it is drawn with matplotlib (Agg)
  rather than VTK.
- :func:`render_run` - every ``.pvd`` series of a run directory (its last frame, one frame or
  all of them), PNGs beside each series.

Colour scales: the plastic strain starts at zero (a fully yielded section then looks yielded
rather than spanning its own minimum to maximum); other fields span their range; ``clim``
fixes the scale. A series rendered whole shares one scale, so its frames compare.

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
from powdercompact.io.vtk_frames import (
    Frame,
    frame_from_meshio,
    measures_from_field_data,
    read_frame,
)

SECTION_TYPES = {"triangle", "triangle6", "quad", "quad8", "quad9"}
EDGES = {"triangle": [(0, 1), (1, 2), (2, 0)], "quad": [(0, 1), (1, 2), (2, 3), (3, 0)]}
PLASTIC = "eff_plastic_strain"
ZERO_BASED = {PLASTIC}  # fields whose colour scale starts at 0 by default
YIELD_COLOUR = (1.0, 0.0, 0.0)  # the elastic-plastic boundary: pure red, not in viridis


def _pyvista():
    """pyvista set up for off-screen rendering through EGL."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    # lazy: pyvista/VTK load only to render, after the EGL window is chosen
    import pyvista

    pyvista.OFF_SCREEN = True
    return pyvista


def _save_png(image: np.ndarray, png_path) -> Path:
    """Write an (h, w, 3|4) uint8 image atomically as PNG."""
    # lazy: matplotlib loads only when a figure is drawn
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


def _draw_section(pv, plotter, frame: Frame, field, walls: bool, n_levels: int = 10,
                  clim=None):
    grid = _scalar_grid(pv, _section_mesh(frame), field)
    bar = {"title": field or "", "position_x": 0.2, "position_y": 0.04, "width": 0.6}
    if field is None:
        plotter.add_mesh(grid, color="lightsteelblue", show_edges=True)
    else:
        lo, hi = clim if clim is not None else field_range([frame], field)
        plotter.add_mesh(
            grid,
            scalars=field,
            preference="point",
            cmap="viridis",
            n_colors=n_levels,
            clim=(lo, hi),
            scalar_bar_args=bar,
        )
        levels = np.linspace(lo, hi, n_levels + 1)[1:-1]  # the edges between colour bands
        lines = grid.contour(isosurfaces=levels, scalars=field)
        if lines.n_points:
            plotter.add_mesh(lines, color="black", line_width=1.5)
        if field == PLASTIC:
            segments = yield_line(frame)
            if len(segments):
                plotter.add_mesh(_segments_mesh(pv, segments), color=YIELD_COLOUR, line_width=3)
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
        for points in frame.outlines.values():  # a curved wall (a punch) as its arc
            arc = np.column_stack([points, np.zeros(len(points))])
            plotter.add_mesh(pv.lines_from_points(arc), color="dimgray", line_width=8)
    plotter.view_xy()
    plotter.enable_parallel_projection()
    plotter.reset_camera()
    plotter.camera.zoom(0.9)


def _segments_mesh(pv, segments: np.ndarray):
    """(m, 2, 2) line segments in the (r, z) plane as pyvista lines, just in front of the
    section (z_3D = 1e-3 of its size) so the line is not hidden by the coloured cells."""
    m = len(segments)
    lift = 1e-3 * float(np.abs(segments).max(initial=1.0))
    points = np.column_stack([segments.reshape(-1, 2), np.full(2 * m, lift)])
    lines = np.column_stack([np.full(m, 2), 2 * np.arange(m), 2 * np.arange(m) + 1]).ravel()
    return pv.PolyData(points, lines=lines)


def yield_line(frame: Frame, field: str = PLASTIC, threshold: float = 0.0) -> np.ndarray:
    """(m, 2, 2) segments of the elastic-plastic boundary in the deformed section: the cell
    edges shared by a cell with ``field`` > ``threshold`` (it has yielded: eps_p > 0) and one
    without. Empty when no cell, or every cell, has yielded."""
    if field not in frame.cell_data:
        raise KeyError(f"no cell field {field!r}; available: {sorted(frame.cell_data)}")
    sec = linear_section(frame)
    edges, plastic = [], []
    for (kind, conn), values in zip(sec.blocks, sec.cell_data[field], strict=True):
        pairs = np.asarray(EDGES[kind])
        edges.append(np.sort(conn[:, pairs].reshape(-1, 2), axis=1))
        plastic.append(np.repeat(np.asarray(values).reshape(len(conn), -1)[:, 0] > threshold,
                                 len(pairs)))
    keys, inverse = np.unique(np.vstack(edges), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    n_cells = np.bincount(inverse, minlength=len(keys))
    n_plastic = np.bincount(inverse, weights=np.concatenate(plastic), minlength=len(keys))
    between = (n_cells == 2) & (n_plastic == 1)
    return sec.points[keys[between]]


def field_range(frames, field: str) -> tuple[float, float]:
    """The default colour scale of ``field`` over ``frames``: from 0 for the plastic strain
    (:data:`ZERO_BASED`), else from the smallest value, to the largest; never empty."""
    values = [np.ravel(f.cell_data[field] if field in f.cell_data else f.point_data[field])
              for f in frames if field in f.cell_data or field in f.point_data]
    if not values:
        raise KeyError(f"no field {field!r} in the frames")
    values = np.concatenate(values)
    hi = float(values.max())
    lo = 0.0 if field in ZERO_BASED else float(values.min())
    if hi <= lo:  # a uniform field (nothing has yielded): a scale that still draws
        hi = lo + max(abs(lo), 1.0) * 1e-6
    return lo, hi


def frame_title(field: str | None, frame: Frame) -> str:
    """``eff_plastic_strain   Ez = -0.1   density = 0.7012``: the field and where the frame is
    on the path (Ez from the frame's time -Ez when it carries no measures)."""
    ez = frame.measures.get("Ez", -frame.time)
    text = f"{field or 'mesh'}   Ez = {ez:.4g}"
    if "density" in frame.measures:
        text += f"   density = {frame.measures['density']:.4f}"
    return text


def _draw_solid(pv, plotter, mesh: meshio.Mesh, field, clim=None):
    grid = _scalar_grid(pv, mesh, field)
    # a whole solid is cut open (keeps y <= 0); an octant (y >= 0, a 3D cell's) is drawn whole
    cut = grid.clip(normal=(0.0, 1.0, 0.0), origin=(0.0, 0.0, 0.0)) if grid.bounds[2] < 0 else grid
    kwargs = {"scalars": field, "preference": "point", "cmap": "viridis"} if field else {}
    if field:
        values = np.concatenate([np.ravel(v) for v in mesh.cell_data.get(field, [])]
                                or [np.ravel(mesh.point_data[field])])
        lo = 0.0 if field in ZERO_BASED else float(values.min())
        kwargs["clim"] = clim or (lo, max(float(values.max()), lo + 1e-6 * max(abs(lo), 1)))
    plotter.add_mesh(cut, **kwargs)
    plotter.view_isometric()


def _solid_frame_info(mesh: meshio.Mesh) -> Frame:
    """A stand-in Frame holding a revolved frame's time and measures (for its title)."""

    return Frame(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((0, 3), np.int64), "triangle",
                 time=float(np.ravel(mesh.field_data.get("TimeValue", [0.0]))[0]),
                 measures=measures_from_field_data(mesh.field_data))


def render_frame(
    frame_or_vtu_path,
    png_path,
    *,
    field: str | None = "eff_plastic_strain",
    walls: bool = True,
    window_size=(900, 900),
    title: str | None = None,
    clim: tuple[float, float] | None = None,
) -> Path:
    """Render one frame (a Frame, a revolved meshio mesh, or a .vtu from write_vtu) to a PNG.

    A section is drawn as the deformed quadrant in the (r, z) plane, r to the right and z up,
    coloured in ``n_colors`` bands of ``field`` with black contour lines (cell fields are
    averaged to the nodes first), the outline and the walls; for the plastic strain the
    elastic-plastic boundary is a red line. ``field=None`` draws the mesh. ``clim`` (lo, hi)
    fixes the colour scale (default :func:`field_range`). A revolved solid is drawn from an
    isometric view with the half y > 0 cut away. The title gives Ez and density.
    Raises KeyError for an unknown field, and then writes nothing.
    """
    pv = _pyvista()
    data = _load(frame_or_vtu_path)
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    try:
        plotter.set_background("white")
        if isinstance(data, Frame):
            _draw_section(pv, plotter, data, field, walls, clim=clim)
            where = data
        else:
            _draw_solid(pv, plotter, data, field, clim)
            where = _solid_frame_info(data)
        text = title if title is not None else frame_title(field, where)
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
    # lazy: matplotlib loads only when a figure is drawn
    import matplotlib

    matplotlib.use("Agg")
    # lazy: matplotlib loads only when a figure is drawn
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    frames = list(frames)
    labels = labels or [f"Ez = {f.measures.get('Ez', -f.time):.3g}" for f in frames]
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


def render_run(run_dir, *, field: str = "eff_plastic_strain", frames=None, clim=None,
               n_shapes: int = 6) -> list[Path]:
    """Render the .pvd series under ``run_dir``; return the PNGs written.

    ``frames=None``: each series ``name.pvd`` gets ``name.png`` of its last frame (``field`` if
    the frame has it, else the plain mesh) and, for a section series, ``name_shapes.png``
    with up to ``n_shapes`` outlines evenly spaced through the run. ``frames`` an int (the
    zero-based frame number, negative from the end) or ``"all"``: those frames of every series
    as ``<frame file stem>_<field>.png`` beside the frames, on one colour scale per series
    (``clim``, or :func:`field_range` over them). Raises KeyError (nothing written) when a
    series lacks ``field`` and IndexError when it has no frame ``frames``.
    """
    series = [(pvd, read_pvd(pvd)) for pvd in sorted(Path(run_dir).rglob("*.pvd"))]
    series = [(pvd, entries) for pvd, entries in series if entries]
    if frames is None:
        return _render_last(series, field, n_shapes)
    jobs = []
    for pvd, entries in series:  # everything is read and checked before the first PNG
        picked = range(len(entries)) if frames == "all" else [_frame_index(frames, entries,
                                                                           pvd)]
        loaded = [(entries[i][1], _load(entries[i][1])) for i in picked]
        for path, data in loaded:
            names = data.cell_data.keys() | data.point_data.keys()
            if field not in names:
                raise KeyError(f"{path.name} has no field {field!r}; available: "
                               f"{', '.join(sorted(names))}")
        scale = clim or _series_range([d for _, d in loaded], field)
        jobs += [(data, path.with_name(f"{path.stem}_{field}.png"), scale)
                 for path, data in loaded]
    return [render_frame(data, png, field=field, clim=scale) for data, png, scale in jobs]


def _frame_index(frame: int, entries, pvd) -> int:
    if not -len(entries) <= frame < len(entries):
        raise IndexError(f"{pvd.name} has frames 0..{len(entries) - 1} (got {frame})")
    return frame % len(entries)


def _series_range(data, field: str) -> tuple[float, float]:
    """One colour scale for a series of section frames or revolved meshes."""
    frames = [d if isinstance(d, Frame) else Frame(
        np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((0, 3), np.int64), "triangle",
        cell_data={k: np.concatenate([np.ravel(b) for b in v]) for k, v in d.cell_data.items()},
        point_data=dict(d.point_data)) for d in data]
    return field_range(frames, field)


def _render_last(series, field: str, n_shapes: int) -> list[Path]:
    written = []
    for pvd, entries in series:
        last = _load(entries[-1][1])
        names = last.cell_data.keys() | last.point_data.keys()
        png = pvd.with_suffix(".png")
        written.append(render_frame(last, png, field=field if field in names else None))
        if isinstance(last, Frame):
            pick = np.unique(np.linspace(0, len(entries) - 1, n_shapes).round().astype(int))
            shapes = [read_frame(entries[i][1]) for i in pick]
            written.append(render_shapes(shapes, pvd.with_name(f"{pvd.stem}_shapes.png")))
    return written
