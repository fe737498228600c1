"""Rigid walls (the ContactWall protocol: gap, normal, position) for exact frictionless
contact; the active-set strategy that enforces it lives in solver.active_set."""

from powdercompact.contact.wall import (
    WALLS,
    CircleWall,
    ContactWall,
    CylinderWall,
    LatticePlaneWall,
    PlaneWall,
    SphereWall,
    flat_wall,
)

__all__ = ["WALLS", "CircleWall", "ContactWall", "CylinderWall", "LatticePlaneWall", "PlaneWall",
           "SphereWall", "flat_wall"]
