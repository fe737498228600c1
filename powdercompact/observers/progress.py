"""Progress of a run: a tqdm bar on stderr (when asked for) and one INFO log line per stage.

The bar of a strain-driven stage runs over its control span (the length of the path in
(Er, Ez), from the stop rule; an upper bound when the stop is a load or a density the path
alone cannot place) and shows Ez, density and pz / sigma_y; an unload stage counts increments.
With ``enabled=False`` nothing is drawn; the log lines are written either way (the CLI shows
INFO unless --quiet).
"""

from __future__ import annotations

import logging
import math
import sys
import time

log = logging.getLogger("powdercompact.run")


class Progress:
    """Observer (``__call__(inc)``) and Driver progress callback (:meth:`advance`) in one."""

    def __init__(self, enabled: bool = False, stream=None):
        self.enabled = bool(enabled)
        self.stream = stream
        self.bar = None
        self.label = ""
        self._start = 0.0
        self._counts = (0, 0, 0)
        self.increments = 0

    # -- stages ---------------------------------------------------------------------------------
    def start_stage(self, number: int, of: int, label: str, span: float | None, driver) -> None:
        """Begin stage ``number`` (1-based) of ``of``; ``span`` is the control total or None."""
        self.close_bar()
        self.label = f"stage {number}/{of} {label}"
        self._start = time.perf_counter()
        self._counts = (self.increments, driver.total_iterations, driver.cutbacks)
        log.info("%s: starting", self.label)
        if self.enabled:
            # lazy: tqdm loads only for a progress bar
            from tqdm import tqdm

            total = span if span is not None and math.isfinite(span) and span > 0 else None
            # Percent of the stage only: the bar's counter is the stepping's internal control,
            # the strains themselves are in the postfix (Ez, density, pz).
            fmt = ("{desc}: {percentage:3.0f}%|{bar}| "
                   "[{elapsed}<{remaining}{postfix}]") if total else None
            self.bar = tqdm(total=total, desc=self.label, file=self.stream or sys.stderr,
                            leave=False, dynamic_ncols=True, bar_format=fmt,
                            unit="inc" if total is None else "")

    def end_stage(self, driver, status: str = "done") -> dict:
        """Close the stage's bar, log one line and return the stage's summary."""
        self.close_bar()
        n0, it0, cb0 = self._counts
        last = driver.last.measures if driver.last is not None else {}
        summary = {
            "increments": self.increments - n0,
            "iterations": driver.total_iterations - it0,
            "cutbacks": driver.cutbacks - cb0,
            "wall_time_s": time.perf_counter() - self._start,
            "end": {k: float(last[k]) for k in ("Ez", "Er", "density", "Sz_sy", "Sr_sy")
                    if k in last},
        }
        end = ", ".join(f"{k} = {v:.4g}" for k, v in summary["end"].items())
        log.info("%s: %s, %d increments, %d Newton iterations, %d cut-backs, %.1f s; %s",
                 self.label, status, summary["increments"], summary["iterations"],
                 summary["cutbacks"], summary["wall_time_s"], end)
        return summary

    # -- events ---------------------------------------------------------------------------------
    def advance(self, t: float) -> None:
        """The Driver's progress callback: control ``t`` of the current stage was reached."""
        if self.bar is not None and self.bar.total:
            self.bar.n = min(abs(float(t)), self.bar.total)

    def __call__(self, inc) -> None:
        self.increments += 1
        if self.bar is None:
            return
        if not self.bar.total:
            self.bar.n += 1
        m = inc.measures
        pz = m.get("pz_sy", math.nan)
        self.bar.set_postfix_str(f"Ez={m['Ez']:.4f} density={m['density']:.4f} "
                                 f"pz={pz:.3g}", refresh=False)
        self.bar.refresh()

    def close_bar(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    close = close_bar
