"""The paper's stated numbers against ours, and the markdown report that shows them.

:func:`validation_rows` turns every number the paper states (docs/validation.md, "Numbers
the paper states") into one row: the quantity, the paper's value and section, ours, the
difference, the bound it is judged by and the verdict (True, False, or None when the runs
needed are not there). Four numbers have bounds set by the project (isostatic minimum contact
pressure, the closed-die minimum, the plane-strain plateau, the closed-die Ar/Az crossing); the
others are statements that the paper makes qualitatively, judged by the stated criterion with
our numbers beside them.

Inputs: ``histories`` maps a role ("uniaxial", "cylinder", "isostatic", "closed_die") to a
History or dict of column arrays (compression positive, as history.csv); ``surfaces`` maps
(kind, density) to a yield surface (:class:`~powdercompact.paper.figures.SurfaceData`, or
anything :func:`~powdercompact.paper.figures.as_surface` reads).
"""

from __future__ import annotations

from powdercompact.paper.figures import DENSITY_0 as DENSITY_0
from powdercompact.paper.figures import PLANE_STRAIN_PZ as PLANE_STRAIN_PZ
from powdercompact.paper.figures import as_surface as as_surface
from powdercompact.paper.figures import columns as columns
from powdercompact.paper.report.common import EARLY, pz_minimum
from powdercompact.paper.report.common import _at as _at
from powdercompact.paper.report.common import _median5 as _median5
from powdercompact.paper.report.common import _no_data as _no_data
from powdercompact.paper.report.common import _row as _row
from powdercompact.paper.report.densification import _areas as _areas
from powdercompact.paper.report.densification import _common as _common
from powdercompact.paper.report.densification import _helle as _helle
from powdercompact.paper.report.densification import _iso_vs_cd as _iso_vs_cd
from powdercompact.paper.report.markdown import _VERDICT as _VERDICT
from powdercompact.paper.report.markdown import _cell as _cell
from powdercompact.paper.report.markdown import _figures as _figures
from powdercompact.paper.report.markdown import _rel as _rel
from powdercompact.paper.report.markdown import _runs as _runs
from powdercompact.paper.report.markdown import _table as _table
from powdercompact.paper.report.markdown import write_report
from powdercompact.paper.report.minima import _minima as _minima
from powdercompact.paper.report.minima import _why as _why
from powdercompact.paper.report.rows import validation_rows
from powdercompact.paper.report.uniaxial import _laptev as _laptev
from powdercompact.paper.report.uniaxial import _plane_strain as _plane_strain
from powdercompact.paper.report.uniaxial import _uniaxial as _uniaxial
from powdercompact.paper.report.yield_surfaces import _corner as _corner
from powdercompact.paper.report.yield_surfaces import _inside as _inside
from powdercompact.paper.report.yield_surfaces import _list as _list
from powdercompact.paper.report.yield_surfaces import _phi as _phi
from powdercompact.paper.report.yield_surfaces import _plateaus as _plateaus
from powdercompact.paper.report.yield_surfaces import corner_span

__all__ = ["EARLY", "corner_span", "pz_minimum", "validation_rows", "write_report"]
