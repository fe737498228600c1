"""Load paths: schedules for the walls plus stop rules (paper, sections 3 and 4.3)."""

from powdercompact.loadpaths.paths import (
    LOADPATHS,
    ClosedDie,
    Isostatic,
    LoadPath,
    Proportional,
    RadialCompression,
    Uniaxial,
    Unload,
)
from powdercompact.loadpaths.stops import StopRule, stop_rule

__all__ = ["LOADPATHS", "ClosedDie", "Isostatic", "LoadPath", "Proportional",
           "RadialCompression", "StopRule", "Uniaxial", "Unload", "stop_rule"]
