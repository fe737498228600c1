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


# Measured (this test, 2026-12-16, after main's contact-event location): the deviations at
# -Ez = 0.05 ... 0.30 are pz -7.4 +4.3 -6.5 -7.4 -1.6 +0.2 %, Sz -8.0 +10.1 -0.6 -0.2 +5.9
# +6.0 %, a -0.2 +3.1 +2.8 +3.5 +3.4 +2.8 %: the node-by-node growth of the contact (a step in
# Sz of up to 60 % when a node touches, docs/theory.md section 9) at 8 cells along the meridian,
# in both cells at different strains. One level finer in both (the octant at level 2, 2048
# cells, 6744 unknowns: 540 s CPU to Ez = -0.3 with the supernodal Cholesky and the compiled 3D
# kernels, docs/performance.md "The 3D cell"; measured on 21f5177) the deviations are pz +3.9
# +4.5 -4.0 +2.4 -7.9 -4.1 %, Sz +7.6 +5.7 -1.2 +4.4 -7.2 -1.6 %, a +1.4 +0.6 +1.4 +1.0 +0.4
# +1.2 %: a is within 2 % there, pz and Sz are not. Against the axisymmetric cell with its own
# saw-tooth reduced (level 2, [mesh] surface_refinement = 4) the octant at level 2 gives pz
# -9.4 ... +6.2 %, Sz -6.2 ... +1.2 %, a -3.0 ... +1.9 %: the octant's own saw-tooth (its
# surface cells at the pole are 8 along the meridian at level 2) is now the larger one. 2 %
# needs the octant refined towards the pole contact (surface cells about 4x finer, as the
# axisymmetric surface_refinement = 4) or level 3 (16384 cells, about 50 000 unknowns: about
# 8x the level-2 cost per iteration, 1-2 hours of CPU here). The test stays at level 1 (80 s).
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="not met at affordable meshes: pz 7.4 %, Sz 10.1 %, "
                                       "a 3.5 % at level 1 (see the comment above)")
def test_uniaxial_cubic_cell_matches_the_axisymmetric_cell():
    """H8/P0 octant at level 1 (256 cells; the meridian from the pole to the equator crossed
    by 8 cells) against the Q4/P0 quarter disk at level 1 (8 cells along its arc): pz, Sz and
    a within 2 % at -Ez = 0.05, 0.10, ..., 0.30 (the issue's bound)."""
    cubic = uniaxial({"kind": "sphere3d"}, {"element": "H8", "level": 1})
    axi = uniaxial({"kind": "sphere"}, {"element": "Q4", "level": 1})
    dev = deviations(cubic, axi)
    for key, d in dev.items():
        print(key, " ".join(f"{x:+.4f}" for x in d))
    for key, d in dev.items():
        assert np.abs(d).max() <= TOL, f"{key}: deviations {np.round(d, 4)}"
