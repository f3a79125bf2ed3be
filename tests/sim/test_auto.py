"""engine="auto" (beltsync.sim.auto): a structure that is not compiled runs on the python
engine when that is quicker; `beltsync compile FILE` compiles it, and the next run (a
new model of the same structure) is compiled."""

import pytest

from beltsync import cli
from beltsync.diagram.resolve import load_model
from beltsync.sim import auto
from beltsync.sim.run import simulate
from cli_run import run_cli

DIAGRAM = """\
diagram: auto_decay
parameters: {rate: 2.0}
blocks:
  decay: {type: transfer_function, num: [1], den: [1, rate]}
  drive: {type: constant, value: 1.0}
wires:
  - drive.y -> decay.u
solver: {method: ode4, step: 1.0e-3, stop_time: 0.5}
log:
  y: decay.y
"""


def test_auto_runs_python_first_then_compiled_from_the_cache(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("BELTSYNC_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(auto, "_PYTHON_RUNS", {})
    path = tmp_path / "auto_decay.yaml"
    path.write_text(DIAGRAM)
    told = []
    first = simulate(load_model(path), progress=told.append)
    # 500 steps of two blocks: well under a second on the python engine, against a
    # compile estimate of several seconds
    assert first.engine == "python"
    assert len(told) == 1 and "python engine" in told[0] and "beltsync compile" in told[0]
    assert cli.main(["compile", str(path)]) == 0
    assert "compiled the fast path" in capsys.readouterr().err
    assert list((tmp_path / "cache").glob("bs_*.py"))
    second = simulate(load_model(path))
    assert second.engine == "compiled"
    # the same run on both engines (same blocks and loop; ode4 sums alike)
    assert abs(second["y"][-1] - first["y"][-1]) <= 1e-12
    assert cli.main(["compile", str(path)]) == 0
    assert "compiled already" in capsys.readouterr().err


def test_a_structure_run_again_and_again_is_compiled(tmp_path, monkeypatch):
    monkeypatch.setenv("BELTSYNC_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(auto, "_PYTHON_RUNS", {})
    path = tmp_path / "auto_decay.yaml"
    # a structure of its own (a second-order decay: another state count), not the one
    # the test above compiled; another method would not do: every fixed-step method of
    # a structure runs on its one compiled module
    path.write_text(DIAGRAM.replace("den: [1, rate]", "den: [1, rate, 1]"))
    paths = [simulate(load_model(path, {"rate": str(r)})).engine for r in (1, 2, 3)]
    assert paths == ["python"] * auto.REPEATS + ["compiled"]


def test_the_compile_estimate_grows_with_the_blocks():
    assert auto.compile_estimate(13) > auto.compile_estimate(5) > 0


@pytest.mark.parametrize("options, words", [
    (["--solver", "RK45"], "only fixed-step solvers"),
    (["--solver", "ode9"], "ode9"),
    (["--step", "-1e-3"], "--step"),
    (["--step", "nan"], "--step"),
    (["--step", "inf"], "--step"),
    (["--set", "rate"], "expected block.param=value"),
    (["--set", "rate="], "expected block.param=value"),
])
def test_compile_refuses_bad_options_in_one_line(tmp_path, options, words):
    path = tmp_path / "decay.yaml"
    path.write_text(DIAGRAM)
    status, out, err = run_cli("compile", path, *options)
    assert status == 2 and out == "", (status, out, err)
    assert err.count("\n") == 1 and words in err and "Traceback" not in err, err
