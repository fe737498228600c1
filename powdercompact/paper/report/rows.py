"""All the checks together: one row per number the paper states."""

from __future__ import annotations

from powdercompact.paper.figures import as_surface, columns
from powdercompact.paper.report.densification import _areas, _helle, _iso_vs_cd
from powdercompact.paper.report.minima import _minima
from powdercompact.paper.report.uniaxial import _plane_strain, _uniaxial
from powdercompact.paper.report.yield_surfaces import _corner, _inside, _plateaus


def validation_rows(histories, surfaces) -> list[dict]:
    """One row per number the paper states (module docstring)."""
    c = {k: columns(histories.get(k)) for k in ("uniaxial", "cylinder", "isostatic",
                                                 "closed_die")}
    surf = {k: as_surface(v, k[0], k[1]) for k, v in (surfaces or {}).items()}
    surf = {k: v for k, v in surf.items() if v is not None and len(v.Sr)}
    return [*_uniaxial(c["uniaxial"]), _plane_strain(c["cylinder"]),
            *_minima(c["isostatic"], c["closed_die"]), *_helle(c["isostatic"]),
            _iso_vs_cd(c["isostatic"], c["closed_die"]),
            *_areas(c["isostatic"], c["closed_die"]), *_inside(surf), _corner(surf),
            _plateaus(surf)]
