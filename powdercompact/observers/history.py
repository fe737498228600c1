"""History rows: one per converged increment, in memory and (optionally) in history.csv.

Which columns a run writes depends on its walls and its section (docs/scene.md, "history.csv":
the columns that apply); :func:`history_columns` is the one place that decides:

- ``step``, ``Ez``, ``Er``, ``density``, ``dV_V0`` (the particle's volume change,
  :func:`volume_change`), ``H_R0``, ``R_R0``, ``Sz_sy``, ``newton_iterations`` and
  the counters ``attempts``, ``newton_runs``, ``factorisations``, ``evaluations`` are always
  written. ``newton_iterations`` counts the linear solves of the accepted attempt (over its
  Newton runs); the counters cover every attempt of the increment, rejected ones included
  (solver.counters). Without a lateral wall (uniaxial, Sr = 0) R is the mid-section radius (the
  r of the surface point at z = 0); without a top wall (radial, Sz = 0) H is the height of the
  pole.
- The top contact ``a_R0``, ``pz_sy`` (and, axisymmetric, ``Az_A0``) and the top wall's
  approach ``delta_z_R0`` = 1 - H/R0 only with a top wall; the lateral contact ``b_R0``,
  ``pr_sy`` (and ``Ar_A0``) and the lateral wall's approach ``delta_r_R0`` = 1 - R/R0 only with
  a lateral wall. The approach is the overlap per wall that DEM contact laws take (the wall
  moved by delta from first touch, the sphere's radius R0).
- Each wall's normal force ``Fz_syR02`` (top), ``Fr_syR02`` (the whole lateral band) and, in
  the cubic cell, ``Fx_syR02``, ``Fy_syR02`` with the approaches ``delta_x_R0``,
  ``delta_y_R0`` = 1 - L_k/R0, only with that wall (F / (sigma_y R0^2): not in plane strain,
  whose forces are per unit thickness).
- Axisymmetric runs always write ``Sr_sy``, ``Sm_sy``, ``S_sy`` and ``As``: a missing wall
  carries no load, so its macroscopic stress is exactly 0 by definition (Sr = 0 in uniaxial
  compression, Sz = 0 in radial compression) and Sm, S, As follow from the other wall alone;
  and the free surface ``Asurf_A0``, ``Afree_A0``, ``psi_free`` (measures_2d.free_surface).
- A wall with friction (``[walls.<label>] friction``) adds its tangential over normal force
  ``Tz_Fz`` (top) / ``Tr_Fr`` (lateral), its largest accumulated slip ``slipz_R0`` /
  ``slipr_R0``, and the frictional dissipation ``Wf_syV0`` (measures_2d.friction_measures); a
  frictionless run writes exactly the columns it wrote before friction existed.
- Plane strain (the cylinder of section 4.1) has stresses per unit thickness for the top wall
  only (``pz_sy``, ``Sz_sy``); the measures define no pr, Sr, Sm, S or contact areas there, so
  those columns are not written.

Density: the measures' (powdercompact.cells.measures_2d.measures), the meshed particle's volume
over the cell's: fill (2/3) R0^3 / (R^2 H) for the sphere, the area fraction fill pi R0^2 /
(4 R H) for a plane-strain cylinder (docs/theory.md, "Density of the discretised particle").

``pz_sy`` / ``pr_sy`` are NaN while the contact has no extent (a = 0 or b = 0).
"""

from __future__ import annotations

import math
import os

import numpy as np

from powdercompact.cells.measures_2d import (
    DISSIPATION_COLUMN,
    FRICTION_COLUMNS,
    SECTIONS,
    WALL_COLUMNS,
)
from powdercompact.io.history import (
    ALL_COLUMNS,
    COUNTER_COLUMNS,
    INTEGER_COLUMNS,
    LATTICE_COLUMNS,
    HistoryWriter,
)
from powdercompact.observers.fields import deformation_gradient

ALWAYS = ("step", "Ez", "Er", "density", "dV_V0", "H_R0", "R_R0", "Sz_sy",
          "newton_iterations", *COUNTER_COLUMNS)
# Columns computed from the measures: the approach of each wall from first touch, over R0.
# The cubic cell's x and y walls: L_k = R0 e^(E_k).
DERIVED = {"delta_z_R0": lambda m: 1.0 - float(m["H_R0"]),
           "delta_r_R0": lambda m: 1.0 - float(m["R_R0"]),
           "delta_x_R0": lambda m: 1.0 - math.exp(float(m["Ex"])),
           "delta_y_R0": lambda m: 1.0 - math.exp(float(m["Ey"]))}
AXISYMMETRIC_ONLY = ("Sr_sy", "Sm_sy", "S_sy", "As")
# the free surface of the deformed particle (measures_2d.free_surface; the simple cubic cell's
# measures_3d.free_surface_3d): not in plane strain, nor the BCC and FCC cells
FREE_SURFACE = ("Asurf_A0", "Afree_A0", "psi_free")
# the cubic cell (section "3d") adds its lateral strains and the stresses on x and y
SOLID_ALWAYS = (*AXISYMMETRIC_ONLY, "Ex", "Ey", "Sx_sy", "Sy_sy")


ZERO_WITHOUT_WALL = ("Sr_sy", "Sz_sy", "Sx_sy", "Sy_sy")


def history_columns(walls, section: str, array: str | None = None,
                    friction=()) -> tuple[str, ...]:
    """The history columns a run with these walls and this section writes (docs/scene.md
    order); a BCC or FCC cell (``array``) writes its contact families instead of walls;
    ``friction``: the labels of the walls with friction (their columns, and the dissipation)."""
    if section not in (*SECTIONS, "3d"):
        raise ValueError(f"unknown section {section!r}; allowed: {', '.join(SECTIONS)}, 3d")
    if array in ("bcc", "fcc"):
        cols = {*ALWAYS, *SOLID_ALWAYS, *LATTICE_COLUMNS}
        return tuple(c for c in ALL_COLUMNS if c in cols)
    cols = set(ALWAYS)
    for w in walls:
        cols.update(WALL_COLUMNS[w][section])
    for w in friction:
        if w in walls:
            cols.update((*FRICTION_COLUMNS[w], DISSIPATION_COLUMN))
    if section == "axisymmetric":
        cols.update(AXISYMMETRIC_ONLY, FREE_SURFACE)
    if section == "3d":
        cols.update(SOLID_ALWAYS, FREE_SURFACE)
    return tuple(c for c in ALL_COLUMNS if c in cols)


def volume_change(inc) -> float:
    """The particle's volume change over its meshed volume, sum (J - 1) dV / sum dV (the
    deformed mesh's volume, exact for straight-sided cells; sum tr(H) dV at small strain)."""
    dV = inc.model.system.geom.dV
    if inc.model.system.kinematics.finite:
        change = np.linalg.det(deformation_gradient(inc)) - 1.0
    else:
        change = np.trace(inc.model.system.gradient(inc.cell.u), axis1=-2, axis2=-1)
    return float((change * dV).sum() / dV.sum())


def history_row(inc, columns) -> dict[str, float]:
    """The values of ``columns`` at one converged increment."""
    m = inc.measures
    row = {}
    for c in columns:
        if c == "step":
            row[c] = int(inc.cell.step)
        elif c == "newton_iterations":
            row[c] = int(inc.iterations)
        elif c in COUNTER_COLUMNS:
            row[c] = int(getattr(inc.counts, c))
        elif c in DERIVED:
            row[c] = DERIVED[c](m)
        elif c == "dV_V0":
            row[c] = volume_change(inc)
        else:
            row[c] = float(m.get(c, 0.0 if c in ZERO_WITHOUT_WALL else math.nan))
    return row


class HistoryObserver:
    """Collect one row per increment; stream them to ``path`` (history.csv) when it is given.

    The file is written through :class:`~powdercompact.io.history.HistoryWriter`: rows go to
    ``history.csv.part`` and only ``close(success=True)`` renames it to ``history.csv``.
    ``stages`` records the (1-based) stage number of each row, from the cell's stage counter.
    """

    def __init__(self, columns, path: str | os.PathLike | None = None, *,
                 keep_rows: int | None = None, row_stages=()):
        """``keep_rows`` (a restarted run): continue the existing ``history.csv.part`` after
        its first ``keep_rows`` rows (whose stage numbers are ``row_stages``)."""
        self.columns = tuple(c for c in ALL_COLUMNS if c in set(columns))
        self.rows: dict[str, list] = {c: [] for c in self.columns}
        self.stages: list[int] = []
        self.writer = None
        if path is not None:
            self.writer = HistoryWriter(path, self.columns, keep_rows=keep_rows)
        if keep_rows is not None and self.writer is not None:  # without a file: new rows only
            self.stages = [int(s) for s in row_stages][:keep_rows]
            for c, values in self.writer.kept.items():
                self.rows[c] = values.tolist()

    def __call__(self, inc) -> None:
        row = history_row(inc, self.columns)
        if self.writer is not None:
            self.writer.write(row)
        for c, v in row.items():
            self.rows[c].append(v)
        self.stages.append(int(inc.cell.stage) + 1)

    def __len__(self) -> int:
        return len(self.stages)

    def arrays(self) -> dict[str, np.ndarray]:
        """The columns as arrays: int64 for step and the counts, float64 otherwise."""
        return {c: np.array(v, dtype=np.int64 if c in INTEGER_COLUMNS else np.float64)
                for c, v in self.rows.items()}

    def close(self, success: bool):
        """Close the file (renamed to history.csv on success); returns its path, or None."""
        if self.writer is None:
            return None
        return self.writer.close(success)
