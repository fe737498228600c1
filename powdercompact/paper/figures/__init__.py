"""The paper's figures from our runs: one small function per figure, PNG plus the plotted CSV.

Every function takes histories (a :class:`~powdercompact.runner.History` or a plain dict of
column arrays, as :func:`powdercompact.io.history.read_history` returns) or yield surfaces, and
the PNG path; it writes the PNG and, beside it, a CSV of exactly what was drawn, both
atomically, and returns a :class:`FigureResult`. Data that is not there (a run that failed or
that quick mode does not make) is named in ``FigureResult.missing`` and in the figure's title;
the figure is still written with whatever is available, so the report can show and list it.

Sign conventions. The history columns (and so Figs. 4-11 here) hold stresses as compressive
magnitudes: ``Sz_sy``, ``Sr_sy``, ``Sm_sy`` >= 0 in compression, ``S_sy`` = Sz - Sr. The
comparator yield surfaces (eqs. 15, 16) are signed, compression negative, as the paper draws
its yield-surface figures. Figs. 12 and 14-16 therefore negate the FE stresses explicitly
(:func:`signed`) and their CSV columns carry the suffix ``_signed`` (compression negative);
each of those figures says so in a legend note.

CSV layout ("long"): one row per plotted point, column ``series`` (the legend label) then the
figure's x and y columns (``CSV_COLUMNS``), then any extra columns (normals on Fig. 14).
Units: lengths over R0, stresses over sigma_y, areas over A0 = 4 pi R0^2.
"""

from __future__ import annotations

from powdercompact.paper.figures.common import (
    CSV_COLUMNS,
    DENSITY_0,
    PLANE_STRAIN_PZ,
    SIGNED_NOTE,
    Curve,
    FigureResult,
    SurfaceData,
    as_surface,
    columns,
    fe_curve,
    signed,
)
from powdercompact.paper.figures.common import _first_attr as _first_attr
from powdercompact.paper.figures.densification import _two_paths as _two_paths
from powdercompact.paper.figures.densification import fig7, fig8a, fig8b
from powdercompact.paper.figures.drawing import _hline as _hline
from powdercompact.paper.figures.drawing import _need as _need
from powdercompact.paper.figures.drawing import _new_axes as _new_axes
from powdercompact.paper.figures.drawing import _title as _title
from powdercompact.paper.figures.drawing import _write_csv as _write_csv
from powdercompact.paper.figures.drawing import draw
from powdercompact.paper.figures.paths import _paths_figure as _paths_figure
from powdercompact.paper.figures.paths import fig10a, fig10b, fig11a, fig11b, fig12
from powdercompact.paper.figures.uniaxial import fig4a, fig4b, fig6a_cylinder, fig6a_sphere, fig6b
from powdercompact.paper.figures.yield_surfaces import _surface_figure as _surface_figure
from powdercompact.paper.figures.yield_surfaces import (
    fig14,
    fig15,
    fig16,
    model_curves,
    surface_curve,
)

__all__ = [
    "CSV_COLUMNS", "DENSITY_0", "PLANE_STRAIN_PZ", "SIGNED_NOTE", "Curve", "FigureResult",
    "SurfaceData", "as_surface", "columns", "draw", "fe_curve", "fig4a", "fig4b", "fig6a_cylinder",
    "fig6a_sphere", "fig6b", "fig7", "fig8a", "fig8b", "fig10a", "fig10b", "fig11a", "fig11b",
    "fig12", "fig14", "fig15", "fig16", "model_curves", "signed", "surface_curve",
]
