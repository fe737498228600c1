"""benchmarks/bench.py reads the verdicts of a paper report by its header, so a report whose
table grows columns (error estimates, the full run's values) is still read, and a report with
no such table reads as nothing (which the benchmark then counts as not met); the baseline tree
carries its own plugin entry points."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from bench import _entry_points, paper_verdicts  # noqa: E402

OLD = """| quantity | paper (section) | ours | difference | bound | within? |
|---|---|---|---|---|---|
| isostatic min pz | 1.92 | 1.80 | -6 % | 5 % | **no** |
| Sz at -Ez 0.5 | 2.7 | 2.69 | 0 % | 5 % | yes |
"""
QUICK = """| quantity | paper (section) | ours | full run (level 3) | quick - full | difference \
| bound | within? | our error (est.) | within, with its error? |
|---|---|---|---|---|---|---|---|---|---|
| isostatic min pz | 1.92 | 1.68 | 1.80 | -6.8% | -12 % | 5 % | **no** (full run: no) | 0.02 | no |
| corner | fan | 3 of 6 | 4 of 6 | | | every surface | **no** | no estimate | - |
| Sz at -Ez 0.5 | 2.7 | 2.75 | 2.69 | +2.3% | +2 % | 5 % | yes | 0.01 | yes |
| max |R/R0 - 1| | small | 0.01 | 0.011 | -0.0013 | | 2 % | yes | - | - |
| early pz | 3 | 4.76 | 3.34 | +42% | +59 % | 2.5-3.5 | **no** (full run: yes) | - | - |
"""


def test_verdicts_are_read_by_the_header(tmp_path):
    for name, text, expected in [
        ("old", OLD, {"isostatic min pz": "**no**", "Sz at -Ez 0.5": "yes"}),
        ("quick", QUICK, {"isostatic min pz": "**no**", "corner": "**no**",
                          "Sz at -Ez 0.5": "yes", "max |R/R0 - 1|": "yes",
                          "early pz": "**no**"}),
    ]:
        report = tmp_path / f"{name}.md"
        report.write_text(f"# Report\n\nSome text | with a bar.\n\n{text}\n## After\n")
        assert paper_verdicts(report) == expected, name


def test_a_report_without_the_table_reads_as_nothing(tmp_path):
    report = tmp_path / "report.md"
    report.write_text("# Report\n\n| a | b |\n|---|---|\n| yes | no |\n")
    assert paper_verdicts(report) == {}
    assert paper_verdicts(tmp_path / "missing.md") == {}


def test_the_baseline_finds_its_own_plugin_group(tmp_path):
    """v0.1.0 declares its comparators in the group ``powdercompact.models``, which the
    installed package no longer has: a tree on PYTHONPATH gets its own entry points (the
    baseline's quick paper failed for want of Gurson's model without them)."""
    import subprocess

    (tmp_path / "pyproject.toml").write_text(
        '[project]\nname = "x"\nversion = "0.1.0"\n'
        '[project.entry-points."powdercompact.models"]\ngurson = "json:JSONDecoder"\n')
    _entry_points(tmp_path)
    code = ("from importlib.metadata import entry_points; "
            "print([e.value for e in entry_points(group='powdercompact.models')])")
    out = subprocess.run([sys.executable, "-c", code], env={"PYTHONPATH": str(tmp_path)},
                         capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['json:JSONDecoder']"
