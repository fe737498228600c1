"""The quick reproduction: the report's header, the quick-vs-full table, and the whole
quick run with every figure, every series and every number.

The reference table used here is synthetic, with numbers we choose, so the differences are
known in advance: a quick isostatic minimum of 2.2 against a stored full 1.80 is +0.4
(+22.2 %); a quick crossing at 0.759 outside 0.8 +- 0.03 against a full 0.793 within it is
marked "**no** (full run: yes)" beside the number.
"""

from __future__ import annotations

import csv
import json

import pytest

from powdercompact.paper import beyond
from powdercompact.paper import figures as F
from powdercompact.paper import reproduce as paper
from powdercompact.paper.report import full_reference as R
from powdercompact.paper.report import write_report
from powdercompact.paper.report.common import _row


def _rows():
    return [_row("isostatic min pz_bar/sigma_y", "4.3.1", "1.92", "2.200", "+14.6%",
                 "within 5 % of 1.92", False, value=2.2),
            _row("closed-die Ar/Az crossing density", "4.2.1", "0.8", "0.759", "-0.041",
                 "0.8 +- 0.03", False, value=0.759),
            _row("probe plateau strain", "4.4", "6e-4 to 2e-3", "0.0009 to 0.002", "-",
                 "inside 4e-4 to 3e-3", True, value=(9e-4, 2e-3))]


def _reference():
    full = [_row("isostatic min pz_bar/sigma_y", "4.3.1", "1.92", "1.800", "-6.3%", "b",
                 False, value=1.8),
            _row("closed-die Ar/Az crossing density", "4.2.1", "0.8", "0.793", "-0.007", "b",
                 True, value=0.793),
            _row("probe plateau strain", "4.4", "-", "0.00022 to 0.0049", "-", "b", False,
                 value=(2.2e-4, 4.9e-3))]
    return R.full_values_table(full, {"mode": "full", "mesh_level": 3, "mesh": "level 3",
                                      "runs": [{}] * 67, "wall_time_s": 1181.0})


def _report(tmp_path, mode="quick", reference=None):
    info = {"mode": mode, "mesh_level": 1, "mesh": "mesh level 1 (48 elements)",
            "n_directions": 7,
            "wall_time_s": 50.0,
            "runs": [{"name": "a", "status": "completed", "increments": 3, "wall_time_s": 1.0}]}
    return write_report(tmp_path / "report.md", _rows(), [], info, reference).read_text()


def test_quick_report_opens_with_what_it_is_and_the_full_command(tmp_path):
    text = _report(tmp_path, reference=_reference())
    head = text.split("## Where we disagree")[0]
    assert "**Quick reproduction**: mesh level 1 (48 elements)" in head
    assert "7 probe directions per precompact" in head
    assert "not converged" in head and "full run's (level 3, powdercompact" in head
    assert "the largest relative difference is 22% (isostatic min pz_bar/sigma_y)" in head
    # |2.2 - 1.8| / 1.8 = 22.2 % and |0.759 - 0.793| / 0.793 = 4.3 %: median 13.3 %; the
    # plateau strains' references (2.2e-4, 4.9e-3) are near zero and left out
    assert "differ from the full run's by 13% typically (median of 2 values)" in head
    assert "stored in powdercompact/data/paper_full_values.json" in head
    assert "2 of 3 verdicts differ" in head  # the crossing and the plateau strains
    assert "`powdercompact paper --out out/paper`" in head
    assert "Mode: quick; mesh level 1" in text  # the line earlier reports carried


def test_each_quick_number_sits_beside_the_full_runs(tmp_path):
    text = _report(tmp_path, reference=_reference())
    assert ("| quantity | paper (section) | ours | full run (level 3) | quick - full | "
            "difference | bound | within? |") in text
    assert "| isostatic min pz_bar/sigma_y | 1.92 (sec. 4.3.1) | 2.200 | 1.800 | +0.4 (+22.2%) |" \
        in text
    # outside the bound on the quick mesh, inside on the full one: said beside the number
    assert "| 0.8 +- 0.03 | **no** (full run: yes) |" in text
    disagree = text.split("## Where we disagree with the paper")[1].split("## ")[0]
    assert "The full run (level 3) is within the bound (0.793)" in disagree
    assert "isostatic min" in disagree and "The full run (level 3) is within" not in \
        disagree.split("closed-die")[0]
    assert "| +0.00068; -0.0029 |" in text  # plateau strains: absolute, references near 0


def test_full_report_has_no_reference_columns(tmp_path):
    text = _report(tmp_path, mode="full", reference=_reference())
    assert "**Full reproduction**" in text and "quick - full" not in text


def test_full_values_round_trip_and_bad_files(tmp_path):
    table = _reference()
    path, blocked = tmp_path / "full_values.json", tmp_path / "a_file"
    blocked.write_text("")
    assert R.store_full_values(table, [path, blocked / "full_values.json"]) == [path]
    back = R.load_full_values(path)
    assert back["rows"]["closed-die Ar/Az crossing density"] == {
        "ours": "0.793", "value": [0.793], "within": True}
    path.write_text(json.dumps({"format": 99}))
    assert R.load_full_values(path) is None
    assert R.load_full_values(tmp_path / "missing.json") is None


def test_the_package_holds_a_full_run_table_for_every_number():
    """Every row the checks make has an entry in the stored full run (at the full plan's
    level, the sphere's default)."""
    table = R.load_full_values()
    assert table is not None and table["mode"] == "full"
    assert table["mesh_level"] == paper.FULL_LEVEL == 1
    from powdercompact.paper.report import validation_rows

    names = {r["quantity"] for r in validation_rows({}, {})}
    assert names == set(table["rows"])


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick")
    return out, paper.run_paper(out, quick=True).read_text()


PRECOMPACT_SERIES = {f"FE {k} precompact, density {d:g}" for k in ("isostatic", "closed_die")
                     for d in (0.7, 0.8, 0.9)}
# the FE series each figure must hold after a quick run (the paper's curves, every path)
FE_SERIES = {
    "fig4a": {"FE a/R0", "FE H/R0", "FE R/R0"},
    "fig4b": {"FE a/R0", "FE a/H", "Laptev eq. 8 a/R0", "Laptev eq. 8 a/H"},
    "fig6a_sphere": {"FE sphere pz_bar/sigma_y", "FE sphere Sz/sigma_y"},
    "fig6a_cylinder": {"FE cylinder (plane strain) pz_bar/sigma_y", "FE sphere pz_bar/sigma_y"},
    "fig6b": {"FE sphere", "FE cylinder (plane strain)", "slip-line block (Prandtl; Hill 1950)"},
    "fig7": {"FE isostatic", "FE closed die"},
    "fig8a": {f"FE {k} {q}/A0" for k in ("isostatic", "closed die") for q in ("Ar", "Az")},
    "fig8b": {"FE isostatic", "FE closed die"},
    **{f: {f"psi = {p:g} pi" for p in (1.1, 1.25, 1.35, 1.5)}
       for f in ("fig10a", "fig10b", "fig11a", "fig11b")},
    "fig12": {"density 0.7", "density 0.8", "density 0.95"},
    "fig14": {"FE isostatic precompact, density 0.8", "FE closed_die precompact, density 0.8"},
    "fig15a": PRECOMPACT_SERIES, "fig15b": PRECOMPACT_SERIES,
    "fig16a": {s for s in PRECOMPACT_SERIES if "isostatic" in s},
    "fig16b": {s for s in PRECOMPACT_SERIES if "closed_die" in s},
    # the beyond section (paper/beyond.py): every cell the schema accepts, Helle on Sm
    **{name: beyond.series(name) for name in beyond.FIGURES + beyond.FRICTION_YIELD_FIGURES},
}


def _series(csv_path):
    with open(csv_path, newline="", encoding="utf-8") as fh:
        return {row[0] for row in list(csv.reader(fh))[1:]}


def test_quick_run_makes_every_figure_series_and_number(quick_run):
    """Every figure with every series (a figure naming missing data fails), every number
    checked, each beside the full run's. In the default run: the quick reproduction takes about
    45 s of CPU on the compiled core (docs/performance.md)."""
    out, text = quick_run
    assert "(0 not completed)" in text
    assert "## Figures with missing data" not in text
    assert "Missing:" not in text and "[missing:" not in text
    for name in F.CSV_COLUMNS:
        assert (out / "figures" / f"{name}.png").stat().st_size > 5000, name
        held = _series(out / "figures" / f"{name}.csv")
        assert FE_SERIES[name] <= held, (name, FE_SERIES[name] - held)
    assert all((out / "fig5" / f"fig5{x}.png").exists() for x in "abc")
    table = text.split("## Numbers the paper states")[1].split("## ")[0]
    rows = [r for r in table.splitlines() if r.startswith("| ") and "---" not in r][1:]
    assert len(rows) == 20 and not any("no full-run value" in r for r in rows)
    assert not [r for r in rows if "not checked" in r]
    assert "Not checked" not in text and "could not be checked" not in text.replace(
        "0 could not be checked", "")


def test_a_full_run_rewrites_the_stored_table_and_a_quick_run_reads_it(tmp_path, monkeypatch):
    stored = tmp_path / "package" / "full_values.json"
    monkeypatch.setattr(R, "FULL_VALUES", stored)
    monkeypatch.setattr(R.load_full_values, "__defaults__", (stored,))
    full_rows = _reference()["rows"]
    rows = [_row(q, "-", "-", v["ours"], within=v["within"], value=v["value"])
            for q, v in full_rows.items()]
    info = {"mode": "full", "mesh_level": 3, "mesh": "mesh level 3 (768 elements)",
            "runs": [], "wall_time_s": 1.0}
    assert paper._full_reference(tmp_path / "out", rows, info) is None
    for path in (stored, tmp_path / "out" / "full_values.json"):
        assert json.loads(path.read_text())["rows"] == full_rows
    back = paper._full_reference(tmp_path / "out", rows, {**info, "mode": "quick"})
    assert back["mesh"] == "mesh level 3 (768 elements)" and back["rows"] == full_rows


def test_the_stored_runs_cost_is_said_as_measured():
    """A table from a call that made every run gives its whole-process time; one that reused
    runs from an earlier call gives the sum of the runs' own wall times (3 + 4 s)."""
    runs = [{"name": "a", "wall_time_s": 3.0, "reused": False},
            {"name": "b", "wall_time_s": 4.0, "reused": False}]
    fresh = R.full_values_table([], {"mode": "full", "mesh_level": 3, "runs": runs,
                                     "wall_time_s": 9.4})
    assert R.cost_text(fresh) == "9 s whole-process for the stored full run"
    runs[1]["reused"] = True
    again = R.full_values_table([], {"mode": "full", "mesh_level": 3, "runs": runs,
                                     "wall_time_s": 2.0})
    assert again["n_reused"] == 1 and again["command"] == "powdercompact paper --out out/paper"
    assert R.cost_text(again) == ("the stored full run's 2 runs took 7 s of wall time, summed "
                                  "over the runs")
