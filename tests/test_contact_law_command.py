"""``powdercompact contact-law SPEC --out DIR``: a spec refused by key before any run, and the
per-contact tables of the runs it asks for (docs/contact_law.md, "The contact-law command")."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from powdercompact.cli import main
from powdercompact.comparators import MODELS
from powdercompact.io.history import read_history

GOOD = """comparators = ["mdr"]
[material]
E_sy = [1000.0]
nu = 0.3
[mesh]
level = 0
[[case]]
cell = "axisymmetric"
path = "uniaxial"
delta_max_R0 = 0.02
"""


@pytest.mark.parametrize(("change", "needle"), [
    (("level = 0", "level = 0\nlevle = 1"), "[mesh] levle: unknown key"),
    (("nu = 0.3", "nu = 0.3\nhardening = 1.0"), "[material] hardening: unknown key; allowed: "
                                               "E_sy, nu"),
    (("delta_max_R0 = 0.02", "delta_max = 0.02"), "[[case]] 1 delta_max: unknown key"),
    # closed die closes the pores at 1 - (2/3) / 0.999 = 0.3327
    (('path = "uniaxial"\ndelta_max_R0 = 0.02', 'path = "closed_die"\ndelta_max_R0 = 0.5'),
     "[[case]] 1 delta_max_R0: impossible target 0.5: this closed_die stage closes the pores "
     "(density 0.999) at delta_R0 = 0.3327"),
    (("delta_max_R0 = 0.02", "delta_max_R0 = 0.96"),
     "[[case]] 1 delta_max_R0: must be < 0.95 (got 0.96)"),
    (('cell = "axisymmetric"', 'cell = "hcp"'), "[[case]] 1 cell: unknown 'hcp'; allowed: "
                                               "axisymmetric, simple_cubic, bcc, fcc"),
    # the BCC and FCC cells: a free strain is not determined (scene model._array_problems)
    (('cell = "axisymmetric"', 'cell = "bcc"'), "[[case]] 1 path: the bcc cell runs "
                                               "closed_die, isostatic only (got 'uniaxial')"),
    (('cell = "axisymmetric"\npath = "uniaxial"', 'cell = "fcc"\npath = "isostatic"\n'
      'unload = true'), "[[case]] 1 unload: the fcc cell cannot unload"),
    (('"mdr"', '"mdrr"'), "comparators: unknown 'mdrr'"),
    (("E_sy = [1000.0]", "E_sy = [0.5]"), "[material] E_sy: must lie in (1, 1e+06)"),
    (("[material]", "[materials]\n[material]"), "materials: unknown key"),
    (("[mesh]", "[fit]\nlaw = 1\n[mesh]"), "[fit] law: unknown key; allowed: laws, delta_R0, "
                                            "max_band, level"),
    (("[mesh]", "[fit]\nlaws = [\"hertz\"]\n[mesh]"), "[fit] laws: expected a list of mdr, "
                                                       "thornton_ning, storakers"),
    (("[mesh]", "[fit]\ndelta_R0 = [0.3, 0.1]\n[mesh]"), "[fit] delta_R0: expected [lo, hi] "
                                                         "with 0 <= lo < hi < 1"),
    (("[mesh]", "[fit]\nmax_band = 2.0\n[mesh]"), "[fit] max_band: must lie in (0, 1)"),
    (("[mesh]", "[stepping]\ncontact_event = 1\n[mesh]"), "[stepping] contact_event"),
])
def test_a_bad_spec_is_refused_naming_the_key_before_any_run(tmp_path, capsys, change, needle):
    text = GOOD.replace(*change)
    assert text != GOOD
    spec = tmp_path / "spec.toml"
    spec.write_text(text)
    out = tmp_path / "out"
    assert main(["contact-law", str(spec), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not out.exists()  # nothing written


def test_the_tables_are_the_runs_columns_with_the_laws_beside(tmp_path):
    """The top contact's table is the run's history in the laws' names (delta_z_R0, Fz_syR02,
    a_R0, pz_sy, psi_free, Sm_sy), MDR's force at the same overlaps beside it; a second call
    reuses the finished run (its run.json untouched)."""
    spec = tmp_path / "spec.toml"
    spec.write_text(GOOD)
    out = tmp_path / "out"
    assert main(["contact-law", str(spec), "--out", str(out), "--quiet", "--jobs", "1"]) == 0
    name = "axisymmetric_uniaxial_E1000"
    h = read_history(out / "runs" / name / "history.csv")
    with open(out / f"{name}_top.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    table = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    assert list(table) == ["delta_R0", "F_syR02", "a_R0", "p_sy", "psi_free", "dV_V0", "Sm_sy",
                           "unloading", "F_syR02_band", "a_R0_band", "p_sy_band", "Sm_sy_band",
                           "mdr_F_syR02"]
    assert not table["unloading"].any()  # no unload stage asked for
    for mine, theirs in (("delta_R0", "delta_z_R0"), ("F_syR02", "Fz_syR02"), ("a_R0", "a_R0"),
                         ("p_sy", "pz_sy"), ("psi_free", "psi_free"), ("dV_V0", "dV_V0"),
                         ("Sm_sy", "Sm_sy")):
        np.testing.assert_array_equal(table[mine], h[theirs])
    assert table["delta_R0"][-1] == pytest.approx(0.02, abs=1e-9)
    mdr = MODELS.get("mdr")().predict("F_syR02(delta_R0)", table["delta_R0"], E_sy=1000.0,
                                      nu=0.3)
    np.testing.assert_allclose(table["mdr_F_syR02"], mdr, rtol=1e-15)
    assert (out / f"{name}_top.png").stat().st_size > 0
    stamp = (out / "runs" / name / "run.json").stat().st_mtime_ns
    assert main(["contact-law", str(spec), "--out", str(out), "--quiet", "--jobs", "1"]) == 0
    assert (out / "runs" / name / "run.json").stat().st_mtime_ns == stamp
    assert math.isfinite(table["F_syR02"][-1]) and table["F_syR02"][-1] > 0
    # fit.json: the run reaches 0.02 only, below the default window 0.03-0.35: MDR refused
    fits = json.loads((out / "fit.json").read_text())
    assert fits["fits"] == [] and fits["delta_R0"] == [0.03, 0.35] and fits["max_band"] == 0.03
    assert [(r["law"], r["why"]) for r in fits["refused"]] == [
        ("mdr", "no loading rows with 0.03 <= delta/R0 <= 0.35")]
    res = out / f"{name}_top_residual.csv"
    with open(res, encoding="utf-8") as fh:
        got = list(csv.DictReader(fh))
    rel = (table["mdr_F_syR02"] - table["F_syR02"]) / table["F_syR02"]
    np.testing.assert_allclose([float(r["mdr_F_rel"]) for r in got], rel, rtol=1e-15)
    assert (out / f"{name}_top_residual.png").stat().st_size > 0
    report = (out / "report.md").read_text()
    assert "- mdr, axisymmetric uniaxial top, E/sigma_y 1000: no loading rows" in report
    page = (out / "report.html").read_text()
    assert "<title>Contact laws against the FE unit cells</title>" in page
    assert page.count('src="data:image/png;base64,') == 2  # the table's and residual figure


def test_the_cubic_tables_take_each_walls_columns():
    """The simple cubic cell's z and x contacts: each wall's approach, force and pressure, and
    the equivalent radius from the octant's patch share A_A0 = a^2 / 4 (measures_3d.measures:
    pi a^2 / 4 over pi R0^2), here a = 0.3 from A_A0 = 0.0225."""
    from powdercompact.studies.contact_law import contact_table

    columns = {"delta_z_R0": np.array([0.01]), "Fz_syR02": np.array([0.5]),
               "a_R0": np.array([0.2]), "pz_sy": np.array([2.0]),
               "delta_x_R0": np.array([0.0]), "Fx_syR02": np.array([0.3]),
               "Ax_A0": np.array([0.0225]), "px_sy": np.array([1.5]), "Sm_sy": np.array([0.1])}
    z = contact_table(columns, "simple_cubic", "z")
    x = contact_table(columns, "simple_cubic", "x")
    assert (z["F_syR02"][0], z["a_R0"][0], z["p_sy"][0]) == (0.5, 0.2, 2.0)
    assert (x["delta_R0"][0], x["F_syR02"][0], x["p_sy"][0]) == (0.0, 0.3, 1.5)
    assert x["a_R0"][0] == pytest.approx(0.3, rel=1e-15)
    assert "psi_free" not in x and x["Sm_sy"][0] == 0.1


def test_the_example_spec_plans_its_runs():
    """examples/contact_law/mdr.toml: E/sigma_y 50, 200, 1000 on two cases, six runs, every
    scene valid (planned without running)."""
    from pathlib import Path

    from powdercompact.studies.contact_law import plan, read_spec

    spec = read_spec(Path(__file__).parents[1] / "examples" / "contact_law" / "mdr.toml")
    runs = plan(spec)
    assert [r.name for r, _, _ in runs] == [
        "axisymmetric_uniaxial_E50", "axisymmetric_uniaxial_E200", "axisymmetric_uniaxial_E1000",
        "simple_cubic_closed_die_E50", "simple_cubic_closed_die_E200",
        "simple_cubic_closed_die_E1000"]


def test_unloading_rows_with_the_laws_unloading_branch(tmp_path):
    """``unload = true``: the rows of the unload stage are marked, the wall retreats (delta
    falls) until the force vanishes (below 1e-5 of its peak: the unload stage's zero load), and
    MDR's column there is its unloading branch from the peak overlap, Hertz's its (elastic)
    loading law."""
    spec = tmp_path / "spec.toml"
    spec.write_text(GOOD.replace('["mdr"]', '["mdr", "hertz"]')
                    + "unload = true\n")
    out = tmp_path / "out"
    assert main(["contact-law", str(spec), "--out", str(out), "--quiet", "--jobs", "1"]) == 0
    with open(out / "axisymmetric_uniaxial_E1000_top.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    t = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    back = t["unloading"] == 1
    assert back.sum() >= 1 and not back[0] and np.all(back[np.argmax(back):])
    peak = t["delta_R0"][~back].max()
    assert peak == pytest.approx(0.02, abs=1e-9)
    assert np.all(t["delta_R0"][back] < peak)
    assert abs(t["F_syR02"][-1]) < 1e-5 * t["F_syR02"].max()
    mdr = MODELS.get("mdr")()
    expect = mdr.predict("F_syR02(delta_R0; deltamax_R0)", t["delta_R0"][back],
                         deltamax_R0=peak, E_sy=1000.0, nu=0.3)
    np.testing.assert_allclose(t["mdr_F_syR02"][back], expect, rtol=1e-15)
    loading = mdr.predict("F_syR02(delta_R0)", t["delta_R0"][~back], E_sy=1000.0, nu=0.3)
    np.testing.assert_allclose(t["mdr_F_syR02"][~back], loading, rtol=1e-15)
    assert np.all(np.isnan(t["hertz_F_syR02"][t["delta_R0"] > 0.01]))  # beyond Hertz's range


def scene_of(E_sy, level=2, path="uniaxial", delta=0.3):
    from powdercompact.scene import Scene

    return Scene.model_validate({
        "geometry": {"kind": "sphere"}, "mesh": {"level": level},
        "material": {"model": "j2", "E": E_sy, "nu": 0.3, "sigma_y": 1.0},
        "load": {"stage": [{"kind": path, "to_delta_R0": delta}]}})


def test_a_row_between_two_calibrated_points_takes_the_larger_band():
    """calibration_domain.asked_points' rule per row: a point's own band at the point, the
    larger of the two between two, nan before the first point and beyond the last."""
    from powdercompact.studies.contact_law import row_bands

    pairs = [(0.1, 0.02), (0.2, 0.05), (0.3, 0.01)]
    got = row_bands(np.array([0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.31]), pairs)
    np.testing.assert_array_equal(got, [np.nan, 0.02, 0.05, 0.05, 0.05, 0.01, np.nan])


def test_the_bands_are_the_shipped_calibrations_at_its_points():
    """The level-2 uniaxial run at E/sigma_y = 1000 (the sphere's default surface x 8 and
    implicit events): p's band at the calibrated overlaps is
    the calibration's pz_sy error there (read from the JSON), a's its a_R0, Sm's its Sz_sy
    (Sm = Sz / 3 with Sr = 0), F's p's plus twice a's; nothing below the first point."""
    import json

    from powdercompact.calibration import CALIBRATION_FILE
    from powdercompact.studies.contact_law import contact_bands

    entry = json.loads(CALIBRATION_FILE.read_text())["paths"]["uniaxial"]
    cand = next(c for c in entry["candidates"] if c.get("status") == "completed"
                and (c["element"], c["pressure"], c["level"], c["grading"],
                     c.get("surface_refinement", 1), c.get("contact_events", "land"),
                     c["max_increment"], c["tolerance"])
                == ("Q4", "P0", 2, 4.0, 8, "implicit", 0.01, 1e-8))
    points = entry["domain"]["points"]
    delta = np.array([0.01] + [points[p]["overlap"] for p in points])
    n = len(delta)
    table = {"delta_R0": delta, "unloading": np.zeros(n)}
    bands, note = contact_bands(scene_of(1000.0), "axisymmetric", "uniaxial", table)
    for i, p in enumerate(points, 1):
        q = cand["quantity_errors"]
        assert bands["p_sy_band"][i] == q[f"pz_sy@{p}"]
        assert bands["a_R0_band"][i] == q[f"a_R0@{p}"]
        assert bands["Sm_sy_band"][i] == q[f"Sz_sy@{p}"]
        assert bands["F_syR02_band"][i] == q[f"pz_sy@{p}"] + 2 * q[f"a_R0@{p}"]
    assert all(np.isnan(b[0]) for b in bands.values())
    assert "0.07225 <= delta/R0 <= 0.2592" in note
    table["unloading"] = np.ones(n)  # the calibration is of loading
    unl, _ = contact_bands(scene_of(1000.0), "axisymmetric", "uniaxial", table)
    assert all(np.isnan(b).all() for b in unl.values())


@pytest.mark.parametrize(("E_sy", "level", "cell", "why"), [
    (50.0, 2, "axisymmetric", "outside the calibration's domain: E / sigma_y = 50 "
                              "(calibrated: 1000)"),
    (1000.0, 0, "axisymmetric", "level 0, surface_refinement 8) is not calibrated"),
    (1000.0, 2, "simple_cubic", "the calibration covers the axisymmetric cell only"),
])
def test_no_band_where_the_calibration_does_not_hold(E_sy, level, cell, why):
    from powdercompact.studies.contact_law import contact_bands

    table = {"delta_R0": np.array([0.1, 0.2]), "unloading": np.zeros(2)}
    bands, note = contact_bands(scene_of(E_sy, level), cell, "uniaxial", table)
    assert all(np.isnan(b).all() for b in bands.values()) and why in note


def test_a_fit_a_deck_and_the_report_from_one_spec(tmp_path):
    """Level 0 uniaxial to delta/R0 = 0.1 at E/sigma_y = 1000 with [fit] delta_R0 = [0.02,
    0.1]: no band (level 0 is not calibrated), so MDR is fitted to the rows in the window
    (fit.json's rows are the table's there), a deck for that material names the fitted A, and
    report.md sets A beside 1.75."""
    spec = tmp_path / "spec.toml"
    spec.write_text(GOOD.replace("delta_max_R0 = 0.02", "delta_max_R0 = 0.1")
                    .replace("[mesh]", "[fit]\ndelta_R0 = [0.02, 0.1]\n[mesh]"))
    out = tmp_path / "out"
    assert main(["contact-law", str(spec), "--out", str(out), "--quiet", "--jobs", "1"]) == 0
    fits = json.loads((out / "fit.json").read_text())
    assert fits["refused"] == [] and fits["delta_R0"] == [0.02, 0.1]
    (fit,) = fits["fits"]
    with open(out / "axisymmetric_uniaxial_E1000_top.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    d = np.array([float(r["delta_R0"]) for r in rows])
    assert fit["rows_delta_R0"] == [float(x) for x in d[(d >= 0.02) & (d <= 0.1)]]
    assert fit["bands"] == {"banded": 0, "rows": fit["n"], "max_band": None}
    a = fit["parameters"]["A"]
    deck = (out / "lammps" / "in.axisymmetric_uniaxial_E1000_top").read_text()
    assert f"A = {a['value']:.6g} ({a['low']:.6g} to {a['high']:.6g})" in deck
    assert "pair_coeff * * mdr 1000.0 0.3 " in deck and "run 10000" in deck.splitlines()
    report = (out / "report.md").read_text()
    assert f"| mdr | axisymmetric uniaxial top | 1000 | {fit['n']} (0) | A | {a['value']:.4g} |" \
        in report


LATTICE = GOOD.replace('cell = "axisymmetric"\npath = "uniaxial"\ndelta_max_R0 = 0.02',
                       'cell = "bcc"\npath = "closed_die"\ndelta_max_R0 = 0.05\n[[case]]\n'
                       'cell = "fcc"\npath = "isostatic"\ndelta_max_R0 = 0.05')


@pytest.mark.parametrize(("case", "path", "array", "limit", "quoted"), [
    # BCC closed die: density pi sqrt(3) / 8 e^-Ez reaches 0.999 at Ez = ln(0.6802 / 0.999),
    # the nearest overlap there 1 - sqrt((2 + e^(2 Ez)) / 3)
    (1, "closed_die", "bcc", 1.0 - math.sqrt(
        (2.0 + (math.pi * math.sqrt(3.0) / 8.0 / 0.999) ** 2) / 3.0), 0.0938),
    # FCC isostatic: pi / (3 sqrt 2) e^(-3 Ez) = 0.999, the overlap 1 - e^Ez
    (2, "isostatic", "fcc", 1.0 - (math.pi / (3.0 * math.sqrt(2.0)) / 0.999) ** (1.0 / 3.0),
     0.0950),
])
def test_a_lattice_overlap_past_the_pores_closing_is_refused(case, path, array, limit, quoted):
    """A delta_max_R0 at or past the nearest overlap where the pores close (density 0.999, the
    closed forms beside the cases) is refused naming the case's key, nothing run."""
    from powdercompact.studies.contact_law import ContactLawSpecError, plan

    assert limit == pytest.approx(quoted, abs=5e-5)  # docs/contact_law.md's numbers
    text = LATTICE.split("[[case]]")
    text[case] = text[case].replace("delta_max_R0 = 0.05", "delta_max_R0 = 0.2")
    with pytest.raises(ContactLawSpecError) as err:
        plan(read_spec_text("[[case]]".join(text)))
    assert (f"[[case]] {case} delta_max_R0: impossible target 0.2: this {path} stage of the "
            f"{array} cell closes the pores (density 0.999) at nearest overlap delta_R0 = "
            f"{limit:.4g}" in str(err.value))


def read_spec_text(text):
    import tomllib

    return tomllib.loads(text)


@pytest.mark.parametrize(("array", "path", "ez", "closed_form"), [
    # the neighbour's centre c = m L0 e^E, delta = 1 - |c| / 2 (measures_3d.lattice_measures)
    ("bcc", "closed_die", -0.1, 1.0 - math.sqrt((2.0 + math.exp(-0.2)) / 3.0)),
    ("bcc", "isostatic", -0.1, 1.0 - math.exp(-0.1)),
    # FCC: the (1,1,0) planes stay (Ex = Ey = 0), the (1,0,1) and (0,1,1) ones move
    ("fcc", "closed_die", -0.1, (2.0 / 3.0) * (1.0 - math.sqrt((1.0 + math.exp(-0.2)) / 2.0))),
    ("fcc", "isostatic", -0.05, 1.0 - math.exp(-0.05)),  # its pores close at Ez = -0.0998
])
def test_the_lattice_stop_is_the_nearest_overlaps_ez(array, path, ez, closed_form):
    """delta_max_R0 of a BCC or FCC case is the nearest family's overlap (the mean over its
    planes), reached at the to_Ez that lattice_ez solves for: both to 1e-12."""
    from powdercompact.studies.contact_law import lattice_delta, lattice_ez

    assert lattice_delta(array, path, ez) == pytest.approx(closed_form, abs=1e-12)
    assert lattice_ez(array, path, closed_form, "key") == pytest.approx(ez, abs=1e-12)


def test_the_lattice_tables_are_the_contact_families_columns(tmp_path):
    """BCC closed die and FCC isostatic to a nearest overlap of 0.05 (level 0): the nearest
    family's table is the history's delta1_R0, F1_syR02, a1_R0, p1_sy (to 1e-12), with no
    free-surface column (the lattice history has none), its last overlap 0.05 (the to_Ez
    stop, to 1e-9); the second family has a table where it touched (BCC's axis neighbours on
    the closed die, at 1 - (2/sqrt 3) e^Ez > 0 below Ez = -0.1438) and none where it did not
    (FCC isostatic: 1 - sqrt(2) e^Ez < 0 throughout); report.md states the families'
    contacts per particle, 8 (BCC: body diagonals) and 12 (FCC: face diagonals)."""
    spec = tmp_path / "spec.toml"
    spec.write_text(LATTICE)
    out = tmp_path / "out"
    assert main(["contact-law", str(spec), "--out", str(out), "--quiet", "--jobs", "1"]) == 0
    report = (out / "report.md").read_text()
    for run, families, count in (("bcc_closed_die_E1000", ("1", "2"), 8),
                                 ("fcc_isostatic_E1000", ("1",), 12)):
        h = read_history(out / "runs" / run / "history.csv")
        assert h["n1"][-1] == count  # every nearest contact touching at the end
        for i, family in zip(families, ("nearest", "second"), strict=False):
            with open(out / f"{run}_{family}.csv", encoding="utf-8") as fh:
                rows = list(csv.DictReader(fh))
            t = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
            assert list(t)[:7] == ["delta_R0", "F_syR02", "a_R0", "p_sy", "dV_V0", "Sm_sy",
                                   "unloading"]
            for mine, theirs in (("delta_R0", f"delta{i}_R0"), ("F_syR02", f"F{i}_syR02"),
                                 ("a_R0", f"a{i}_R0"), ("p_sy", f"p{i}_sy"),
                                 ("dV_V0", "dV_V0"), ("Sm_sy", "Sm_sy")):
                np.testing.assert_allclose(t[mine], h[theirs], rtol=0.0, atol=1e-12)
            assert all(np.isnan(t[b]).all() for b in ("F_syR02_band", "p_sy_band"))
        with open(out / f"{run}_nearest.csv", encoding="utf-8") as fh:
            last = list(csv.DictReader(fh))[-1]
        assert float(last["delta_R0"]) == pytest.approx(0.05, abs=1e-9)
        assert f"| {run}_nearest ({count} contacts per particle) |" in report
    assert (out / "bcc_closed_die_E1000_second.csv").exists()
    # the closed die moves the z axis neighbour only: the second family's planes move unalike
    assert ("| bcc_closed_die_E1000_second (6 contacts per particle; planes unalike, not "
            "fitted) |") in report
    assert "no single contact's force against its overlap" in report
    fitted = json.loads((out / "fit.json").read_text())
    bcc = {f["contact"] for f in fitted["fits"] + fitted["refused"] if f["cell"] == "bcc"}
    assert bcc == {"nearest"}  # only the nearest family (its eight planes alike) is tried
    h = read_history(out / "runs" / "fcc_isostatic_E1000" / "history.csv")
    assert not h["F2_syR02"].any() and not (out / "fcc_isostatic_E1000_second.csv").exists()
    assert "no calibration of the BCC and FCC cells" in report
    assert not (out / "lammps" / "in.bcc_closed_die_E1000_nearest").exists()
