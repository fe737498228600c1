"""One colour per load path in every figure (powdercompact/paper/figures/colours.py).

All 18 data figures are drawn from the synthetic histories of tests/test_paper.py; the colour
each series was drawn in is read back from matplotlib's lines (FigureResult.series), so a
figure that sets its own colour for a path fails here. The figures are drawn once for the
module, without laying out or saving the PNGs (what costs the time; test_paper.py checks the
PNGs), so the tests take about 2 s.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_paper import _cylinder, _path, _surface, _uniaxial

from powdercompact.paper import reproduce as paper
from powdercompact.paper.figures import colours as C


@pytest.fixture(scope="module")
def figs(tmp_path_factory):
    from matplotlib.figure import Figure

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Figure, "savefig", lambda self, fname, **kw: open(fname, "wb").close())
        mp.setattr(Figure, "tight_layout", lambda self, **kw: None)
        return _all_figures(tmp_path_factory.mktemp("colours"))


def _all_figures(tmp_path):
    roles = {"uniaxial": _uniaxial(), "cylinder": _cylinder(),
             "isostatic": _path(1.25, 1.90, 0.11), "closed_die": _path(1.5, 1.65, 0.30)}
    paths = {1.0: _path(1.0, 2.0, 0.05), 1.1: _path(1.1, 2.0, 0.05),
             1.25: roles["isostatic"], 1.35: _path(1.35, 1.8, 0.2), 1.5: roles["closed_die"]}
    surfaces = {(k, d): _surface(k, d, 0.4 + 0.2 * d) for k in ("isostatic", "closed_die")
                for d in (0.7, 0.8, 0.9)}
    iso = {0.7: np.array([[0.2, 0.1], [0.25, -0.05]]), 0.8: np.array([[0.5, 0.2]]),
           0.95: np.array([[1.5, 0.2], [1.6, 0.1]])}
    return paper.make_figures(tmp_path, roles, paths, surfaces, iso, paper.plan(quick=False))


def test_each_path_has_one_colour_across_every_figure(figs):
    seen: dict[str, set] = {}
    where: dict[str, set] = {}
    for f in figs:
        for path, colour in f.series.values():
            if path is not None:
                seen.setdefault(path, set()).add(colour)
                where.setdefault(path, set()).add(f.name)
    # every path of the paper is drawn (psi = pi keeps Ez = 0 and has no curve against Ez in
    # Figs. 10-11), each in exactly the colour of the mapping
    assert set(seen) == {"uniaxial", "cylinder", "psi1.1", "psi1.25", "psi1.35", "psi1.5"}
    for path, colours in seen.items():
        assert colours == {C.PATH_COLOURS[path]}, (path, colours)
    # the isostatic path is the same green in the densification, path and yield figures
    assert {"fig7", "fig8a", "fig8b", "fig10a", "fig11b", "fig14", "fig15a",
            "fig16a"} <= where["psi1.25"]
    assert {"fig7", "fig10a", "fig14", "fig16b"} <= where["psi1.5"]
    assert {"fig4a", "fig4b", "fig6a_sphere", "fig6a_cylinder", "fig6b"} <= where["uniaxial"]


def test_no_comparator_or_untagged_series_takes_a_path_colour(figs):
    path_colours = set(C.PATH_COLOURS.values())
    for f in figs:
        for label, (path, colour) in f.series.items():
            if path is None:
                assert colour not in path_colours, (f.name, label, colour)
            else:
                assert label.startswith(("FE", "psi")), (f.name, label)


def test_the_mapping_is_one_to_one_and_names_paths_both_ways():
    assert len(set(C.PATH_COLOURS.values())) == len(C.PATH_COLOURS)
    assert C.path_colour("isostatic") == C.path_colour(1.25) == C.PATH_COLOURS["psi1.25"]
    assert C.path_colour("closed_die") == C.path_colour("closed die") == C.path_colour(1.5)
    assert C.path_key(1.1) == "psi1.1" and C.path_key(1.0) == "psi1"
    assert set(C.MODEL_COLOURS.values()).isdisjoint(C.PATH_COLOURS.values())
    # a psi/pi outside the paper's five has one colour too, the same on every call
    assert C.path_colour(1.2) == C.path_colour(1.2000000001)
    with pytest.raises(ValueError, match="unknown load path 'shear'"):
        C.path_key("shear")
    with pytest.raises(ValueError, match="finite"):
        C.path_key(float("nan"))


def test_given_every_run_no_figure_lists_missing_data(figs):
    """With every path, both precompacts at 0.7, 0.8, 0.9 and the three isodensities, all 18
    figures are complete (the slow quick run checks the same on real runs)."""
    assert len(figs) == 18
    assert {f.name: f.missing for f in figs if f.missing} == {}
