"""The example plugins under examples/plugins/, installed as a user installs them.

Each package is built and installed from its own folder with pip (no dependencies, no build
isolation: the backend, hatchling, is in the test environment) into a temporary folder put on
sys.path, found through its entry point, listed by ``powdercompact check`` / ``models``, used
from a scene with no edit to the core, run, and its effect checked against a number.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from powdercompact.cli import main
from powdercompact.comparators import MODELS
from powdercompact.contact import WALLS
from powdercompact.loadpaths import LOADPATHS
from powdercompact.materials import MATERIALS
from powdercompact.registry import DuplicateNameError
from powdercompact.runner import run_scene
from powdercompact.scene import Scene, SceneError, load_scene

PLUGINS = Path(__file__).parents[1] / "examples" / "plugins"
PACKAGES = ("powdercompact-powerlaw", "powdercompact-cyclic", "powdercompact-heckel",
            "spherical_punch")
REGISTRIES = (MATERIALS, LOADPATHS, MODELS, WALLS)
MODULES = ("powdercompact_powerlaw", "powdercompact_cyclic", "powdercompact_heckel",
           "powdercompact_spherical_punch", "other_powerlaw")


def pip_install(target: Path, *folders: Path) -> None:
    """``pip install --target`` of the package folders, as fast as pip allows."""
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--no-build-isolation", "--no-index", "--disable-pip-version-check",
                    "--target", str(target), *map(str, folders)], check=True,
                   capture_output=True)


def forget_plugins() -> None:
    for name in [m for m in sys.modules if m.split(".")[0] in MODULES]:
        del sys.modules[name]
    for registry in REGISTRIES:
        registry.reload()


@pytest.fixture(scope="module")
def plugins(tmp_path_factory):
    """The four example packages, installed from their folders into one temporary folder on
    sys.path for this module's tests (and forgotten after them)."""
    target = tmp_path_factory.mktemp("site")
    pip_install(target, *(PLUGINS / p for p in PACKAGES))
    sys.path.insert(0, str(target))
    forget_plugins()
    yield target
    sys.path.remove(str(target))
    forget_plugins()


def test_each_package_installs_and_is_listed(plugins, capsys):
    assert {p.name.split("-", 1)[0] for p in plugins.glob("*.dist-info")} == {
        "powdercompact_powerlaw", "powdercompact_cyclic", "powdercompact_heckel",
        "powdercompact_spherical_punch"}
    assert main(["check"]) == 0
    out = capsys.readouterr().out
    assert "  powerlaw  powdercompact-powerlaw  [E=1000.0, nu=0.3, sigma_y=1.0, eps0=0.01, n=0.2]" \
        in out
    assert ("  cyclic_closed_die  powdercompact-cyclic  [low_density, high_density, loops]"
            in out)
    # the comparators' column is as wide as their longest name (thornton_ning)
    assert re.search(r"\n  heckel +powdercompact-heckel ", out)
    assert any("spherical_punch" in ln and "powdercompact-spherical-punch" in ln
               and "[radius]" in ln for ln in out.splitlines())
    assert main(["models"]) == 0
    assert any(line.startswith("heckel ") for line in capsys.readouterr().out.splitlines())


def test_power_law_material_yields_at_the_law_after_upsetting(plugins):
    """A cylinder upset between frictionless walls is in homogeneous uniaxial stress: the
    Kirchhoff stress tau solves tau = sigma_y (1 + eps_p/eps0)^n with eps_p = -Ez - tau/E (the
    Hencky elastic strain tau/E), and the Cauchy stress Sz = tau / J = tau exp((1 - 2 nu) tau/E).
    Measured (2 x 2 Q4/P0, 12 increments): 1.6116737405314385 against 1.611673740531338."""
    scene = load_scene(PLUGINS / "powdercompact-powerlaw" / "upsetting.toml")
    assert type(scene.material.build()).__module__ == "powdercompact_powerlaw.material"
    history = run_scene(scene)
    assert history.status == "completed"
    Ez, Sz = history["Ez"][-1], history["Sz_sy"][-1]
    assert Ez == pytest.approx(-0.1, abs=1e-9)
    E, nu, eps0, n = 1000.0, 0.3, 0.01, 0.2
    tau = 1.0
    for _ in range(200):  # a contraction: |d tau_new / d tau| = n/(E eps0) (1 + ...)^(n-1) < 0.02
        tau = (1.0 + (-Ez - tau / E) / eps0) ** n
    assert Sz == pytest.approx(tau * math.exp((1 - 2 * nu) * tau / E), rel=1e-9)
    assert Sz > 1.6  # the law hardened it: 1.61 x the initial yield stress


def test_cyclic_load_path_loops_between_its_densities(plugins):
    """Two unload-reload loops between 0.74 and 0.75: density peaks at 0.75 three times (the
    first loading and each reload), falls to 0.74 twice, and the retreating wall leaves the
    particle (Sz = 0) before each valley; each reload comes back to the first peak's stress
    (recorded 0.5551 at level 0 with the sphere's default surface x 8 and implicit events,
    0.5748 while the line search shortened a new contact set's step onto its targets, which
    left nodes off the walls; 0.467 unrefined with landed events; to 1e-3: elastic
    shakedown)."""
    scene = load_scene(PLUGINS / "powdercompact-cyclic" / "cyclic.toml")
    assert scene.walls() == ("top", "lateral")
    history = run_scene(scene)
    assert history.status == "completed"
    d, Sz = np.asarray(history["density"]), np.asarray(history["Sz_sy"])
    inner = np.arange(1, len(d) - 1)
    peaks = inner[(d[inner] > d[inner - 1]) & (d[inner] > d[inner + 1])].tolist() + [len(d) - 1]
    valleys = inner[(d[inner] < d[inner - 1]) & (d[inner] < d[inner + 1])]
    assert len(peaks) == 3 and len(valleys) == 2  # loops = 2
    assert np.abs(d[peaks] - 0.75).max() <= 1e-9 and np.abs(d[valleys] - 0.74).max() <= 1e-9
    assert (Sz[valleys] == 0).all()
    assert np.abs(Sz[peaks] - Sz[peaks[0]]).max() <= 1e-3 * Sz[peaks[0]]
    assert Sz[peaks[0]] == pytest.approx(0.5551, abs=2e-3)


def test_heckel_comparator_predicts_its_formula(plugins):
    """Heckel: P/sigma_y = ln((1 - 0.64)/(1 - 0.8)) / (1/3) = 3 ln 1.8 at density 0.8."""
    heckel = MODELS.get("heckel")
    assert heckel.__module__ == "powdercompact_heckel.heckel"
    assert heckel().predict("Py_sy(density)", 0.8) == pytest.approx(3 * math.log(1.8), rel=1e-14)


def test_a_plugin_parameter_gets_a_built_in_error(plugins):
    def problems(data):
        with pytest.raises(SceneError) as err:
            Scene.model_validate(data)
        return err.value.problems

    closed = {"load": {"stage": [{"kind": "closed_die", "to_Ez": -0.1}]}}
    assert problems(closed | {"material": {"model": "powerlaw", "n": 2.0}}) == [
        "[material] n: must be <= 1 (got 2.0)"]
    assert problems(closed | {"material": {"model": "j2", "hardening": -1.0}}) == [
        "[material] hardening: must be >= 0 (got -1.0)"]  # the built-in's wording
    assert problems(closed | {"material": {"model": "powerlaw", "hardening": 1.0}}) == [
        '[material] hardening: only for model = "j2" (model = "powerlaw" does not take it); '
        "allowed: model, E, nu, sigma_y, eps0, n"]
    cyclic = {"kind": "cyclic_closed_die", "low_density": 0.76, "high_density": 0.75, "loops": 2}
    assert problems({"load": {"stage": [cyclic]}}) == [
        "[load.stage 1] low_density: must be below high_density (got 0.76 >= 0.75)"]
    assert problems({"load": {"stage": [cyclic | {"low_density": 0.7, "loops": 0}]}}) == [
        "[load.stage 1] loops: must be >= 1 (got 0)"]
    assert problems({"load": {"stage": [cyclic | {"low_density": 0.7, "to_density": 0.8}]}}) == [
        "[load.stage 1] to_density: a cyclic_closed_die stage takes no stop key (it ends by "
        "itself)"]


def test_two_plugins_with_one_name_are_refused(plugins, tmp_path, monkeypatch, capsys):
    """A second installed distribution (a renamed copy of the power-law package, written as pip
    writes it) registers another class as "powerlaw": refused, naming both distributions."""
    site = tmp_path / "site"
    shutil.copytree(plugins / "powdercompact_powerlaw", site / "other_powerlaw")
    info = site / "other_powerlaw-0.1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: other-powerlaw\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text(
        "[powdercompact.materials]\npowerlaw = other_powerlaw.material:PowerLawJ2\n")
    monkeypatch.syspath_prepend(str(site))
    try:
        with pytest.raises(DuplicateNameError) as err:
            MATERIALS.reload()
        assert "powdercompact-powerlaw" in str(err.value) and "other-powerlaw" in str(err.value)
        assert main(["check"]) == 1  # and again on the next look-up, from the command line
        assert "'powerlaw' is registered twice" in capsys.readouterr().err
        with pytest.raises(SceneError, match="registered twice"):
            Scene.model_validate({"material": {"model": "powerlaw"},
                                  "load": {"stage": [{"kind": "closed_die", "to_Ez": -0.1}]}})
    finally:
        monkeypatch.undo()
        forget_plugins()


def test_spherical_punch_from_its_scene_runs_the_built_in_spheres_history(plugins):
    """The installed wall class, named by the package's own scene (punch.toml), is the top wall
    and gives the built-in sphere's history to 1e-12 (same protocol, same placement)."""
    punch = load_scene(PLUGINS / "spherical_punch" / "punch.toml")
    cls = punch.wall_shapes()["top"][0]
    assert cls.__module__ == "powdercompact_spherical_punch.punch"
    assert Path(sys.modules[cls.__module__].__file__).is_relative_to(plugins)
    data = punch.to_dict()
    data["walls"]["top"] = {"shape": "sphere", "radius": data["walls"]["top"]["radius"]}
    a, b = run_scene(punch), run_scene(Scene.model_validate(data))
    assert a.status == b.status == "completed" and len(a) == len(b) > 1
    for key in a.columns:
        np.testing.assert_allclose(a[key], b[key], rtol=1e-12, atol=1e-12, err_msg=key)
