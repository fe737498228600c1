"""Materials: the deviatoric stress update, consistent tangent and state of each point.

Built-ins are registered in ``MATERIALS`` (entry-point group "powdercompact.materials"):
"elastic" (LinearElastic) and "j2" (J2, small and finite strain).
"""

from powdercompact.materials.base import (
    MATERIALS,
    Material,
    MaterialParameterError,
    Response,
    elastic_constants,
    equivalent_plastic_strain,
    plastic_strain,
)
from powdercompact.materials.elastic import LinearElastic
from powdercompact.materials.j2_finite import J2
from powdercompact.materials.j2_small import J2SmallStrain, radial_return

__all__ = [
    "MATERIALS",
    "J2",
    "J2SmallStrain",
    "LinearElastic",
    "Material",
    "MaterialParameterError",
    "Response",
    "elastic_constants",
    "equivalent_plastic_strain",
    "plastic_strain",
    "radial_return",
]
