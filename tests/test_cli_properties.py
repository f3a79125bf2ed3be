"""Property-based tests of every subcommand: whatever the diagram, the ``--set`` values
and the options, ``beltsync.cli.main(argv)`` keeps the promise of README "What is
promised":

- exit 0 with output on stdout (stderr holds progress lines ``beltsync: ...`` at most);
- exit 2 with exactly one line ``beltsync: FILE[:LINE]: [FIELD: ]what is wrong`` (or a
  bad option named: ``--stop-time``, ``argument --seed``, ...);
- exit 3 with exactly one line naming the run's trouble (``flag``, ``nonfinite``,
  ``failed``);

never a traceback, an internal error (70), a raw warning, more than
:data:`TIME_LIMIT` seconds or :data:`MEMORY_LIMIT` bytes more peak memory.

The diagrams are those of the loader's property tests (``tests/diagram/
test_properties.py``: hostile generated diagrams, near-valid chains, mutated shipped
files, imported, not copied), the chains also with declared inputs and outputs (for
``step`` and ``bode``), tiny studies of a chain for ``report``, and one loop on the
compiled engine (a compile per structure: one structure). ``make test`` runs the default
profile (90 cases a test, fewer for report and compiled: 300 in all); ``make fuzz`` the
``fuzz`` profile (3,200 a test: 10,488 in all). :data:`TALLY` counts every case by
command and status, printed at the end with ``-s``.
"""

import contextlib
import io
import os
import resource
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).parent / "diagram"))   # the loader's generators
from test_properties import (DIAGRAMS, HOSTILE_TEXT, NAMES, NUMBERS,  # noqa: E402
                             SET_VALUES, diagrams, mutations, near_valid)

from beltsync.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "blocks"

PROFILE = os.environ.get("BELTSYNC_HYPOTHESIS_PROFILE", "default")
#: cases per test: 4 tests (the report's a sixth of this), about 300 in all by default,
#: 10,000 in `make fuzz`; BELTSYNC_CLI_CASES sets another number
CASES = int(os.environ.get("BELTSYNC_CLI_CASES",
                           {"default": 90, "fuzz": 3200}.get(PROFILE, 90)))
CLI_SETTINGS = settings(max_examples=CASES, deadline=None, derandomize=PROFILE != "fuzz",
                        database=None,
                        suppress_health_check=[HealthCheck.too_slow,
                                               HealthCheck.data_too_large,
                                               HealthCheck.filter_too_much])

#: A case may take this long (s): the slowest generated case (a reference run or a
#: report of a small chain) takes a few seconds on this loaded 2-core machine, a hang
#: takes forever.
TIME_LIMIT = 60.0
#: A case may raise the process's peak memory by this much (bytes): a small diagram
#: needs a few MB; the blow-ups of issue 11 (alias bombs, /dev/zero, huge sizes) took GB.
MEMORY_LIMIT = 512 * 2 ** 20
#: (command, exit status) of every case.
TALLY: Counter = Counter()

STATUS_KNOWN = {0, 2, 3}


def peak_rss() -> int:
    """The process's peak resident memory (bytes; Linux gives KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def keeps_the_promise(argv: list, places: list[str]) -> int:
    """Run ``beltsync ARGV`` in this process and check the promise; returns the status.
    `places`: the files a one-line refusal may name."""
    out, err = io.StringIO(), io.StringIO()
    before, started = peak_rss(), time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exit_:              # argparse's own refusals
            status = exit_.code
    elapsed = time.perf_counter() - started
    stdout, stderr = out.getvalue(), err.getvalue()
    command = str(argv[0])
    TALLY[command, status] += 1
    shown = f"beltsync {' '.join(map(str, argv))}\nstatus {status}\nstderr {stderr!r}"
    assert status in STATUS_KNOWN, shown
    assert "Traceback" not in stderr and "Warning:" not in stderr, shown
    lines = stderr.splitlines()
    assert all(line.startswith("beltsync: ") for line in lines), shown
    if status == 0:
        assert stdout.strip(), shown
    else:
        assert len(lines) == 1 and stderr.endswith("\n"), shown
        text = lines[0][len("beltsync: "):]
        if status == 2:
            assert (text.startswith(("--", "-o ", "argument ", "the following arguments"))
                    or any(text.startswith(p + ":") for p in places)), shown
        else:
            assert " ended with " in text, shown
            assert any(f"ended with {r}" in text for r in ("flag", "nonfinite", "failed"))
    assert elapsed < TIME_LIMIT, f"{elapsed:.1f} s\n{shown}"
    assert peak_rss() - before < MEMORY_LIMIT, shown
    return status


def places_in(folder: Path) -> list[str]:
    return ([str(p) for p in Path(folder).rglob("*.yaml")]
            + [str(p) for p in LIBRARY.glob("*.yaml")] + [str(p) for p in DIAGRAMS])


# -- options ------------------------------------------------------------------------------
SOLVERS = ["ode1", "ode2", "ode3", "ode4", "ode5", "RK45", "DOP853", "LSODA"]
SHORT = st.sampled_from(["0.001", "0.003", "0.01", "0.05"])
HOSTILE_OPTION = st.sampled_from(["0", "-1", "nan", "inf", "1e308", "abc", "1e-320",
                                  "1e-12", "(-1)**0.5"])
# (an empty --stop-time means the diagram's, which may be 10^8 steps: a long run asked
# for, not a hang)
TIMES = st.composite(lambda draw: sometimes_hostile(draw, SHORT, HOSTILE_OPTION, 6))()
STEPS = st.one_of(st.sampled_from(["0.001", "0.0005"]), HOSTILE_OPTION, st.just(""))
SEEDS = st.one_of(st.integers(0, 50).map(str), st.sampled_from(["-3", "1.5", "x",
                                                                str(2 ** 60)]))


@st.composite
def set_options(draw, keys):
    """``--set KEY=VALUE`` pairs: mostly a number for one of the diagram's numeric
    parameters (so that most cases reach the run), now and then any key with a hostile
    value or form. `keys`: ``(numeric keys, all keys)``."""
    numeric, every = keys
    argv = []
    for _ in range(draw(st.integers(0, 2))):
        if numeric and not rarely(draw, 4):
            key = draw(st.sampled_from(numeric))
            value = str(draw(st.integers(0, 9))) if key == "seed" else repr(draw(NUMBERS))
        else:
            key = draw(st.sampled_from(every + ["nope", "a..b", ""]))
            value = draw(SET_VALUES)
        argv += ["--set", f"{key}={value}"]
    if rarely(draw, 20):
        argv += ["--set", draw(st.sampled_from(["novalue", "=1", "k=", "a b=1"]))]
    return argv


def chain_keys(data: dict) -> tuple[list[str], list[str]]:
    """The ``--set`` keys of a generated diagram: those of its numeric values, all."""
    numeric, every = [], ["seed"]
    if isinstance(data.get("seed"), int) and not isinstance(data.get("seed"), bool):
        numeric.append("seed")
    for name, body in (data.get("blocks") or {}).items():
        if isinstance(body, dict):
            for key, value in body.items():
                if key == "type":
                    continue
                every.append(f"{name}.{key}")
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    numeric.append(f"{name}.{key}")
    return numeric, every


def rarely(draw, one_in: int) -> bool:
    """True about one time in `one_in`. (Hypothesis draws the ends of an integer range
    far more often than the rest, so ``integers(0, n) == 0`` would be true often: the
    two middle values of ``0 .. 2 one_in - 1`` are not favoured.)"""
    return draw(st.integers(0, 2 * one_in - 1)) in (one_in - 1, one_in)


def sometimes_hostile(draw, plausible, hostile, one_in=5):
    """`plausible` drawn, or about one time in `one_in` `hostile`."""
    return draw(hostile if rarely(draw, one_in) else plausible)


@st.composite
def simulate_options(draw, engines=("python", "reference")):
    argv = ["--engine", draw(st.sampled_from(engines)), "--stop-time", draw(TIMES)]
    if draw(st.booleans()):
        argv += ["--solver", draw(st.sampled_from(SOLVERS + ["ode45", "nope"]))]
    if rarely(draw, 4):
        argv += ["--step", draw(STEPS)]
    if rarely(draw, 4):
        argv += ["--seed", sometimes_hostile(draw, st.integers(0, 50).map(str), SEEDS)]
    if draw(st.booleans()):
        argv += ["--json"]
    return argv


# -- runnable loops: diagrams that load, whose runs may end well or in trouble ---------
FORWARD = {"gain": {"K": NUMBERS},
           "integrator": {"initial": NUMBERS},
           "saturation": {"lower": st.just(-1.0), "upper": st.sampled_from([0.5, 2.0])},
           "transfer_function": {"num": st.sampled_from([[1], [2, 1]]),
                                 "den": st.sampled_from([[1, 1], [1, 2, 1], [0.01, 1],
                                                         [1, -1]])},
           "math_function": {"function": st.sampled_from(["square", "exp", "sqrt", "log",
                                                          "reciprocal", "tan", "sinh"])},
           "zero_order_hold": {"sample_time": st.sampled_from([1e-3, 2e-3])}}


@st.composite
def loops(draw):
    """A source into ``err = src - feedback`` and a chain of plausible blocks whose
    last output is fed back (or not): stable, unstable, saturated, overflowing or
    domain errors (log of a negative number), with now and then a flag or a stop
    condition. Such a diagram loads; its run is what is tried."""
    source = draw(st.sampled_from(["constant", "step", "clock", "uniform_noise"]))
    blocks = {"src": {"type": source}}
    if source == "constant":
        blocks["src"]["value"] = draw(st.one_of(NUMBERS, st.sampled_from([1e300, -1e300])))
    elif source == "uniform_noise":
        blocks["src"].update(sample_time=1e-3, seed=draw(st.integers(0, 5)))
    blocks["err"] = {"type": "sum", "signs": draw(st.sampled_from(["+-", "++"]))}
    names, wires = [], ["src.y -> err.u1"]
    previous = "err"
    for k in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(sorted(FORWARD)))
        name = f"b{k}"
        blocks[name] = {"type": kind, **{p: draw(v) for p, v in FORWARD[kind].items()}}
        wires.append(f"{previous}.y -> {name}.u")
        names.append(name)
        previous = name
    feedback = draw(st.booleans())
    if feedback:                  # a state on the loop, so that it is not algebraic
        blocks["plant"] = draw(st.sampled_from([
            {"type": "integrator"}, {"type": "transfer_function", "num": [1],
                                     "den": [0.01, 1]}]))
        wires += [f"{previous}.y -> plant.u", "plant.y -> err.u2"]
        names.append("plant")
        previous = "plant"
    else:
        wires.append("src.y -> err.u2")
    data = {"diagram": "loop", "blocks": blocks, "wires": wires,
            "solver": {"method": draw(st.sampled_from(["ode5", "ode4", "ode1", "RK45"])),
                       "step": 1e-3, "stop_time": 0.05},
            "log": [f"{n}.y" for n in ["err", *names]]}
    if not rarely(draw, 5):
        data["seed"] = draw(st.integers(0, 5))
    if rarely(draw, 4):
        data["fail_on"] = [f"{draw(st.sampled_from(names))}.y"]
    if rarely(draw, 4):
        data["stop"] = {"signal": f"{previous}.y", "above": draw(NUMBERS)}
    return data


# -- a chain with declared ports, for step and bode ------------------------------------
@st.composite
def chains_with_ports(draw):
    """A runnable loop or a near-valid chain whose source is (mostly) replaced by a
    declared input ``u`` and whose last block is the output ``y``: what step and bode
    linearize."""
    data = draw(st.one_of(loops(), loops(), near_valid()))
    blocks = data["blocks"]
    source = next(iter(blocks))
    if not rarely(draw, 5):                       # mostly: the source goes
        del blocks[source]
        prefix = f"{source}."
        fed = [w.split("->")[1].strip() for w in data["wires"] if w.startswith(prefix)]
        data["wires"] = [w for w in data["wires"] if not w.startswith(prefix)]
        data["log"] = [entry for entry in data["log"] if not entry.startswith(prefix)]
        for key in ("stop", "fail_on"):
            if prefix in str(data.get(key)):
                del data[key]
        data["inputs"] = {"u": fed}
    last = data["log"][-1].split(".")[0] if data["log"] else sorted(blocks)[-1]
    data["outputs"] = {"y": f"{last}.y"}
    return data


def write(folder: Path, data, name="d.yaml") -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
    return path


# -- the tests ------------------------------------------------------------------------------
@CLI_SETTINGS
@given(st.one_of(loops(), loops(), near_valid(), diagrams()), st.data())
def test_check_simulate_and_draw_keep_the_promise(data, choose):
    """Generated diagrams (runnable loops, near-valid chains, hostile ones) through ``check``,
    ``draw --layout-json`` and ``simulate`` with short stop times, the python and
    reference engines and every solver."""
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        path = write(folder, data)
        sets = choose.draw(set_options(chain_keys(data)))
        command = choose.draw(st.sampled_from(["check", "simulate", "simulate", "draw"]))
        if command == "simulate":
            argv = ["simulate", path, *sets, *choose.draw(simulate_options())]
            if rarely(choose.draw, 4):
                argv += ["--out", folder / "out"]
        elif command == "draw":
            argv = ["draw", path, *sets, "--layout-json"]
            if choose.draw(st.booleans()):
                argv += ["--expand"]
        else:
            argv = ["check", path, *sets]
        keeps_the_promise(argv, places_in(folder))


@CLI_SETTINGS
@given(chains_with_ports(), st.data())
def test_step_and_bode_keep_the_promise(data, choose):
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        path = write(folder, data)
        sets = choose.draw(set_options(chain_keys(data)))
        if choose.draw(st.booleans()):
            argv = ["step", path, *sets, "--stop-time", choose.draw(TIMES),
                    "--small-step", sometimes_hostile(
                        choose.draw, st.sampled_from(["0.01", "1"]),
                        st.sampled_from(["1e308", "0", "-1", "x"]))]
            if choose.draw(st.booleans()):
                argv += ["--no-overlay"]
            if choose.draw(st.booleans()):
                argv += ["--engine", choose.draw(st.sampled_from(["python", "reference"]))]
            if choose.draw(st.booleans()):
                argv += ["--output", choose.draw(st.sampled_from(["y", "nope"]))]
        else:
            argv = ["bode", path, *sets, "--points", sometimes_hostile(
                choose.draw, st.sampled_from(["20", "50"]), st.sampled_from(["0", "-3", "x"]))]
            if choose.draw(st.booleans()):
                argv += ["--omega", *choose.draw(st.sampled_from(
                    [("0.1", "100"), ("1", "1"), ("-1", "10"), ("nan", "1"), ("1", "1e308")]))]
            if choose.draw(st.booleans()):
                argv += ["--break", choose.draw(st.sampled_from(
                    [f"{sorted(data['blocks'])[0]}.y", "nope.y", "x"]))]
        if choose.draw(st.booleans()):
            argv += ["--json"]
        if rarely(choose.draw, 5):
            argv += ["--out", folder / "out"]
        keeps_the_promise(argv, places_in(folder))


@CLI_SETTINGS
@given(mutations(), st.sampled_from(["check", "draw", "simulate"]))
def test_mutated_shipped_files_keep_the_promise(case, command):
    """The loader's mutations of the shipped diagrams and composites, through check,
    draw and a few python-engine steps of simulate."""
    from beltsync.diagram import spec as spec_module
    from test_properties import COMPOSITES, USES_COMPOSITES
    spec_module._SPEC_CACHE.clear()   # a mutated file may reuse a size and a time stamp
    base, text = case
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        if base in COMPOSITES:
            (folder / base.name).write_text(text, encoding="utf-8", errors="surrogatepass")
            path = folder / USES_COMPOSITES.name
            path.write_text(USES_COMPOSITES.read_text())
        else:
            path = folder / base.name
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
        argv = {"check": ["check", path],
                "draw": ["draw", path, "--layout-json"],
                "simulate": ["simulate", path, "--engine", "python", "--stop-time",
                             "0.0003", "--json"]}[command]
        keeps_the_promise(argv, places_in(folder))


# The compiled engine costs 20-60 s a diagram structure and solver to compile (cached on
# disk after): one structure, one solver, generated parameter values and options.
COMPILED = """\
diagram: compiled_loop
parameters: {k: 2.0, v: 1.0}
blocks:
  src: {type: constant, value: v}
  err: {type: sum, signs: "+-"}
  g: {type: gain, K: k}
  m: {type: math_function, function: exp}
  plant: {type: integrator}
wires: [src.y -> err.u1, err.y -> g.u, g.y -> m.u, m.y -> plant.u, plant.y -> err.u2]
solver: {method: ode5, step: 0.001, stop_time: 0.05}
log: [plant.y, m.y]
"""


@settings(CLI_SETTINGS, max_examples=max(CASES // 9, 10))
@given(st.data())
def test_the_compiled_engine_keeps_the_promise(choose):
    """exp(k (v - x)) fed back: for large k v it overflows at t = 0 (nonfinite, status 3
    without --json), else it settles; --set values and options generated."""
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        path = folder / "compiled_loop.yaml"
        path.write_text(COMPILED)
        argv = ["simulate", path, "--engine", "compiled", "--stop-time",
                choose.draw(TIMES)]
        for key in choose.draw(st.lists(st.sampled_from(["k", "v"]), max_size=2,
                                        unique=True)):
            value = sometimes_hostile(choose.draw, st.one_of(
                NUMBERS, st.sampled_from([700.0, 1e300])).map(repr), SET_VALUES)
            argv += ["--set", f"{key}={value}"]
        if choose.draw(st.booleans()):
            argv += ["--json"]
        keeps_the_promise(argv, places_in(folder))


STUDY_INCLUDES = ["diagram", "parameters", "signals", "metrics"]


@settings(CLI_SETTINGS, max_examples=max(CASES // 6, 10))
@given(near_valid(), st.data())
def test_report_on_a_tiny_study_keeps_the_promise(data, choose):
    """A study of one or two runs of a near-valid chain, with generated run names
    (hostile ones included), ``set:`` values and sections, through ``report``."""
    data["solver"]["stop_time"] = choose.draw(st.sampled_from([0.01, 0.05]))
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        write(folder, data)
        runs = []
        for _ in range(choose.draw(st.integers(1, 2))):
            run = {"name": choose.draw(st.one_of(NAMES, st.sampled_from(HOSTILE_TEXT))),
                   "diagram": "d.yaml"}
            if choose.draw(st.booleans()):
                key = choose.draw(st.sampled_from(chain_keys(data)[1]))
                run["set"] = {key: choose.draw(st.one_of(st.sampled_from(
                    ["1.0", "1e300", "-1", "x", "(-1)**0.5"]), st.floats()))}
            runs.append(run)
        study = {"study": choose.draw(st.one_of(st.just("tiny"), NAMES)),
                 "title": choose.draw(st.one_of(st.just("A tiny study"),
                                                st.sampled_from(HOSTILE_TEXT))),
                 "runs": runs,
                 "include": choose.draw(st.lists(st.sampled_from(STUDY_INCLUDES),
                                                 min_size=1, max_size=4, unique=True))}
        path = write(folder, study, "tiny.yaml")
        keeps_the_promise(["report", path, "-o", folder / "r.pdf", "--quiet"],
                          places_in(folder))


@pytest.fixture(scope="module", autouse=True)
def report_the_tally():
    yield
    total = sum(TALLY.values())
    kinds = ", ".join(f"{c} {s}: {n}" for (c, s), n in sorted(TALLY.items(), key=str))
    print(f"\ncommand cases: {total} ({kinds}); every one kept the promise if the tests "
          "passed")
