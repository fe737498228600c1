"""Drawing a figure: the axes, the title, the legend, the PNG and the CSV beside it."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from powdercompact.io.atomic import atomic_open, atomic_path
from powdercompact.paper.figures.colours import path_colour, path_key
from powdercompact.paper.figures.common import CSV_COLUMNS, Curve, FigureResult

# -- drawing -------------------------------------------------------------------------------------

def _new_axes():
    # lazy: matplotlib loads only when a figure is drawn
    import matplotlib

    matplotlib.use("Agg")
    # lazy: matplotlib loads only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8))
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def _title(title: str, missing: Sequence[str]) -> str:
    if not missing:
        return title
    return f"{title}\n[missing: {'; '.join(missing)}]"


def _write_csv(path: Path, header: Sequence[str], curves: Sequence[Curve]) -> None:
    with atomic_open(path, newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        extra = header[3:]
        for c in curves:
            for i in range(len(c.x)):
                more = [repr(float(c.extra[k][i])) if k in c.extra else "nan" for k in extra]
                writer.writerow([c.label, repr(float(c.x[i])), repr(float(c.y[i])), *more])


def draw(png, name: str, title: str, xlabel: str, ylabel: str, curves: Sequence[Curve],
         missing: Sequence[str], caption: str, note: str | None = None,
         decorate=None) -> FigureResult:
    """Plot ``curves`` into ``png`` and write the CSV beside it; the common end of every figure.

    ``decorate(ax)`` adds what is not a data curve (reference lines, arrows).
    """
    png = Path(png)
    fig, ax = _new_axes()
    banded, series = False, {}
    for c in curves:
        style = dict(c.style)
        if c.path is not None:  # an FE curve: its path's colour, whatever the style said
            style["color"] = path_colour(c.path)
        (line,) = ax.plot(c.x, c.y, label=c.label, **style)
        series[c.label] = (None if c.path is None else path_key(c.path),
                           _hex(line.get_color()))
        if c.band is not None:
            ax.fill_between(c.x, c.y - c.band, c.y + c.band, color=line.get_color(),
                            alpha=0.2, lw=0)
            banded = True
    if banded:  # what the shading is, once per figure
        note = (note + "; " if note else "") + "shaded: estimated discretisation error"
    if decorate is not None:
        decorate(ax)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(_title(title, missing), fontsize=9)
    ax.grid(True, alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if note:
        handles.append(ax.plot([], [], " ")[0])
        labels.append(note)
    if len(handles) > 5:  # many lines: beside the axes, off the data
        fig.set_size_inches(9.6, 4.8)
        ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1))
    elif handles:
        ax.legend(handles, labels, fontsize=7, loc="best")
    if not curves:
        ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center")
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=120)
    csv_path = png.with_suffix(".csv")
    _write_csv(csv_path, CSV_COLUMNS[name], curves)
    return FigureResult(name, png, csv_path, caption, list(missing), series)


def _hex(colour) -> str:
    # lazy: matplotlib loads only when a figure is drawn
    from matplotlib.colors import to_hex

    return to_hex(colour)


def _need(cols, label: str, missing: list[str], keys: Sequence[str] = ()) -> bool:
    """True if ``cols`` has the keys; else note ``label`` as missing."""
    if cols is None or any(k not in cols for k in keys):
        missing.append(label)
        return False
    return True


def _hline(value: float, label: str, **style):
    def decorate(ax):
        ax.axhline(value, color="grey", lw=0.8, label=label, **style)
    return decorate
