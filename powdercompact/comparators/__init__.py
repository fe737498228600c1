"""Comparator models: closed-form predictions laid beside the finite-element results.

``MODELS`` is the registry (entry-point group ``powdercompact.comparators``); ``models_table`` and
``plot_models`` list and overlay whatever is installed.
"""

from powdercompact.comparators.base import (
    MODELS,
    QUANTITIES,
    ComparatorModel,
    OutOfValidityError,
    format_interval,
    parse_quantity,
    quantity,
)
from powdercompact.comparators.listing import models_table, plot_models
from powdercompact.comparators.yieldsurface import YieldSurfaceModel

__all__ = [
    "MODELS",
    "QUANTITIES",
    "ComparatorModel",
    "OutOfValidityError",
    "YieldSurfaceModel",
    "format_interval",
    "models_table",
    "parse_quantity",
    "plot_models",
    "quantity",
]
