"""history.csv: one row per converged increment, readable while the run goes on.

Rows are streamed to ``history.csv.part`` and flushed one by one, so a long run can be watched
(``tail -f``) and a killed one keeps what it had done. Only a run that closes with success
renames the file to ``history.csv``: a file of that name is always a complete history.
Floats are written with ``repr`` (the shortest text that reads back to the same double), so
``read_history`` returns exactly the numbers the solver produced.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from powdercompact.io.atomic import create_new

# The columns and the wall approaches; lengths over R0, stresses over sigma_y, areas over
# A0 = 4 pi R0^2. docs/scene.md ("history.csv") gives the formula of each column.
HISTORY_COLUMNS = (
    "step", "Ez", "Er", "density", "dV_V0", "H_R0", "R_R0", "delta_z_R0", "delta_r_R0", "a_R0",
    "b_R0",
    "pz_sy", "pr_sy", "Fz_syR02", "Fr_syR02",
    "Sz_sy", "Sr_sy", "Sm_sy", "S_sy", "Az_A0", "Ar_A0", "As", "Asurf_A0", "Afree_A0",
    "psi_free", "newton_iterations",
    "attempts", "newton_runs", "factorisations", "evaluations",
)
# The cubic cell's per-axis columns (section "3d"), written after As: strains, approaches of
# the x and y walls, stresses, pressures, the forces on the x and y walls, patch areas.
SOLID_COLUMNS = ("Ex", "Ey", "delta_x_R0", "delta_y_R0", "Sx_sy", "Sy_sy", "px_sy", "py_sy",
                 "Fx_syR02", "Fy_syR02", "Ax_A0", "Ay_A0")
# The BCC and FCC cells' columns per contact family (1 nearest, 2 second neighbours): contacts
# touching per particle, one contact's equivalent radius, mean pressure, the family's area per
# particle over A0, the pressure's asymmetry about the line of centres (docs/theory.md 11).
# Then one contact's overlap (R0 - |c|/2, the mean over the family's planes: negative is a gap)
# and normal force F/(sigma_y R0^2) (the mean over its touching contacts).
LATTICE_COLUMNS = tuple(f"{q}{i}{s}" for i in (1, 2)
                        for q, s in (("n", ""), ("a", "_R0"), ("p", "_sy"), ("A", "_A0"),
                                     ("m", ""), ("delta", "_R0"), ("F", "_syR02")))
# A wall with friction's columns (measures_2d.FRICTION_COLUMNS: T / F, the largest slip over R0)
# and the frictional dissipation over sigma_y V0, only in a run with friction.
FRICTION_COLUMNS = ("Tz_Fz", "Tr_Fr", "slipz_R0", "slipr_R0", "Wf_syV0")
_AT = HISTORY_COLUMNS.index("newton_iterations")
ALL_COLUMNS = (HISTORY_COLUMNS[:_AT] + SOLID_COLUMNS + LATTICE_COLUMNS + FRICTION_COLUMNS
               + HISTORY_COLUMNS[_AT:])
# The solver's counters (solver.counters) per increment, rejected attempts included.
COUNTER_COLUMNS = ("attempts", "newton_runs", "factorisations", "evaluations")
INTEGER_COLUMNS = frozenset({"step", "newton_iterations", *COUNTER_COLUMNS})


class HistoryMismatch(ValueError):
    """A history.csv.part that does not hold the rows a restart checkpoint says were written."""


def _part(path: Path) -> Path:
    return path.with_name(path.name + ".part")


class HistoryWriter:
    """Write ``columns`` (a subset of ALL_COLUMNS, kept in that order) row by row.

    Use as a context manager, or call ``close(success=...)`` yourself; leaving the block
    through an exception closes it unsuccessfully.
    """

    def __init__(self, path: str | os.PathLike, columns: Iterable[str], *,
                 keep_rows: int | None = None):
        """``keep_rows``: continue the existing .part after its first ``keep_rows`` rows (a
        run restarted from a checkpoint; later rows, written after it, are dropped). The kept
        rows are in ``kept`` (column arrays)."""
        columns = list(columns)
        unknown = [c for c in columns if c not in ALL_COLUMNS]
        if unknown or not columns:
            raise ValueError(f"history columns must be a non-empty subset of "
                             f"{', '.join(ALL_COLUMNS)}; unknown: {', '.join(unknown)}")
        self.columns = tuple(c for c in ALL_COLUMNS if c in columns)
        self.path = Path(path)
        self.part = _part(self.path)
        self.rows = 0
        self.kept: dict[str, np.ndarray] = {}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # A complete history.csv of an earlier run must not sit beside this run's files.
        self.path.unlink(missing_ok=True)
        if keep_rows is not None:
            self._fh = self._reopen(int(keep_rows))
            return
        self._fh = create_new(self.part, "w", encoding="utf-8", newline="")  # never via a link
        self._write_line(self.columns)

    def _reopen(self, keep: int):
        """The .part cut after its header and ``keep`` rows, open for appending."""
        try:
            fd = os.open(self.part, os.O_RDWR | os.O_NOFOLLOW | os.O_CLOEXEC)
        except FileNotFoundError:
            raise HistoryMismatch(f"{self.part}: missing; the run cannot continue") from None
        except OSError as exc:
            raise HistoryMismatch(f"{self.part}: cannot be reopened ({exc.strerror})") from None
        with open(fd, "rb", closefd=False) as fh:
            lines = fh.read().split(b"\n")[:-1]  # complete lines only
        header = ",".join(self.columns).encode()
        if not lines or lines[0] != header or len(lines) - 1 < keep:
            os.close(fd)
            found = "no header" if not lines else (
                "another header" if lines[0] != header else f"{len(lines) - 1} rows")
            raise HistoryMismatch(f"{self.part}: {found}; the checkpoint needs its first {keep} "
                                  "rows")
        body = b"".join(line + b"\n" for line in lines[: keep + 1])
        os.ftruncate(fd, len(body))
        os.lseek(fd, len(body), os.SEEK_SET)
        self.kept = _parse([ln.decode() for ln in lines[: keep + 1]], self.part)
        self.rows = keep
        return open(fd, "w", encoding="utf-8", newline="")

    def write(self, row: Mapping[str, float]) -> None:
        """Append one converged increment; ``row`` must hold exactly this writer's columns."""
        if self._fh is None:
            raise ValueError(f"history {self.path} is closed")
        missing = [c for c in self.columns if c not in row]
        extra = [c for c in row if c not in self.columns]
        if missing or extra:
            raise ValueError(f"history row: missing {missing}, unexpected {extra}")
        self._write_line(_format(c, row[c]) for c in self.columns)
        self.rows += 1

    def close(self, success: bool) -> Path:
        """Close the file; on success rename it to its final name. Returns where it is."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None
            if success:
                os.replace(self.part, self.path)
        return self.path if success else self.part

    def _write_line(self, fields: Iterable[str]) -> None:
        try:
            self._fh.write(",".join(fields) + "\n")
            self._fh.flush()
        except OSError as exc:  # a full disk: say which file
            exc.filename = exc.filename or str(self.part)
            raise

    def __enter__(self) -> HistoryWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(success=exc_type is None)


def _format(column: str, value: float) -> str:
    if column in INTEGER_COLUMNS:
        if float(value) != int(value):
            raise ValueError(f"history column {column} takes integers (got {value!r})")
        return str(int(value))
    return repr(float(value))  # float() first: repr(np.float64) is not a number in numpy 2


def read_history(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Columns of a history file (history.csv or a .part left by a failed run) as arrays.

    A last row cut short by a kill is dropped.
    step and newton_iterations come back as int64, everything else as float64.
    """
    text = Path(path).read_text(encoding="utf-8")
    lines = text.splitlines()
    if lines and not text.endswith("\n"):
        lines.pop()  # a row cut short when a run was killed mid-write
    return _parse(lines, path)


def _parse(lines: list[str], path) -> dict[str, np.ndarray]:
    if not lines:
        raise ValueError(f"{path}: empty history file (no header)")
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:] if line.strip()]
    bad = [i for i, r in enumerate(rows, 2) if len(r) != len(header)]
    if bad:
        raise ValueError(f"{path}: line {bad[0]} has the wrong number of fields")
    table = list(zip(*rows, strict=True)) if rows else [()] * len(header)
    return {
        name: np.array([int(x) for x in col] if name in INTEGER_COLUMNS else
                       [float(x) for x in col],
                       dtype=np.int64 if name in INTEGER_COLUMNS else np.float64)
        for name, col in zip(header, table, strict=True)
    }
