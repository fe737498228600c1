"""The reproduction of Ogbonna and Fleck (1995): the paper's runs, figures and report.

:func:`run_paper` (the ``powdercompact paper`` command) builds every run the figures and the
paper's stated numbers need on the study API of :mod:`powdercompact.studies`, draws the figures
(:mod:`powdercompact.paper.figures`), the Fig. 5 pictures (:mod:`powdercompact.paper.fig5`) and
the slip-line block solution of Fig. 6b (:mod:`powdercompact.paper.slipline`), and writes the
validation report (:mod:`powdercompact.paper.report`). Nothing in the study API imports it.
"""

from __future__ import annotations


def run_paper(out, quick: bool = False, fresh: bool = False, scheduler=None):
    """Every figure and number of the paper into ``out`` (see :mod:`.reproduce`)."""
    # lazy: importing the package does not load the paper's runs
    from powdercompact.paper.reproduce import run_paper as run

    return run(out, quick=quick, fresh=fresh, scheduler=scheduler)


__all__ = ["run_paper"]
