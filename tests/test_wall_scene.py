"""Walls from a scene: ``[walls.top] shape = "sphere"`` replaces the unit cell's top plane by a
registered wall shape, validated like [material] and [[load.stage]] (scene/walls.py).

Checked: the CLI run of such a scene gives the same history as the Python route
(UnitCellModel(shapes=...)) to 1e-12; the example spherical_punch package, found through its
entry point, gives the built-in sphere's history from a scene to 1e-12; a bad wall parameter,
an unknown shape, a shape that does not exist in the scene's section and a second class under a
wall's name are refused with the built-ins' messages.
"""

from __future__ import annotations

import copy
import shutil
import sys
import tomllib
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.cli import main
from powdercompact.contact import WALLS, PlaneWall, SphereWall
from powdercompact.io.vtk_frames import read_frame
from powdercompact.observers.checkpoint import CheckpointError
from powdercompact.registry import DuplicateNameError
from powdercompact.render import render_frame
from powdercompact.runner import resume, run_scene
from powdercompact.runner.build import build_material, build_mesh
from powdercompact.runner.history import load_history
from powdercompact.runner.preflight import Prepared
from powdercompact.scene import Scene, SceneError, load_scene

PUNCH = Path(__file__).parents[1] / "examples" / "plugins" / "spherical_punch"

# an elastic sphere (level 1, small cells at the pole) pressed by a rigid sphere of half its
# radius, small strain: 10 increments, about 0.3 s
SCENE = """\
[geometry]
kind = "sphere"

[mesh]
level = 1
grading = 8.0

[material]
model = "elastic"

[kinematics]
strain = "small"

[walls.top]
shape = "{shape}"
radius = 0.5

[[load.stage]]
kind = "uniaxial"
to_Ez = -5e-3

[stepping]
initial_increment = 5e-4
max_increment = 5e-4
"""


def _scene_dict(**walls) -> dict:
    data = tomllib.loads(SCENE.format(shape="sphere"))
    del data["walls"]
    return data | ({"walls": walls} if walls else {})


def problems(data: dict) -> list[str]:
    with pytest.raises(SceneError) as err:
        Scene.model_validate(data)
    return err.value.problems


def _columns(history) -> dict[str, np.ndarray]:
    return {k: np.asarray(v, dtype=float) for k, v in history.columns.items()}


def assert_same_history(a, b) -> None:
    assert list(a.columns) == list(b.columns)
    for key in a.columns:
        np.testing.assert_allclose(_columns(a)[key], _columns(b)[key], rtol=1e-12, atol=1e-300,
                                   err_msg=key)


def test_scene_wall_table_is_validated_and_written_back():
    scene = Scene.model_validate(_scene_dict(top={"shape": "sphere", "radius": 0.5}))
    assert scene.walls() == ("top",)
    assert scene.wall_shapes() == {"top": (SphereWall, {"radius": 0.5})}
    assert scene.to_dict()["walls"] == {"top": {"shape": "sphere", "radius": 0.5},
                                        "lateral": False}
    assert Scene.model_validate(scene.to_dict()).wall_shapes() == scene.wall_shapes()
    plane = Scene.model_validate(_scene_dict(top={}))  # an empty table is the plane
    assert plane.wall_shapes() == {"top": (PlaneWall, {})}


def test_cli_run_of_a_sphere_wall_matches_the_python_route(tmp_path, capsys):
    """The scene run by `powdercompact run` against the same scene without [walls.top], its
    model built by hand with shapes= (docs/architecture.md): the same rows to 1e-12. The flat
    wall of that scene is a guard that the shape is used: at equal approach Hertz gives the
    sphere sqrt(R_eff / R0) = sqrt(1/3) = 0.58 of the flat wall's force (Johnson 1985, eq.
    4.23); this coarse mesh gives 0.49 (recorded, level 1, v0.1.0+), asserted only < 0.9."""
    path = tmp_path / "punch.toml"
    path.write_text(SCENE.format(shape="sphere"))
    assert main(["check", str(path)]) == 0
    assert "walls      top: sphere, radius = 0.5\n" in capsys.readouterr().out
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    cli = load_history(tmp_path / "out")
    assert cli.status == "completed" and len(cli) >= 10

    scene = Scene.model_validate(_scene_dict())
    model = UnitCellModel(build_mesh(scene), build_material(scene), R0=1.0,
                          section="axisymmetric", strain="small", pressure=scene.mesh.pressure,
                          walls=("top",), shapes={"top": (SphereWall, {"radius": 0.5})})
    python = run_scene(scene, prepared=Prepared(model, ()))
    assert_same_history(cli, python)
    flat = run_scene(scene)  # and the shape is used: the plane gives another force
    ratio = cli["Sz_sy"][-1] / flat["Sz_sy"][-1]
    assert ratio < 0.9, f"the sphere carries {ratio:.3f} of the flat wall's load (was 0.49)"


@pytest.fixture
def punch_entry_point(tmp_path, monkeypatch):
    """The example package's source with the metadata pip would write for it (its name and its
    [project.entry-points] from pyproject.toml) on sys.path: an install without the build
    (tests/test_wall_plugin.py builds it with pip, slow)."""
    project = tomllib.loads((PUNCH / "pyproject.toml").read_text())["project"]
    site = tmp_path / "site"
    shutil.copytree(PUNCH / "src" / "powdercompact_spherical_punch",
                    site / "powdercompact_spherical_punch")
    info = site / f"{project['name'].replace('-', '_')}-{project['version']}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {project['name']}\n"
                                   f"Version: {project['version']}\n")
    lines = [f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items())
             for group, eps in project["entry-points"].items()]
    (info / "entry_points.txt").write_text("\n".join(lines))
    monkeypatch.syspath_prepend(str(site))
    WALLS.reload()
    yield site
    monkeypatch.undo()
    for name in [m for m in sys.modules if m.startswith("powdercompact_spherical_punch")]:
        del sys.modules[name]
    WALLS.reload()


def test_the_example_punch_from_a_scene_gives_the_built_in_sphere(punch_entry_point, capsys):
    """The plugin's class, named by a scene, runs the same history as the built-in sphere
    (same protocol, same placement: identical rows to 1e-12), and check lists its radius."""
    assert main(["check"]) == 0
    listed = [ln for ln in capsys.readouterr().out.splitlines() if "spherical_punch" in ln]
    assert len(listed) == 1 and "powdercompact-spherical-punch" in listed[0]
    assert "[radius]" in listed[0]
    scenes = {"spherical_punch": load_scene(PUNCH / "punch.toml"),  # the package's own scene
              "sphere": Scene.model_validate(_scene_dict(top={"shape": "sphere", "radius": 0.5}))}
    assert scenes["spherical_punch"].to_dict()["load"] == scenes["sphere"].to_dict()["load"]
    cls = scenes["spherical_punch"].wall_shapes()["top"][0]
    assert cls.__module__ == "powdercompact_spherical_punch.punch"
    histories = {s: run_scene(scene) for s, scene in scenes.items()}
    assert histories["spherical_punch"].status == "completed"
    assert_same_history(histories["spherical_punch"], histories["sphere"])
    assert problems(_scene_dict(top={"shape": "spherical_punch", "radius": 0.0})) == [
        "[walls.top] radius: must be > 0 (got 0.0)"]


def test_bad_wall_tables_are_refused_by_key():
    assert problems(_scene_dict(top={"shape": "sphere", "radius": -1.0})) == [
        "[walls.top] radius: must be > 0 (got -1.0)"]
    assert problems(_scene_dict(top={"shape": "sphere"})) == [
        "[walls.top] radius: missing (required)"]
    assert problems(_scene_dict(top={"shape": "sphre", "radius": 0.5})) == [
        "[walls.top] shape: unknown 'sphre' (did you mean 'sphere'?); allowed: "
        + ", ".join(WALLS.names())]
    # Both shapes that take a radius, each with its section: the axisymmetric scene's is the
    # sphere (a cylinder is refused there, test below), so the hint names one that fits.
    hint = ('[walls.top] radius: only for shape = "cylinder" (plane strain) or "sphere" '
            '(axisymmetric) (shape = "plane" does not take it); allowed: shape, friction')
    assert problems(_scene_dict(top={"shape": "plane", "radius": 0.5})) == [hint]
    assert problems(_scene_dict(top={"radius": 0.5})) == [hint]  # no shape: the plane
    assert problems(_scene_dict(top={"shape": "sphere", "radius": 0.5, "depth": 1.0})) == [
        "[walls.top] depth: unknown key; allowed: shape, friction, radius"]
    assert problems(_scene_dict(top=1)) == ["[walls] top: must be true or false (got 1)"]


def test_a_shape_outside_its_section_is_refused_by_name():
    cylinder = _scene_dict(top={"shape": "sphere", "radius": 0.5}) | {
        "geometry": {"kind": "cylinder"}}
    assert problems(cylinder) == [
        "[walls.top] shape = \"sphere\": wall 'top': a sphere needs section = 'axisymmetric', "
        "the scene's is 'plane_strain'"]
    closed = _scene_dict(lateral={"shape": "sphere", "radius": 0.5}) | {
        "load": {"stage": [{"kind": "closed_die", "to_Ez": -0.01}]}}
    (line,) = problems(closed)
    assert line.startswith("[walls.lateral] shape = \"sphere\": wall 'lateral': an axisymmetric "
                           "sphere must be centred on the axis")
    radial = _scene_dict(top={"shape": "sphere", "radius": 0.5}) | {
        "load": {"stage": [{"kind": "radial", "to_Er": -0.01}]}}
    assert problems(radial) == [
        '[walls.top] shape = "sphere": no stage has a top wall (radial: Sz = 0)']


def test_a_second_wall_under_a_taken_name_is_refused():
    """Like a material's or a load path's: a different class under "sphere" names both."""
    class OtherSphere(SphereWall):
        """Another sphere."""

    with pytest.raises(DuplicateNameError) as err:
        WALLS.register(OtherSphere, "sphere", "other-walls")
    assert "'sphere' is registered twice: by powdercompact" in str(err.value)
    assert "other-walls" in str(err.value)
    assert WALLS.get("sphere") is SphereWall


def test_a_curved_wall_is_drawn_in_the_vtk_frames(tmp_path):
    """The sphere wall's outline is written with each frame (field data wall_outline_top) at
    the increment's position: every point on the sphere (gap 0 to 1e-12 R0), the tip at
    z = H = R0 e^Ez on the axis, and the particle's pole touching it (within the Newton
    tolerance's displacement, 1e-9 R0)."""
    path = tmp_path / "punch.toml"
    path.write_text(SCENE.format(shape="sphere") + '\n[output]\nvtk_at_Ez = [-5e-3]\n'
                    'fields = ["contact_status"]\n')
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    (vtu,) = sorted((tmp_path / "out" / "vtk").rglob("*.vtu"))
    frame = read_frame(vtu)
    arc = frame.outlines["top"]
    H = float(np.exp(-5e-3))
    assert frame.walls == [] and len(arc) > 10
    sphere = SphereWall("top", [], H + 0.5, radius=0.5, origin=(0.0, 0.0))
    np.testing.assert_allclose(sphere.gap(arc), 0.0, atol=1e-12)
    tip = arc[np.argmin(arc[:, 1])]
    np.testing.assert_allclose(tip, (0.0, H), atol=1e-12)
    assert arc[:, 0].min() >= 0.0 and arc[:, 0].max() == pytest.approx(0.5, rel=1e-12)
    x = frame.coordinates()
    on_axis = np.flatnonzero(frame.nodes[:, 0] == 0.0)
    pole = x[on_axis[np.argmax(x[on_axis, 1])]]
    assert abs(pole[1] - H) <= 1e-9 and pole[0] == 0.0
    assert sphere.gap(x).min() >= -1e-9  # and no node inside the punch
    # and render draws it: dim grey (105/255, the walls' colour) where the arc is (measured at
    # 300 x 300 px: 875 pixels with the walls, 50 without, from the edges' anti-aliasing)
    grey = []
    for walls in (True, False):
        png = render_frame(frame, tmp_path / f"walls_{walls}.png", field=None, walls=walls,
                           window_size=(300, 300))
        image = matplotlib.image.imread(png)[..., :3]
        grey.append(int((np.abs(image - 105 / 255) < 0.02).all(axis=-1).sum()))
    assert grey[0] >= 5 * grey[1] + 300, f"dim grey pixels with / without walls: {grey}"


def test_a_resumed_run_keeps_its_wall_shapes(tmp_path):
    """A checkpoint made with the sphere wall is not continued with the plane (nor with another
    radius): the wall's shape is part of the model the state belongs to."""
    first = _scene_dict(top={"shape": "sphere", "radius": 0.5}) | {"output": {"checkpoint": True}}
    first["load"]["stage"][0]["to_Ez"] = -1e-3
    run_scene(Scene.model_validate(first), tmp_path / "first")
    ck = tmp_path / "first" / "checkpoint_stage1.npz"
    more = copy.deepcopy(first)
    more["load"]["stage"].append({"kind": "uniaxial", "to_Ez": -2e-3})
    for top in (True, {"shape": "sphere", "radius": 0.4}):
        with pytest.raises(CheckpointError, match=r"\[walls.top\] differs"):
            resume(Scene.model_validate(more | {"walls": {"top": top}}), ck)
    rest = resume(Scene.model_validate(more), ck)  # the same shape continues
    assert rest.status == "completed" and rest["Ez"][-1] == pytest.approx(-2e-3, abs=1e-12)


@pytest.mark.parametrize("friction", ["sticking", {"coulomb": 0.1}])
def test_the_example_punch_takes_friction_as_the_built_in_sphere(punch_entry_point, friction):
    """A plugin's curved wall takes friction through the protocol alone (the punch defines no
    friction code): with friction, sticking or Coulomb, its history (the friction columns
    included) is the built-in sphere's to 1e-12, as without."""
    histories = {}
    for shape in ("spherical_punch", "sphere"):
        data = _scene_dict(top={"shape": shape, "radius": 0.5, "friction": friction})
        histories[shape] = run_scene(Scene.model_validate(data))
        assert histories[shape].status == "completed"
    assert "Tz_Fz" in histories["sphere"].columns
    assert_same_history(histories["spherical_punch"], histories["sphere"])
    slip = histories["sphere"]["slipz_R0"][-1]
    assert slip > 0 if isinstance(friction, dict) else slip == 0
