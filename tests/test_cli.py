"""The ``beltsync`` command: listing blocks, checking and drawing diagrams, and bad input.

Every CLI run costs an interpreter start and the import of python-control (~2-4 s here),
so the command itself runs as a real subprocess (the console script next to
``sys.executable``) for a representative set, all started at once; the many error
cases and the per-diagram checks call :func:`beltsync.cli.main` in this process with
stdout and stderr captured - the same code path minus the interpreter start.
"""

import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from beltsync.diagram.spec import file_kind

from beltsync.primitives.base import block_types
from cli_run import run_cli as run

ROOT = Path(__file__).resolve().parents[1]
DIAGRAMS = [p for p in sorted((ROOT / "diagrams").glob("*.yaml")) + sorted(
    (ROOT / "diagrams" / "examples").glob("*.yaml")) if file_kind(p) == "diagram"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def command() -> list[str]:
    """The installed console script, or ``python -m beltsync.cli`` without one."""
    script = Path(sys.executable).with_name("beltsync")
    return [str(script)] if script.exists() else [sys.executable, "-m", "beltsync.cli"]


LOOP = """\
diagram: lag_loop
parameters:
  k: 2
  tau: 0.5
blocks:
  ref: {type: step, step_time: 0, final: 1}
  err: {type: sum, signs: "+-"}
  ctrl: {type: gain, K: k}
  plant: {type: integrator}
  fb: {type: gain, K: 1/tau}
wires:
  - ref.y -> err.u1
  - fb.y -> err.u2
  - err.y -> ctrl.u
  - ctrl.y -> plant.u
  - plant.y -> fb.u
solver: {method: ode5, step: 1e-3, stop_time: 2}
log: [plant.y]
"""


def mutated(old: str, new: str) -> str:
    assert old in LOOP, old
    return LOOP.replace(old, new)


# -- real processes ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def processes(tmp_path_factory):
    """Run a few real ``beltsync`` processes at the same time; results by name."""
    folder = tmp_path_factory.mktemp("cli")
    bad = folder / "bad.yaml"
    bad.write_text(mutated("{type: gain, K: k}", "{type: gian, K: k}"))
    engagement = ROOT / "diagrams" / "engagement.yaml"
    runs = {
        "blocks_json": ["blocks", "--json"],
        "draw_bad": ["draw", bad, "-o", folder / "bad.png"],
        "closed_pipe": ["check", engagement],
    }
    started = {}
    for name, argv in runs.items():
        started[name] = subprocess.Popen(command() + [str(a) for a in argv],
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                         cwd=folder)
    # the reader of this one goes away before anything is written
    started["closed_pipe"].stdout.close()
    results = {}
    for name, process in started.items():
        if name == "closed_pipe":
            err = process.stderr.read()
            process.wait(timeout=120)
            results[name] = (process.returncode, b"", err)
        else:
            out, err = process.communicate(timeout=120)
            results[name] = (process.returncode, out, err)
    return folder, results


def test_real_blocks_json_lists_every_type(processes):
    _, results = processes
    status, out, err = results["blocks_json"]
    assert status == 0 and err == b""
    described = json.loads(out)
    assert isinstance(described, list)
    assert all(isinstance(d, dict) and {"name", "inputs", "outputs", "states", "params"}
               <= set(d) for d in described)
    assert [d["name"] for d in described] == list(block_types())
    for d in described:
        for kind in ("inputs", "outputs", "states"):
            assert all({"name", "size", "unit"} <= set(s) for s in d[kind])
        assert all({"name", "default", "unit", "domain"} <= set(p) for p in d["params"])


def test_real_bad_input_exits_2_with_one_line(processes):
    folder, results = processes
    status, out, err = results["draw_bad"]
    assert status == 2 and out == b""
    lines = err.decode().splitlines()
    assert len(lines) == 1 and "Traceback" not in err.decode()
    assert re.search(r"bad\.yaml:8: blocks\.ctrl\.type: unknown block type 'gian'; "
                     r"did you mean 'gain'", lines[0]), lines[0]
    assert not (folder / "bad.png").exists()


def test_real_closed_pipe_is_quiet(processes):
    # `beltsync check FILE | head` must not end in a BrokenPipeError traceback
    _, results = processes
    status, _, err = results["closed_pipe"]
    assert err == b"" and status != 0


# -- blocks, check, draw in this process ---------------------------------------------------
def test_blocks_lists_every_registered_type():
    status, out, err = run("blocks")
    assert status == 0 and err == ""
    headers = [line.split(":")[0] for line in out.splitlines()
               if line and not line.startswith(" ")]
    assert headers == list(block_types())
    for kind in block_types().values():
        for signal in kind.inputs:
            assert f"input  {signal.name}[" in out


@pytest.mark.parametrize("path", DIAGRAMS, ids=lambda p: p.stem)
def test_check_each_diagram(path):
    status, out, err = run("check", path)
    assert status == 0 and err == ""
    assert out.startswith(f"diagram {path.stem} ({path}): ")
    assert "wires:" in out and "evaluation order (outputs, feedthrough respected):" in out
    # every wire of the top level is listed with its line
    text = path.read_text()
    for line_number, line in enumerate(text.splitlines(), start=1):
        wire = re.match(r"\s*- (\w+\.\w+) -> (\w+\.\w+)\s*$", line)
        if wire:
            assert f"  {wire[1]} -> {wire[2]}   (line {line_number})" in out


@pytest.mark.parametrize("expand, suffix", [(False, "png"), (True, "svg")])
def test_draw_writes_the_file(tmp_path, expand, suffix):
    out_file = tmp_path / f"x.{suffix}"
    argv = ["draw", ROOT / "diagrams" / "engagement.yaml", "-o", out_file]
    status, out, err = run(*(argv + (["--expand"] if expand else [])))
    assert status == 0 and err == ""
    assert out.strip() == f"wrote {out_file}"
    data = out_file.read_bytes()
    assert len(data) > 1000
    if suffix == "png":
        assert data.startswith(PNG_MAGIC)
    else:
        assert b"<svg" in data[:2000]
    assert sorted(p.name for p in tmp_path.iterdir()) == [out_file.name]   # no temp file


# -- bad input ---------------------------------------------------------------------------
SELFIE = """\
block: selfie
inputs: {u: [inner.u]}
outputs: {y: inner.y}
blocks:
  inner: {type: selfie}
"""
USES_SELFIE = """\
diagram: top
blocks:
  c: {type: constant, value: [1]}
  s: {type: selfie}
wires:
  - c.y -> s.u
"""

# (id, diagram text, extra files, --set arguments, pattern of the one line on stderr
# after "beltsync: ")
BAD_INPUT = [
    ("yaml_syntax", mutated('signs: "+-"}', 'signs: "+-"'), {}, [],
     r"^d\.yaml:[78]: YAML syntax error: "),
    ("unknown_type", mutated("{type: gain, K: k}", "{type: gian, K: k}"), {}, [],
     r"^d\.yaml:8: blocks\.ctrl\.type: unknown block type 'gian'; did you mean 'gain'"),
    ("unknown_port", mutated("- err.y -> ctrl.u", "- err.y -> ctrl.v"), {}, [],
     r"^d\.yaml:14: wires\[2\]: ctrl\.v: block 'ctrl' \(gain\) has no input 'v' "
     r"\(inputs: u\)"),
    ("unknown_port_suggestion", mutated("- ref.y -> err.u1", "- ref.y -> err.u3"), {}, [],
     r"^d\.yaml:12: wires\[0\]: err\.u3: .*has no input 'u3'; did you mean 'u[12]'"),
    ("unknown_parameter", mutated("{type: integrator}", "{type: integrator, intial: 1}"),
     {}, [], r"^d\.yaml:9: blocks\.plant\.intial: .*unknown parameter 'intial'; "
     r"did you mean 'initial'"),
    ("duplicate_block", mutated("  fb: {type: gain, K: 1/tau}\n",
                                "  fb: {type: gain, K: 1/tau}\n  fb: {type: gain}\n"),
     {}, [], r"^d\.yaml:11: 'fb' is given twice \(first on line 10\)"),
    ("wired_twice", mutated("  - plant.y -> fb.u\n", "  - plant.y -> fb.u\n  - ref.y -> fb.u\n"),
     {}, [], r"^d\.yaml:17: wires: fb\.u is wired twice: from plant\.y \(line 16\) "
     r"and from ref\.y"),
    ("unwired", mutated("  - plant.y -> fb.u\n", ""), {}, [],
     r"^d\.yaml:10: blocks\.fb: fb\.u is not wired"),
    ("size_mismatch", mutated("{type: step, step_time: 0, final: 1}",
                              "{type: constant, value: [1, 2]}"), {}, [],
     r"^d\.yaml:12: wires\[0\]: ref\.y -> err\.u1: sizes differ \(2 elements to 1\)"),
    ("self_including", USES_SELFIE, {"selfie.yaml": SELFIE}, [],
     r"^selfie\.yaml:5: blocks\.inner\.type: composite block includes itself: "
     r"selfie -> selfie"),
    ("bad_expression", mutated("K: 1/tau}", "K: 1/tau * bogus}"), {}, [],
     r"^d\.yaml:10: blocks\.fb\.K: expression '1/tau \* bogus': unknown name 'bogus'"),
    ("forbidden_call", mutated("K: 1/tau}", "K: __import__('os')}"), {}, [],
     r"^d\.yaml:10: blocks\.fb\.K: expression .*calling '__import__' is not allowed"),
    ("object_tag", mutated("K: 1/tau}", "K: !!python/object/apply:os.system [ls]}"), {}, [],
     r"^d\.yaml:10: YAML tag 'tag:yaml\.org,2002:python/object/apply:os\.system' "
     r"is not allowed"),
    ("control_character", mutated("K: 1/tau}", "K: 1/tau\x01}"), {}, [],
     r"^d\.yaml:10: YAML syntax error: .*#x0001"),
    ("non_positive_step", mutated("step: 1e-3", "step: 0"), {}, [],
     r"^d\.yaml:17: solver\.step: must be positive, got 0"),
    ("non_positive_stop_time", mutated("stop_time: 2", "stop_time: -1"), {}, [],
     r"^d\.yaml:17: solver\.stop_time: must be positive, got -1"),
    ("algebraic_loop", mutated("{type: integrator}", "{type: gain, K: 1}"), {}, [],
     r"^d\.yaml:\d+: blocks\.\w+: algebraic loop through ctrl, err, fb, plant: "),
    ("set_syntax", LOOP, {}, ["--set", "k"], r"^--set 'k': expected block\.param=value"),
    ("set_empty_value", LOOP, {}, ["--set", "k="], r"^--set 'k=': expected"),
    ("set_unknown_block", LOOP, {}, ["--set", "ctlr.K=2"],
     r"^d\.yaml: ctlr: --set ctlr\.\.\.: no block or parameter 'ctlr'; did you mean 'ctrl'"),
    ("set_unknown_parameter", LOOP, {}, ["--set", "kk=2"],
     r"^d\.yaml: kk: --set kk: the diagram has no parameter 'kk'"),
    ("set_bad_value", LOOP, {}, ["--set", "ctrl.K=1/0"],
     r"^--set: ctrl\.K: expression '1/0': cannot evaluate"),
]


@pytest.mark.parametrize("verb", ["check", "draw"])
@pytest.mark.parametrize("case", BAD_INPUT, ids=[case[0] for case in BAD_INPUT])
def test_bad_input_exits_2_with_one_line(tmp_path, monkeypatch, verb, case):
    _, text, extra, set_args, pattern = case
    monkeypatch.chdir(tmp_path)                 # messages name the file as given: d.yaml
    Path("d.yaml").write_text(text)
    for name, body in extra.items():
        Path(name).write_text(textwrap.dedent(body))
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = [verb, "d.yaml", *set_args] + (["-o", "out.png"] if verb == "draw" else [])
    status, out, err = run(*argv)
    assert status == 2
    assert out == ""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("beltsync: ")
    assert re.search(pattern, lines[0][len("beltsync: "):]), lines[0]
    # nothing written, not even a temporary file
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_draw_refuses_an_unknown_format(tmp_path):
    status, out, err = run("draw", ROOT / "diagrams" / "examples" / "dc_motor.yaml", "-o",
                           tmp_path / "x.txt")
    assert (status, out) == (2, "")
    assert err.strip() == f"beltsync: -o {tmp_path / 'x.txt'}: expected a .png, .pdf or .svg file"
    assert list(tmp_path.iterdir()) == []


def test_usage_errors_exit_2_with_one_line():
    for argv in (["nonsense"], ["check"], ["draw", "d.yaml"]):
        status, out, err = run(*argv)
        assert status == 2 and out == "", argv
        assert len(err.splitlines()) == 1 and err.startswith("beltsync: "), err


# -- bench ----------------------------------------------------------------------------
def test_bench_json_has_the_issues_keys_and_consistent_figures():
    """A quick bench (every run ends at 5 ms of the engagement): the keys the issue
    names, the ratio is what it says, the two paths agree, the Monte Carlo ran. No
    speed is asserted: speeds are measured, not tested."""
    status, out, _ = run("bench", "--json", "--runs", "4", "--warm", "2", "--jobs", "1",
                         "--stop-time", "0.005")
    assert status == 0
    report = json.loads(out)
    for key in ("reference_s", "fast_first_s", "fast_warm_s", "fast_warm_cpu_s", "ratio",
                "max_abs_diff", "monte_carlo", "fused_warm_s", "generic_over_fused"):
        assert key in report, key
    assert report["case"] == "configuration 1 to t = 0.005 s" and report["steps"] == 51
    assert len(report["fast_warm_all_s"]) == 2
    # ratios of the reported times, divided again here: round-off only
    assert report["ratio"] == pytest.approx(report["reference_s"] / report["fast_warm_s"])
    assert report["generic_over_fused"] == pytest.approx(report["fast_warm_s"]
                                                         / report["fused_warm_s"])
    # the two paths agree to round-off over 50 steps (1e-9 relative is the tested bound)
    assert report["max_abs_diff"] < 1e-6
    mc = report["monte_carlo"]
    assert (mc["runs"], mc["jobs"], mc["catches"]) == (4, 1, 0)    # no catch by 5 ms
    assert mc["runs_per_s"] == pytest.approx(mc["runs"] / mc["seconds"])


@pytest.mark.parametrize("argv, message", [
    (("--runs", "-1"), "--runs -1: must be at least 0"),
    (("--warm", "0"), "--warm 0: must be at least 1"),
    (("--jobs", "-2"), "--jobs -2: must be at least 0"),
    (("--stop-time", "soon"), "--stop-time 'soon': expected a number"),
    (("--stop-time", "-1"), "--stop-time '-1': must be a positive number"),
])
def test_bench_bad_options_exit_2(argv, message):
    status, out, err = run("bench", *argv)
    assert status == 2 and message in err and "Traceback" not in err and out == ""


def test_generic_options_name_no_paper_block(tmp_path):
    """--feedforward is gone from the generic CLI (it assumed a block named
    'controller'); --set controller.feedforward=false does it on diagrams that have one."""
    status, out, err = run("step", "joint_speed_loop", "--no-feedforward")
    assert status == 2 and out == "" and err.count("\n") == 1
    assert "unrecognized arguments: --no-feedforward" in err
