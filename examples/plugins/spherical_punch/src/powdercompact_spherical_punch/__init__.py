"""A spherical punch for powdercompact, written against the ContactWall protocol only."""
