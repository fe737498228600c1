"""Element families (Q4, Q8, Q9, T3, T6; hexahedra H8, H27), quadrature rules and discontinuous
pressure bases.

Shape functions and quadrature data are derived with sympy in ``derive.py`` and emitted into
``generated.py``; regenerate with ``python -m powdercompact.elements.derive``.
"""

from powdercompact.elements.families import (
    FAMILIES,
    SOLID_FAMILIES,
    ElementFamily,
    LineFamily,
    SolidFamily,
    family_for_meshio_type,
    get_family,
)
from powdercompact.elements.pressure import (
    MIXED_PAIRS,
    PRESSURE_SPACES,
    SOLID_MIXED_PAIRS,
    pressure_basis,
)
from powdercompact.elements.quadrature import hex_rule, line_rule, quad_rule, tri_rule

__all__ = [
    "FAMILIES",
    "MIXED_PAIRS",
    "PRESSURE_SPACES",
    "SOLID_FAMILIES",
    "SOLID_MIXED_PAIRS",
    "ElementFamily",
    "LineFamily",
    "SolidFamily",
    "family_for_meshio_type",
    "get_family",
    "hex_rule",
    "line_rule",
    "pressure_basis",
    "quad_rule",
    "tri_rule",
]
