"""SIGINT and SIGTERM as a clean stop: the run in progress ends as if interrupted from the keyboard.

Inside :func:`stop_on_signals` both signals raise :class:`Interrupted` (a KeyboardInterrupt) in
the main thread, so the runner's clean-up runs: run.json says "interrupted", the converged rows
stay in history.csv.part, a study shuts its worker processes down. Further signals during that
clean-up are ignored (one stop, not a second exception inside the first's handling). The
command then exits 128 + the signal number (130 for SIGINT, 143 for SIGTERM), as a shell does.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

SIGNALS = (signal.SIGINT, signal.SIGTERM)
PR_SET_PDEATHSIG = 1  # linux/prctl.h


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def _stop(signum, frame):
    for s in SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    raise Interrupted(signum)


def interrupt_in(exc: BaseException) -> KeyboardInterrupt | None:
    """The interrupt that ``exc`` is or came from, else None: a signal that lands while compiled
    (numba) code runs raises :class:`Interrupted` inside it, and the dispatcher hands it on as
    a SystemError whose context is the Interrupted."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


@contextmanager
def stop_on_signals():
    """Turn SIGINT and SIGTERM into :class:`Interrupted` for the ``with`` block (main thread)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in SIGNALS}
    for s in SIGNALS:
        signal.signal(s, _stop)
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


def worker_defaults() -> None:
    """For a worker process of a study: SIGTERM kills it at once; SIGINT (a Ctrl-C sent to the
    whole process group) is left to the parent, which stops the workers itself; and on Linux
    the worker gets SIGTERM when its parent dies, even by SIGKILL, so none is left behind."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()


def _die_with_parent() -> None:
    if not sys.platform.startswith("linux"):
        return
    try:
        # lazy: ctypes (prctl) is used on Linux only
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):  # no prctl: the parent's own clean-up still applies
        return
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


def exit_code(exc: BaseException) -> int:
    """128 + the signal number: 130 for SIGINT (and a plain KeyboardInterrupt), 143 for SIGTERM."""
    return 128 + getattr(exc, "signum", int(signal.SIGINT))


def interrupted_message(exc: BaseException, out, command: str = "run") -> str:
    """One line: which signal, and where the partial results are."""
    name = signal.Signals(getattr(exc, "signum", int(signal.SIGINT))).name
    message = f"interrupted by {name}"
    if out is None:
        return message
    if command != "run":
        return message + f"; the runs finished so far are kept in {out} and reused by a rerun"
    if (Path(out) / "run.json").is_file():
        return message + (f"; run.json says \"interrupted\", the converged increments are in "
                          f"{Path(out) / 'history.csv.part'}; --resume continues the run")
    return message + " before the run started"
