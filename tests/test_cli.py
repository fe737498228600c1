"""The command line and the files a run writes (history.csv, run.json).

Requirements: bad input exits 2 with one "powdercompact: error:" message, no traceback and no
output directory; a failed run exits 1; history.csv exists only for a run that finished and
reads back bit for bit; run.json is written whole or not at all.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from powdercompact.cli import main
from powdercompact.errors import SolverFailure
from powdercompact.io.history import HISTORY_COLUMNS, INTEGER_COLUMNS, HistoryWriter, read_history
from powdercompact.io.runinfo import read_run_json, write_run_json
from powdercompact.scene import load_scene

ROOT = Path(__file__).parents[1]
EXAMPLE = ROOT / "examples" / "scenes" / "closed_die.toml"
STAGE = '[[load.stage]]\nkind = "closed_die"\nto_Ez = -0.3\n'
BAD_SCENES = {
    "unknown-table": "[foo]\nx = 1\n" + STAGE,
    "unknown-key": "[stepping]\nmax_incremnt = 0.1\n" + STAGE,
    "wrong-type": '[mesh]\nlevel = "3"\n' + STAGE,
    "out-of-range": "[stepping]\nmax_increment = -1.0\n" + STAGE,
    "closed-die-past-full": '[[load.stage]]\nkind = "closed_die"\nto_Ez = -0.5\n',
    "isostatic-past-full": '[[load.stage]]\nkind = "isostatic"\nto_Ez = -0.2\n',
    "density-1": '[[load.stage]]\nkind = "closed_die"\nto_density = 1.0\n',
    "stop-key": '[[load.stage]]\nkind = "closed_die"\nto_Er = -0.1\n',
    "walls": '[walls]\nlateral = true\n[[load.stage]]\nkind = "uniaxial"\nto_Ez = -0.1\n',
    "pair": '[mesh]\nelement = "Q4"\npressure = "P1"\n' + STAGE,
    "mesh-file": '[geometry]\nkind = "mesh"\nsection = "axisymmetric"\nfile = "no.msh"\n' + STAGE,
    "syntax": STAGE + "to_Ez = = 1\n",
}
NEEDLES = {
    "unknown-table": "[foo]", "unknown-key": "[stepping] max_incremnt",
    "wrong-type": "[mesh] level", "out-of-range": "[stepping] max_increment",
    "closed-die-past-full": "[load.stage 1] to_Ez", "isostatic-past-full": "[load.stage 1] to_Ez",
    "density-1": "[load.stage 1] to_density", "stop-key": "[load.stage 1] to_Er",
    "walls": "[walls] lateral", "pair": "[mesh] pressure", "mesh-file": "[geometry] file",
    "syntax": "line 4",
}


@pytest.fixture
def fake_runner(monkeypatch):
    """Stand in for powdercompact.runner: records its calls, or raises what it is told to."""
    import powdercompact.runner as real

    module = types.ModuleType("powdercompact.runner")
    module.__path__ = list(real.__path__)  # its submodules (build, preflight) stay the real ones
    module.calls, module.raises = [], None

    def run_scene(scene, out_dir, progress, prepared=None):
        module.calls.append((scene, Path(out_dir), progress))
        if module.raises is not None:
            raise module.raises

    module.run_scene = run_scene
    monkeypatch.setitem(sys.modules, "powdercompact.runner", module)
    return module


@pytest.mark.parametrize("name", sorted(BAD_SCENES))
@pytest.mark.parametrize("command", ["run", "check"])
def test_bad_scene_exits_2_and_writes_nothing(tmp_path, capsys, fake_runner, name, command):
    scene = tmp_path / "bad.toml"
    scene.write_text(BAD_SCENES[name])
    out = tmp_path / "out"
    argv = [command, str(scene)] + (["--out", str(out)] if command == "run" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("powdercompact: error: invalid scene") and str(scene) in err
    assert NEEDLES[name] in err and "Traceback" not in err
    assert not out.exists() and not fake_runner.calls


def test_missing_scene_file_exits_2(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "absent.toml"), "--out", str(out)]) == 2
    assert "no such scene file" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("argv", [[], ["run", "x.toml"], ["frobnicate"],
                                  ["paper", "--out", "p", "--scheduler", "localhost:8786"]])
def test_bad_arguments_exit_2(argv, capsys):
    assert main(argv) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_help_exits_0(capsys):
    assert main(["--help"]) == 0
    assert "run" in capsys.readouterr().out


def test_check_prints_a_summary(capsys):
    assert main(["check", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "closed_die to Ez = -0.35" in out and "top, lateral" in out


def test_run_validates_then_hands_over(tmp_path, capsys, fake_runner):
    out = tmp_path / "runs" / "cd"
    assert main(["run", str(EXAMPLE), "--out", str(out), "--quiet"]) == 0
    ((scene, out_dir, progress),) = fake_runner.calls
    assert scene == load_scene(EXAMPLE) and out_dir == out and progress is False
    assert out.is_dir()


def test_solver_failure_exits_1_with_its_message(tmp_path, capsys, fake_runner):
    fake_runner.raises = SolverFailure("no convergence at Ez = -0.31 after 10 cut-backs")
    assert main(["run", str(EXAMPLE), "--out", str(tmp_path / "out"), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err == "powdercompact: error: no convergence at Ez = -0.31 after 10 cut-backs\n"


def test_out_that_is_a_file_exits_2(tmp_path, capsys, fake_runner):
    (tmp_path / "taken").write_text("")
    assert main(["run", str(EXAMPLE), "--out", str(tmp_path / "taken")]) == 2
    assert "not a directory" in capsys.readouterr().err and not fake_runner.calls


def test_render_of_a_missing_directory_exits_2(tmp_path, capsys):
    assert main(["render", str(tmp_path / "nothing")]) == 2
    assert "no such run directory" in capsys.readouterr().err


def test_paper_passes_its_options(tmp_path, monkeypatch):
    module = types.ModuleType("powdercompact.paper.reproduce")
    seen = {}
    module.run_paper = lambda out, **kw: seen.update(out=out, **kw)
    monkeypatch.setitem(sys.modules, "powdercompact.paper.reproduce", module)
    argv = ["paper", "--out", str(tmp_path), "--quick", "--scheduler", "tcp://10.0.0.5:8786"]
    assert main(argv) == 0
    assert seen == {"out": tmp_path, "quick": True, "fresh": False,
                    "scheduler": "tcp://10.0.0.5:8786", "smooth": False}
    assert main(["paper", "--out", str(tmp_path), "--smooth"]) == 0
    assert seen["smooth"] is True and seen["quick"] is False


def test_models_lists_the_comparators(capsys):
    assert main(["models"]) == 0
    assert capsys.readouterr().out.startswith("name")


def test_as_a_process_bad_scene_has_no_traceback(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text(BAD_SCENES["isostatic-past-full"])
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "powdercompact.cli", "run", str(scene),
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr and "[load.stage 1] to_Ez" in done.stderr
    assert not out.exists()


# --- history.csv and run.json --------------------------------------------------------------


def _rows(n: int, seed: int = 0) -> list[dict]:
    rng = np.random.default_rng(seed)
    rows = []
    for step in range(1, n + 1):
        row = {c: float(rng.standard_normal() * 10.0 ** rng.integers(-12, 12))
               for c in HISTORY_COLUMNS}
        row.update({c: int(rng.integers(1, 9)) for c in INTEGER_COLUMNS})
        row.update(step=step, Ez=np.float64(-step / 7))
        rows.append(row)
    rows[0]["a_R0"] = math.nan  # no contact yet
    rows[-1]["Sz_sy"] = 1 / 3
    return rows


def test_history_round_trips_exactly(tmp_path):
    path = tmp_path / "history.csv"
    rows = _rows(25)
    with HistoryWriter(path, HISTORY_COLUMNS) as writer:
        assert writer.part.name == "history.csv.part"
        for row in rows:
            writer.write(row)
            assert not path.exists()  # only a finished run has a history.csv
    assert path.exists() and not writer.part.exists()
    back = read_history(path)
    assert list(back) == list(HISTORY_COLUMNS)
    assert back["step"].dtype == np.int64 and back["Ez"].dtype == np.float64
    for c in HISTORY_COLUMNS:
        expected = np.array([float(r[c]) for r in rows])
        np.testing.assert_array_equal(back[c], expected)  # bit for bit, nan included


def test_failed_run_leaves_no_history_csv(tmp_path):
    path = tmp_path / "history.csv"
    writer = HistoryWriter(path, ["step", "Ez", "density"])
    writer.write({"step": 1, "Ez": -1e-3, "density": 0.6673})
    assert writer.close(success=False) == writer.part
    assert not path.exists() and writer.part.exists()
    assert read_history(writer.part)["density"].tolist() == [0.6673]  # what it had done


def test_history_closed_by_an_exception_stays_part(tmp_path):
    path = tmp_path / "history.csv"
    with pytest.raises(RuntimeError), HistoryWriter(path, ["step", "Ez"]) as writer:
        writer.write({"step": 1, "Ez": -0.001})
        raise RuntimeError("solver died")
    assert not path.exists() and writer.part.exists()


def test_history_keeps_design_order_and_refuses_strangers(tmp_path):
    writer = HistoryWriter(tmp_path / "h.csv", ["density", "step", "Ez"])
    assert writer.columns == ("step", "Ez", "density")
    with pytest.raises(ValueError, match="unexpected"):
        writer.write({"step": 1, "Ez": 0.0, "density": 0.7, "extra": 1.0})
    writer.close(success=True)
    assert read_history(tmp_path / "h.csv")["Ez"].shape == (0,)
    with pytest.raises(ValueError, match="unknown: Lz"):
        HistoryWriter(tmp_path / "h2.csv", ["step", "Lz"])


def test_history_drops_a_row_cut_short_by_a_kill(tmp_path):
    part = tmp_path / "history.csv.part"
    part.write_text("step,Ez\n1,-0.001\n2,-0.0")
    assert read_history(part)["step"].tolist() == [1]


def test_run_json_is_complete(tmp_path):
    scene = load_scene(EXAMPLE).to_dict()
    path = write_run_json(tmp_path / "run.json", scene, status="success", wall_time_s=12.5,
                          increments=40, iterations=130, cutbacks=2,
                          extra={"final": {"density": np.float64(0.946), "a_R0": math.nan}})
    info = read_run_json(path)
    assert info["scene"] == scene and info["status"] == "success"
    assert (info["increments"], info["iterations"], info["cutbacks"]) == (40, 130, 2)
    assert {"python", "numpy", "scipy", "powdercompact"} <= set(info["versions"])
    assert info["final"] == {"density": 0.946, "a_R0": None}
    json.loads(path.read_text())  # strict JSON
    assert list(tmp_path.iterdir()) == [path]  # no temporary left behind


def test_run_json_refuses_clashing_extra(tmp_path):
    with pytest.raises(ValueError, match="clash"):
        write_run_json(tmp_path / "run.json", {}, status="failed", wall_time_s=0, increments=0,
                       iterations=0, cutbacks=0, extra={"scene": 1})
    assert not (tmp_path / "run.json").exists()
