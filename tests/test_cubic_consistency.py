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


# Measured (this test, 2026-12-16): the deviations at -Ez = 0.05 ... 0.30 are
# pz -7.4 +4.3 -6.5 -7.4 -1.6 +0.2 %, Sz -8.0 +10.1 -0.6 -0.2 +5.9 +6.0 %, a -0.2 +2.8 +2.8
# +3.5 +3.4 +2.8 %: the node-by-node growth of the contact (a step in Sz of up to 60 % when a
# node touches, docs/theory.md section 9) at 8 cells along the meridian, in both cells at
# different strains. The axisymmetric cell itself moves by up to 30 % (pz), 25 % (Sz) and 8 %
# (a) between levels 1 and 3. 2 % needs meshes past that saw-tooth in both cells (the octant
# at level 3 or more: 16384 cells and more), beyond what this machine runs (level 2, 2048
# cells, costs about 3 s of CPU per factorisation).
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
