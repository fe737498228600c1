"""Scenes: every example validates; every kind of bad input is refused, naming its key.

Requirement: a scene that cannot run is refused before any work, with one line per problem in
TOML terms ([table] key: ...), and nothing but SceneError ever leaves the validator.
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from powdercompact.scene import (
    VTK_FIELDS,
    Scene,
    SceneError,
    keys_by_table,
    load_scene,
)

EXAMPLES = sorted((Path(__file__).parents[1] / "examples" / "scenes").glob("*.toml"))
BASE = {"load": {"stage": [{"kind": "closed_die", "to_Ez": -0.3}]}}


def with_(base: dict | None = None, **tables) -> dict:
    """BASE (or ``base``) with whole tables replaced: with_(stepping={"growth": 2.0})."""
    data = copy.deepcopy(base or BASE)
    data.update(copy.deepcopy(tables))
    return data


def stages(*stage_list) -> dict:
    return with_(load={"stage": list(stage_list)})


def problems(data: dict) -> list[str]:
    with pytest.raises(SceneError) as info:
        Scene.model_validate(data)
    return info.value.problems


def toml_value(v) -> str:
    """A Python value as TOML (inline tables and arrays), enough for these tests."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v if x is not None) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()
                               if x is not None) + "}"
    raise TypeError(type(v))


def toml_text(data: dict) -> str:
    return "".join(f"{json.dumps(k)} = {toml_value(v)}\n" for k, v in data.items()
                   if v is not None)


# --- what is accepted ----------------------------------------------------------------------


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_scene_validates_and_round_trips(path):
    scene = load_scene(path)
    assert scene.scene.name == path.stem
    again = Scene.model_validate(scene.to_dict())
    assert again.to_dict() == scene.to_dict()
    json.dumps(scene.to_dict())  # run.json can hold it


def test_all_named_examples_exist():
    names = {p.stem for p in EXAMPLES}
    assert {"uniaxial", "closed_die", "isostatic", "proportional", "radial",
            "compact_unload_reload", "cylinder_plane_strain", "hertz_elastic"} <= names


def test_defaults_follow_the_paper_and_the_path():
    scene = Scene.model_validate(BASE)
    assert (scene.geometry.section, scene.mesh.element, scene.mesh.pressure) == (
        "axisymmetric", "Q4", "P0")
    assert scene.material.sigma_y / scene.material.E == pytest.approx(1e-3)
    assert scene.walls() == ("top", "lateral")
    assert scene.scene.name == "scene"
    assert scene.output.fields == list(VTK_FIELDS)
    assert [s.kind for s in scene.stages] == ["closed_die"]
    assert scene.stages[0].stop == ("to_Ez", -0.3) and scene.stages[0].psi == 1.5


@pytest.mark.parametrize("element, pressure", [("Q4", "P0"), ("Q8", "P1"), ("Q9", "P1"),
                                               ("T6", "P0"), ("T3", "none")])
def test_default_pressure_space_per_element(element, pressure):
    assert Scene.model_validate(with_(mesh={"element": element})).mesh.pressure == pressure


@pytest.mark.parametrize("kind, walls", [("uniaxial", ("top",)), ("radial", ("lateral",)),
                                         ("isostatic", ("top", "lateral"))])
def test_walls_follow_the_path(kind, walls):
    stop = {"radial": {"to_Er": -0.05}}.get(kind, {"to_Ez": -0.05})
    assert Scene.model_validate(stages({"kind": kind, **stop})).walls() == walls


def test_a_sequence_has_the_union_of_its_walls():
    scene = Scene.model_validate(stages({"kind": "uniaxial", "to_Ez": -0.05},
                                        {"kind": "radial", "to_Er": -0.05}))
    assert scene.walls() == ("top", "lateral")


def test_geometry_defaults_and_rectangle():
    cylinder = stages({"kind": "closed_die", "to_Ez": -0.2})  # area fraction (pi/4) e^0.2 < 1
    section = Scene.model_validate(with_(cylinder, geometry={"kind": "cylinder"})).geometry.section
    assert section == "plane_strain"
    rect = Scene.model_validate(with_(geometry={"kind": "rectangle", "section": "axisymmetric",
                                                "width": 1.0, "height": 2.0},
                                      mesh={"nx": 4}))
    assert (rect.mesh.nx, rect.mesh.ny) == (4, 8)
    assert "level" not in rect.to_dict()["mesh"]


def test_cylinder_closed_die_past_its_own_full_density_is_refused():
    """The area fraction (pi/4) exp(-(Er + Ez)) reaches 0.999 at Ez = -0.2406; the sphere's
    formula, used before, let to_Ez = -0.3 (area fraction 1.06) through."""
    bad = with_(geometry={"kind": "cylinder"})
    assert problems(bad) == ["[load.stage 1] to_Ez: impossible target -0.3: this closed_die "
                             "stage closes the pores (density 0.999) at Ez = -0.2406; the target "
                             "must be above that"]
    dens = with_(stages({"kind": "closed_die", "to_density": 0.78}), geometry={"kind": "cylinder"})
    assert "must exceed the density where the stage starts (0.7854)" in problems(dens)[0]


def test_mesh_file_is_found_beside_the_scene(tmp_path):
    (tmp_path / "cell.msh").write_text("placeholder")
    path = tmp_path / "s.toml"
    path.write_text('[geometry]\nkind = "mesh"\nsection = "axisymmetric"\nfile = "cell.msh"\n'
                    '[[load.stage]]\nkind = "uniaxial"\nto_Ez = -0.1\n')
    assert load_scene(path).geometry.file == str((tmp_path / "cell.msh").resolve())


def test_reachable_sequence_passes():
    Scene.model_validate(stages({"kind": "isostatic", "to_density": 0.75}, {"kind": "unload"},
                                {"kind": "closed_die", "to_Ez": -0.2},
                                {"kind": "proportional", "psi_pi": 1.0, "to_Er": -0.06}))


# --- what is refused, and how it is said ---------------------------------------------------


def test_messages_in_toml_terms():
    lines = problems(stages({"kind": "closed_die", "to_Ez": -0.1}, {"kind": "isostatik"})
                     | {"stepping": {"max_increment": -1.0}})
    assert "[stepping] max_increment: must be > 0 (got -1.0)" in lines
    assert ("[load.stage 2] kind: unknown 'isostatik' (did you mean 'isostatic'?); allowed: "
            "closed_die, isostatic, proportional, radial, uniaxial, unload") in lines


@pytest.mark.parametrize("data, needle", [
    (with_(foo={}), "[foo]: unknown table"),
    (with_(stepping={"foo": 1}), "[stepping] foo: unknown key"),
    (stages({"kind": "closed_die", "to_ez": -0.1}), "[load.stage 1] to_ez: unknown key (did you "
                                                    "mean 'to_Ez'?)"),
    (with_(load={"stage": BASE["load"]["stage"], "probe": {}}), "[load] probe: unknown key"),
], ids=["top-level", "nested", "stage", "load-probe"])
def test_unknown_keys_are_refused(data, needle):
    assert any(line.startswith(needle) for line in problems(data)), problems(data)


@pytest.mark.parametrize("data, needle", [
    (with_(mesh={"level": "3"}), "[mesh] level: must be an integer (got '3')"),
    (with_(mesh={"level": 3.0}), "[mesh] level: must be an integer (got 3.0)"),
    (with_(material={"E": "1000"}), "[material] E: must be a number"),
    (with_(walls={"top": 1}), "[walls] top: must be true or false (got 1)"),
    (with_(stepping=3), "[stepping]: must be a table (got 3)"),
    (with_(output={"fields": "stress"}), "[output] fields: must be an array"),
    (with_(load={"stage": {"kind": "uniaxial"}}), "[load] stage: must be an array"),
    (with_(material={"E": math.inf}), "[material] E: must be a finite number (got inf)"),
], ids=["str-int", "float-int", "str-float", "int-bool", "table", "array", "stage-array", "inf"])
def test_wrong_types_are_refused(data, needle):
    lines = problems(data)
    assert any(line.startswith(needle) for line in lines), lines


@pytest.mark.parametrize("data, needle", [
    (with_(material={"nu": 0.5}), "[material] nu: must be <= 0.4999 (got 0.5)"),
    (with_(mesh={"level": 7}), "[mesh] level: must be <= 6 (got 7)"),
    (with_(mesh={"grading": 0.5}), "[mesh] grading: must be >= 1 (got 0.5)"),
    (with_(stepping={"growth": 1.0}), "[stepping] growth: must be > 1 (got 1.0)"),
    (with_(stepping={"max_iterations": 1}), "[stepping] max_iterations: must be >= 2 (got 1)"),
    (with_(stepping={"tolerance": 0.1}), "[stepping] tolerance: must be <= 0.001 (got 0.1)"),
    (with_(stepping={"initial_increment": 0.02}), "[stepping] max_increment: must be >= "
                                                  "initial_increment"),
    (with_(output={"revolve": 4}), "[output] revolve: must be 0 (none) or 8..360 (got 4)"),
    (with_(output={"vtk_at_Ez": [-0.1, 0.2]}), "[output] vtk_at_Ez (item 2): must be < 0"),
    (with_(output={"fields": ["stress", "strain"]}), "[output] fields (item 2): unknown 'strain'"),
    (stages({"kind": "closed_die", "to_Ez": 0.1}), "[load.stage 1] to_Ez: must be < 0 (got 0.1)"),
    (stages({"kind": "proportional", "psi_pi": 1.6, "to_Ez": -0.1}),
     "[load.stage 1] psi_pi: must be <= 1.5 (got 1.6)"),
], ids=["nu", "level", "grading", "growth", "iterations", "tolerance", "increments", "revolve",
        "vtk_at_Ez", "fields", "to_Ez-sign", "psi"])
def test_out_of_range_values_are_refused(data, needle):
    lines = problems(data)
    assert any(line.startswith(needle) for line in lines), lines


@pytest.mark.parametrize("stage_list, needle", [
    ([{"kind": "closed_die", "to_Ez": -0.5}], "[load.stage 1] to_Ez: impossible target -0.5"),
    ([{"kind": "isostatic", "to_Ez": -0.2}], "[load.stage 1] to_Ez: impossible target -0.2"),
    ([{"kind": "proportional", "psi_pi": 1.35, "to_Ez": -0.3}], "[load.stage 1] to_Ez: impossible"),
    ([{"kind": "closed_die", "to_density": 1.0}], "[load.stage 1] to_density: must be < 1"),
    ([{"kind": "isostatic", "to_density": 0.6}], "[load.stage 1] to_density: must exceed the "
                                                 "density where the stage starts (0.6667)"),
    ([{"kind": "isostatic", "to_density": 0.8}, {"kind": "unload"},
      {"kind": "proportional", "psi_pi": 1.2, "to_density": 0.78}],
     "[load.stage 3] to_density: must exceed the density where the stage starts (0.8)"),
    ([{"kind": "closed_die", "to_Ez": -0.3}, {"kind": "closed_die", "to_Ez": -0.2}],
     "[load.stage 2] to_Ez: must be below the Ez where the stage starts (-0.3)"),
    ([{"kind": "isostatic", "to_Ez": -0.1}, {"kind": "closed_die", "to_Ez": -0.25}],
         "[load.stage 2] to_Ez: impossible target -0.25: this closed_die stage closes the pores "
         "(density 0.999) at Ez = -0.2045"),
], ids=["closed-die", "isostatic", "proportional", "density-1", "density-start",
        "after-unload", "backwards", "sequence"])
def test_impossible_targets_are_refused(stage_list, needle):
    lines = problems(stages(*stage_list))
    assert any(line.startswith(needle) for line in lines), lines


@pytest.mark.parametrize("data, needle", [
    (with_(geometry={"radius": 1e-308}), "[geometry] radius: must be >= 1e-06 (got 1e-308)"),
    (with_(geometry={"radius": 1e308}), "[geometry] radius: must be <= 1e+06 (got 1e+308)"),
    (with_(geometry={"kind": "rectangle", "section": "plane_strain", "width": 1.0, "height": 1.0},
           mesh={"nx": 2**63 - 1}), "[mesh] nx: must be <= 512 (got 9223372036854775807)"),
    (with_(material={"E": 1e308}), "[material] E: must be <= 1e+15 (got 1e+308)"),
    (with_(material={"sigma_y": 1e-10}), "[material] sigma_y: sigma_y / E must lie in 1e-06"),
    (with_(material={"hardening": 2e3}), "[material] hardening: must be <= E"),
    (with_(stepping={"tolerance": 1e-14}), "[stepping] tolerance: must be >= 1e-10 (got 1e-14)"),
    (with_(stepping={"max_cutbacks": 10**6}), "[stepping] max_cutbacks: must be <= 100"),
    (with_(scene={"name": "x" * 300}), "[scene] name: must be at most 200 characters long"),
    (stages({"kind": "uniaxial", "to_Sz_sy": -1e9}), "[load.stage 1] to_Sz_sy: must be >= -1000"),
], ids=["radius-tiny", "radius-huge", "nx-huge", "E-huge", "yield-strain", "hardening",
        "tolerance-floor", "cutbacks", "name", "Sz"])
def test_numbers_beyond_their_bounds_are_refused(data, needle):
    """Before, 1e-308, 1e308 and 2**63 - 1 passed the scene and failed in the run with
    OverflowError and other tracebacks; every bound is stated in docs/scene.md."""
    lines = problems(data)
    assert any(line.startswith(needle) for line in lines), lines


def test_closed_die_limit_is_ln_two_thirds():
    """The pores close (density 0.999, eq. 1) at Ez = ln(2/3 / 0.999) in closed die and at a
    third of it in isostatic straining."""
    full = math.log(2 / 3 / 0.999)
    Scene.model_validate(stages({"kind": "closed_die", "to_Ez": full + 1e-6}))
    assert problems(stages({"kind": "closed_die", "to_Ez": full - 1e-6}))
    Scene.model_validate(stages({"kind": "isostatic", "to_Ez": full / 3 + 1e-6}))
    assert problems(stages({"kind": "isostatic", "to_Ez": full / 3 - 1e-6}))


@pytest.mark.parametrize("stage, needle", [
    ({"kind": "closed_die", "to_Er": -0.1}, "[load.stage 1] to_Er: not a stop key for kind = "
                                            "\"closed_die\" (Er = 0 on this path)"),
    ({"kind": "radial", "to_Ez": -0.1}, "[load.stage 1] to_Ez: not a stop key for kind = "
                                        "\"radial\""),
    ({"kind": "radial", "to_Sz_sy": -1.0}, "[load.stage 1] to_Sz_sy: not a stop key"),
    ({"kind": "uniaxial"}, "[load.stage 1] stop key: give exactly one of to_Ez"),
    ({"kind": "uniaxial", "to_Ez": -0.1, "to_density": 0.7}, "[load.stage 1] stop key: give "
                                                             "exactly one"),
    ({"kind": "proportional", "to_Ez": -0.1}, "[load.stage 1] psi_pi: missing (required)"),
    ({"kind": "isostatic", "psi_pi": 1.25, "to_Ez": -0.1},
     '[load.stage 1] psi_pi: only for kind = "proportional"'),
    ({"kind": "proportional", "psi_pi": 1.0, "to_Ez": -0.1}, "[load.stage 1] to_Ez: Ez is held "
                                                             "fixed"),
    ({"kind": "proportional", "psi_pi": 1.5, "to_Er": -0.1}, "[load.stage 1] to_Er: Er is held "
                                                             "fixed"),
], ids=["closed-die-Er", "radial-Ez", "radial-Sz", "none", "two", "psi-missing", "psi-extra",
        "psi-pi-Ez", "psi-1.5-Er"])
def test_mismatched_stop_keys_are_refused(stage, needle):
    lines = problems(stages(stage))
    assert any(line.startswith(needle) for line in lines), lines


def test_unload_takes_no_stop_key_and_needs_a_compaction_before_it():
    lines = problems(stages({"kind": "closed_die", "to_Ez": -0.1},
                            {"kind": "unload", "to_Ez": -0.1}))
    assert any(line.startswith("[load.stage 2] to_Ez: an unload stage takes no stop key")
               for line in lines)
    lines = problems(stages({"kind": "unload"}, {"kind": "closed_die", "to_Ez": -0.1}))
    assert any(line.startswith("[load.stage 1] kind: unload needs a compaction") for line in lines)


@pytest.mark.parametrize("stage, walls, needle", [
    ({"kind": "uniaxial", "to_Ez": -0.1}, {"lateral": True},
     "[walls] lateral = true: a uniaxial path has no lateral wall (Sr = 0)"),
    ({"kind": "closed_die", "to_Ez": -0.1}, {"top": False},
     "[walls] top = false: closed_die drives the top wall"),
    ({"kind": "closed_die", "to_Ez": -0.1}, {"lateral": False},
     "[walls] lateral = false: closed_die holds the lateral wall"),
    ({"kind": "radial", "to_Er": -0.1}, {"top": True},
     "[walls] top = true: a radial path has no top wall (Sz = 0)"),
], ids=["uniaxial-lateral", "closed-die-top", "closed-die-lateral", "radial-top"])
def test_wall_contradictions_are_refused(stage, walls, needle):
    assert needle in problems(with_(stages(stage), walls=walls))


def test_consistent_walls_are_accepted():
    scene = Scene.model_validate(with_(stages({"kind": "uniaxial", "to_Ez": -0.1}),
                                       walls={"top": True, "lateral": False}))
    assert scene.walls() == ("top",)


@pytest.mark.parametrize("mesh", [{"element": "Q4", "pressure": "P1"},
                                  {"element": "T3", "pressure": "P0"},
                                  {"element": "Q9", "pressure": "P0"}])
def test_bad_element_pressure_pairs_are_refused(mesh):
    (line,) = problems(with_(mesh=mesh))
    assert line.startswith(f"[mesh] pressure: '{mesh['pressure']}' does not pair with element")
    assert "Q4/P0, Q8/P1, Q9/P1, T6/P0" in line


def test_any_element_may_go_without_pressure():
    for element in ("Q4", "Q8", "Q9", "T3", "T6"):
        Scene.model_validate(with_(mesh={"element": element, "pressure": "none"}))


@pytest.mark.parametrize("data, needle", [
    (with_(geometry={"kind": "mesh", "section": "axisymmetric", "file": "nowhere.msh"}),
     "[geometry] file: 'nowhere.msh' not found"),
    (with_(geometry={"kind": "mesh", "section": "axisymmetric"}),
     '[geometry] file: required for kind = "mesh"'),
    (with_(geometry={"kind": "mesh", "file": "x.msh"}), '[geometry] section: required'),
    (with_(geometry={"kind": "sphere", "file": "x.msh"}), "[geometry] file: only for"),
    (with_(geometry={"kind": "rectangle", "section": "plane_strain", "width": 1.0}),
     '[geometry] height: required for kind = "rectangle"'),
    (with_(geometry={"kind": "sphere", "section": "plane_strain"}), "[geometry] section: a "
                                                                    "sphere's section"),
    (with_(geometry={"kind": "cylinder", "section": "axisymmetric"}), "[geometry] section: a "
                                                                      "circular cylinder"),
    (with_(mesh={"nx": 4}), '[mesh] nx: has no effect with geometry kind = "sphere"'),
    (with_(material={"model": "elastic", "hardening": 1.0}), "[material] hardening: only for "
                                                             "model = \"j2\""),
    (with_(material={"model": "neo_hooke"}), "[material] model: unknown 'neo_hooke'; allowed:"),
], ids=["missing-file", "no-file", "no-section", "file-on-sphere", "no-height",
        "sphere-plane", "cylinder-axi", "idle-nx", "idle-hardening", "unknown-model"])
def test_geometry_mesh_material_problems(data, needle):
    lines = problems(data)
    assert any(line.startswith(needle) for line in lines), lines


def test_missing_load_and_non_table_scene():
    assert problems({}) == ["[load]: missing: a scene needs at least one [[load.stage]] table"]
    assert problems({"load": {"stage": []}})[0].startswith("[load] stage: empty")
    assert problems(5) == ["the scene must be a table (got 5)"]


def test_several_problems_one_line_each_with_the_file_name(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[stepping]\ngrowth = 9.0\ncutback = 2.0\n'
                    '[[load.stage]]\nkind = "uniaxial"\nto_Ez = -0.1\n')
    with pytest.raises(SceneError) as info:
        load_scene(path)
    text = str(info.value)
    assert str(path) in text.splitlines()[0] and "2 problems" in text
    assert len(info.value.problems) == 2 and len(text.splitlines()) == 3


def test_toml_syntax_error_names_the_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('[[load.stage]]\nkind = "uniaxial"\nto_Ez = -0.1 -\n')
    with pytest.raises(SceneError, match=r"TOML syntax error.*line 3"):
        load_scene(path)


def test_missing_scene_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_scene(tmp_path / "absent.toml")


# --- nothing but SceneError gets out -------------------------------------------------------

TABLES = keys_by_table()
KNOWN = [(table, key) for table, keys in TABLES.items() if table not in ("", "load.stage", "load")
         for key in keys]
STAGE_KEYS = TABLES["load.stage"]
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-10**20, 10**20), st.floats(),
    st.text(max_size=8),
    st.sampled_from(["Q4", "P1", "none", "mesh", "rectangle", "unload", "proportional",
                     "elastic", "plane_strain", "stress", -0.2, 1.0, 1.5, 0, 0.99, 2 / 3]),
)
JUNK = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=3)
                    | st.dictionaries(st.text(max_size=6), inner, max_size=3), max_leaves=6)
EDIT = st.one_of(
    st.tuples(st.sampled_from(KNOWN), JUNK),
    st.tuples(st.tuples(st.just("load.stage"), st.sampled_from(STAGE_KEYS)), JUNK),
    st.tuples(st.tuples(st.sampled_from([t for t in TABLES if t != ""]), st.none()), JUNK),
)


def apply(edits) -> dict:
    data = copy.deepcopy(BASE) | {"stepping": {}, "mesh": {}}
    for (table, key), value in edits:
        if table == "load.stage":
            load = data.get("load")
            stage = load.get("stage") if isinstance(load, dict) else None
            if isinstance(stage, list) and stage and isinstance(stage[0], dict):
                stage[0][key] = value
        elif key is None:
            parts = table.split(".")
            data[parts[0]] = value if len(parts) == 1 else {parts[1]: value}
        elif isinstance(data.get(table), dict):
            data[table][key] = value
        else:
            data[table] = {key: value}
    return data


@settings(max_examples=300, deadline=None)
@given(st.lists(EDIT, min_size=1, max_size=4))
def test_junk_values_raise_only_scene_error(edits):
    try:
        Scene.model_validate(apply(edits))
    except SceneError as exc:
        assert exc.problems and all(isinstance(p, str) and p for p in exc.problems)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(EDIT, min_size=1, max_size=3))
def test_junk_files_raise_only_scene_error(edits):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "junk.toml"
        path.write_text(toml_text(apply(edits)), encoding="utf-8", errors="surrogatepass")
        try:
            load_scene(path)
        except SceneError as exc:
            assert exc.problems
