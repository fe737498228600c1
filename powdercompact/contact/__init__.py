"""Rigid walls in exact (active-set) frictionless contact with the body's surface nodes."""

from powdercompact.contact.active_set import ActiveSetOptions, solve_with_contact
from powdercompact.contact.wall import WALLS, ContactWall, FlatWall

__all__ = ["ActiveSetOptions", "ContactWall", "FlatWall", "WALLS", "solve_with_contact"]
