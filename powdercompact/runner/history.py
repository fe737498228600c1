"""The History of a run: history.csv's columns, stage numbers and run.json's info."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from powdercompact.io.history import read_history
from powdercompact.io.runinfo import read_run_json


@dataclass
class History:
    """What a run produced: ``columns`` (history.csv's columns as arrays) and ``info`` (run.json's
    status, wall time, counts and stage summaries). ``stages`` is the 1-based stage number of each
    row; ``out_dir`` is where the files went (None: nothing was written)."""

    columns: dict[str, np.ndarray]
    stages: np.ndarray
    info: dict = field(default_factory=dict)
    out_dir: Path | None = None

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def __len__(self) -> int:
        return len(self.stages)

    @property
    def status(self) -> str:
        return self.info.get("status", "")

    def stage(self, number: int) -> dict[str, np.ndarray]:
        """The rows of (1-based) stage ``number``."""
        mask = self.stages == number
        return {k: v[mask] for k, v in self.columns.items()}


def load_history(directory) -> History:
    """The History of a run from its folder (history.csv, or the .part of a failed run, and
    run.json); ``stages`` is rebuilt from run.json's per-stage increment counts."""

    directory = Path(directory)
    info = read_run_json(directory / "run.json")
    path = directory / "history.csv"
    if not path.exists():
        path = directory / "history.csv.part"
    columns = (read_history(path) if path.exists()
               else {c: np.zeros(0) for c in info.get("history_columns", [])})
    n = len(next(iter(columns.values()))) if columns else 0
    stages = np.concatenate([np.full(int(s.get("increments", 0)), int(s["stage"]), np.int64)
                             for s in info.get("stages", [])] or [np.zeros(0, np.int64)])
    if len(stages) != n:  # a run killed mid-stage: its rows after the last summary
        last = int(stages[-1]) + 1 if len(stages) else 1
        stages = np.concatenate([stages[:n], np.full(max(n - len(stages), 0), last, np.int64)])
    return History(columns, stages, info, directory)
