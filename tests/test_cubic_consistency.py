"""Consistency of the 3D simple cubic cell with the axisymmetric cell (issue 14): uniaxial
compression between frictionless plates with free lateral walls (Sx = Sy = 0) is one sphere
pressed between two plates, an axisymmetric problem, so the 3D octant must give the
axisymmetric cell's pz, Sz and a (docs/theory.md section 11, "Consistency").

The cells differ only in what they divide by: the same force L on the plate is
Sz = L / (pi R^2) in the axisymmetric cell (its circumscribing cylinder) and L / (4 R^2) in the
cubic one (the cube's face), so the 3D Sz is compared as (4 / pi) Sz. pz = L / (contact area)
and a (the contact radius; in 3D the geometric mean of the patch's semi-axes) need no factor.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.runner import run_scene
from powdercompact.scene import Scene

MATERIAL = {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0}
EZ = -np.arange(0.05, 0.301, 0.05)  # where the histories are compared
TOL = 0.02  # the bound


def uniaxial(geometry, mesh):
    scene = Scene.model_validate({"geometry": geometry, "mesh": mesh, "material": MATERIAL,
                                  "load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.3}]}})
    return run_scene(scene).columns


def at(h, key, Ez):
    """The history's ``key`` at the strains Ez (linear between rows; Ez decreasing)."""
    return np.interp(-Ez, -h["Ez"], h[key])


def deviations(cubic, axi):
    """Relative deviation of the cubic cell's pz, (4/pi) Sz and a from the axisymmetric ones."""
    return {"pz": at(cubic, "pz_sy", EZ) / at(axi, "pz_sy", EZ) - 1.0,
            "Sz": 4.0 / math.pi * at(cubic, "Sz_sy", EZ) / at(axi, "Sz_sy", EZ) - 1.0,
            "a": at(cubic, "a_R0", EZ) / at(axi, "a_R0", EZ) - 1.0}


# Measured (2026-12-17, on af106ac with the refined octant; docs/theory.md section 11,
# "Consistency", has the table). Deviations at -Ez = 0.05 ... 0.30, "level L x K" being [mesh]
# level = L, surface_refinement = K (2^(L+1) K cells from the pole to 45 degrees in both cells):
# - this test, level 1 x 2 in both (octant 992 cells, 198 s CPU, 1392 factorisations): pz +4.7
#   +6.4 -2.8 +4.2 -7.1 -5.6 %, Sz +8.1 +5.6 -0.3 +4.6 -7.2 -1.5 %, a +1.3 -0.3 +1.2 +0.2 +0.0
#   +2.1 %. a is close because both cells find the contact edge between the same meridian
#   nodes (same angles to 3e-14 degrees); pz and Sz differ by the force's node-by-node
#   saw-tooth (docs/theory.md section 9), ring by ring in the quarter disk, node by node over
#   the patch in the octant.
# - before the refined octant (2026-12-16): level 1 / level 1 pz up to 7.4 %, Sz 10.1 %, a 3.5 %;
#   level 2 / level 2 (540 s CPU) pz 7.9 %, Sz 7.6 %, a 1.4 %.
# - the octant at level 1 x 2 against the quarter disk at level 2 x 8 (64 cells): pz -11.1 ...
#   +9.0 %, Sz -6.2 ... +2.3 %, a -3.1 ... +2.8 %: the octant's own saw-tooth.
# - the quarter disk against itself: level 1 x 8 and level 2 x 4 (32 cells) against level 2 x 8
#   differ by up to 2.8 % in pz and 1.8 % in Sz, so 2 % between the cells needs both at 32-64
#   cells from the pole to 45 degrees: the octant at level 1 x 8 (14752 cells) or level 2 x 4
#   (16000).
# - the octant at level 1 x 4 (3744 cells, 16 cells; run to -Ez = 0.06 only: 2445
#   factorisations, 29 min CPU, against 795 for level 1 x 2 to that strain): at -Ez = 0.05 Sz
#   +1.8 %, pz +3.3 %, a -0.7 % against level 2 x 8 (level 1 x 2: -6.2, -11.1, +2.8 %), Sz
#   +2.8 %, pz +1.2 %, a +0.5 % against the quarter disk's level 1 x 4 (Sz +7.2 %, pz +7.3 % at
#   0.04, where the quarter disk's own force tooth at 16 cells is -6.7 %): the force's
#   deviation shrinks with the surface refinement.
# 2 % is therefore not met at the meshes this machine affords (every node arriving on the wall is
# a contact event, and in 3D those grow as the square of the refinement).
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="not met at affordable meshes: pz 7.1 %, Sz 8.1 %, "
                                       "a 2.1 % at level 1 x 2 (see the comment above)")
def test_uniaxial_cubic_cell_matches_the_axisymmetric_cell():
    """H8/P0 octant at level 1 with surface_refinement 2 (992 cells; 8 cells along the
    meridian from the pole to 45 degrees) against the Q4/P0 quarter disk at level 1 with
    surface_refinement 2 (8 cells from the pole to 45 degrees, its arc nodes at the same angles
    as the octant's meridian nodes): pz, Sz and a within 2 % at -Ez = 0.05, 0.10, ..., 0.30
    (the issue's bound)."""
    cubic = uniaxial({"kind": "sphere3d"}, {"element": "H8", "level": 1,
                                            "surface_refinement": 2})
    axi = uniaxial({"kind": "sphere"}, {"element": "Q4", "level": 1, "surface_refinement": 2})
    dev = deviations(cubic, axi)
    for key, d in dev.items():
        print(key, " ".join(f"{x:+.4f}" for x in d))
    for key, d in dev.items():
        assert np.abs(d).max() <= TOL, f"{key}: deviations {np.round(d, 4)}"
