"""The paper's Fig. 5: the particle's shape and its effective plastic strain.

- fig5a.png: outlines of the quadrant under uniaxial compression at several strains Ez;
- fig5b.png: effective plastic strain contours, uniaxial compression, Ez = -0.025;
- fig5c.png: the same for isostatic straining (Er = Ez) at Ez = -0.025.

Elastic-perfectly-plastic J2 (E / sigma_y = 1000, nu = 0.3) at finite strain on the
quarter-disk mesh. Each run is driven stage by stage to each target strain, so every frame lies
exactly at its Ez; a :class:`~powdercompact.observers.vtk.VtkObserver` writes the frames
(``uniaxial/section.pvd``, ``isostatic/section.pvd`` under ``out_dir``) and the pictures are
rendered from them. ``quick=True`` keeps to level <= 1 and Ez >= -0.1 (seconds, for tests).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import Driver
from powdercompact.io.vtk_frames import read_frame
from powdercompact.loadpaths import Isostatic, Uniaxial, stop_rule
from powdercompact.materials import J2
from powdercompact.mesh.quarter_disk import QuarterDisk
from powdercompact.observers.vtk import VtkObserver
from powdercompact.render import render_frame, render_shapes
from powdercompact.scene import VTK_FIELDS

log = logging.getLogger(__name__)

UNIAXIAL_EZ = (-0.025, -0.1, -0.3, -0.5)
QUICK_EZ = (-0.025, -0.1)
ISOSTATIC_EZ = -0.025
FIELDS = tuple(f for f in VTK_FIELDS if f != "displacement")


def compress(directory, path, walls, targets, level: int):
    """Run ``path`` on a fresh model through the Ez ``targets``; the section frames (list)."""
    model = UnitCellModel(QuarterDisk(level=level), J2(E=1000, nu=0.3, sigma_y=1), walls=walls)
    observer = VtkObserver(directory, at_Ez=targets, fields=FIELDS)
    driver = Driver(model, observers=[observer])
    for target in sorted(targets, reverse=True):
        log.info("%s: to Ez = %g", path.describe(), target)
        driver.run(path, stop_rule(to_Ez=target))
    observer.close()
    return [read_frame(p) for _, p in observer.frames]


def _label(frame) -> str:
    return f"Ez = {-frame.time:.3g}"


def fig5(out_dir: str | os.PathLike, level: int = 3, quick: bool = False) -> list[Path]:
    """Run both compactions, write their frames under ``out_dir`` and the three PNGs; return
    the paths [fig5a.png, fig5b.png, fig5c.png]."""
    out = Path(out_dir)
    if quick:
        level = min(level, 1)
    targets = QUICK_EZ if quick else UNIAXIAL_EZ
    uni = compress(out / "uniaxial", Uniaxial(), ("top",), targets, level)
    iso = compress(out / "isostatic", Isostatic(), ("top", "lateral"), (ISOSTATIC_EZ,), level)
    first = next(f for f in uni if abs(-f.time - ISOSTATIC_EZ) < 1e-9)
    return [
        render_shapes(uni, out / "fig5a.png", labels=[_label(f) for f in uni]),
        render_frame(
            first,
            out / "fig5b.png",
            field="eff_plastic_strain",
            title=f"Fig. 5b  uniaxial, {_label(first)}: effective plastic strain",
        ),
        render_frame(
            iso[0],
            out / "fig5c.png",
            field="eff_plastic_strain",
            title=f"Fig. 5c  isostatic, {_label(iso[0])}: effective plastic strain",
        ),
    ]


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir")
    parser.add_argument("--level", type=int, default=2)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO)
    for png in fig5(args.out_dir, level=args.level, quick=args.quick):
        print(png)
