"""The History of a run: history.csv's columns, stage numbers and run.json's info."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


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
