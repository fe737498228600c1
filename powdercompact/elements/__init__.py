"""Element families (Q4, Q8, Q9, T3, T6), quadrature rules and discontinuous pressure bases.

Shape functions and quadrature data are derived with sympy in ``derive.py`` and emitted into
``generated.py``; regenerate with ``python -m powdercompact.elements.derive``.
"""

from powdercompact.elements.families import (
    FAMILIES,
    ElementFamily,
    LineFamily,
    family_for_meshio_type,
    get_family,
)
from powdercompact.elements.pressure import MIXED_PAIRS, PRESSURE_SPACES, pressure_basis
from powdercompact.elements.quadrature import line_rule, quad_rule, tri_rule

__all__ = [
    "FAMILIES",
    "MIXED_PAIRS",
    "PRESSURE_SPACES",
    "ElementFamily",
    "LineFamily",
    "family_for_meshio_type",
    "get_family",
    "line_rule",
    "pressure_basis",
    "quad_rule",
    "tri_rule",
]
