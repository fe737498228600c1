"""Discontinuous element pressure bases for the mixed (u, p, theta) elements.

P0 = [1] and P1 = [1, xi, eta] (in 3D [1, xi, eta, zeta]), in *reference* coordinates ("mapped"
P1). Offered pairs and their
LBB (inf-sup) status (Boffi, Brezzi & Fortin, *Mixed Finite Element Methods*, 2013, ch. 8):
Q9/P1 is LBB-stable (the Q2-P1disc element; with mapped P1 on distorted quadrilaterals the
pressure converges one order below optimal, Boffi & Gastaldi 2002, IJNMF 39:1001). T6/P0 is
LBB-stable (P2-P0, §8.4.2) with first-order pressure. Q4/P0 is the classical mean-dilatation
element (Nagtegaal, Parks & Rice 1974; ABAQUS CAX4H): not LBB-stable (checkerboard pressure modes
on regular meshes) but free of volumetric locking in practice. Q8/P1 (the ABAQUS CAX8H
combination) lacks the interior bubble used in the Q9/P1 proof; we know of no proof of its
stability, so treat it as unverified until an inf-sup eigenvalue test has been run on it.
In 3D, H27/P1 is the hexahedral Q2-P1disc element, LBB-stable like Q9/P1 (Boffi, Brezzi &
Fortin 2013, sec. 8.7); H8/P0 is the mean-dilatation hexahedron (Nagtegaal, Parks & Rice 1974;
ABAQUS C3D8H), with the same checkerboard caveat as Q4/P0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from powdercompact.elements import generated


@dataclass(frozen=True)
class PressureSpace:
    """A discontinuous pressure space: its name, number of modes per element (in 2D and in 3D)
    and degree."""

    kind: str
    n_p: int
    degree: int
    n_p_3d: int


PRESSURE_SPACES: dict[str, PressureSpace] = {
    "P0": PressureSpace("P0", 1, 0, 1),
    "P1": PressureSpace("P1", 3, 1, 4),
}
# element family -> pressure space of the offered mixed element
MIXED_PAIRS: dict[str, str] = {"Q4": "P0", "Q8": "P1", "Q9": "P1", "T6": "P0"}
# hexahedron -> pressure space of the offered 3D mixed element
SOLID_MIXED_PAIRS: dict[str, str] = {"H8": "P0", "H27": "P1"}


def pressure_basis(kind: str, points) -> np.ndarray:
    """Pressure modes at reference points (..., 2) or (..., 3): result (..., n_p)."""
    if kind not in PRESSURE_SPACES:
        raise ValueError(f"pressure kind must be one of {sorted(PRESSURE_SPACES)}, got {kind!r}")
    points = np.asarray(points, dtype=float)
    name = f"shape_{kind.lower()}" + ("_3d" if points.shape[-1] == 3 else "")
    return getattr(generated, name)(*np.moveaxis(points, -1, 0))
