"""Property-based tests of the loader and of ``check``: whatever the file or the
``--set`` values, the outcome is a model (and a connection table) or one
:class:`~beltsync.errors.BeltsyncError` of one line that names a file of the model,
``--set`` or ``--library``; never another exception, a raw warning, or a long wait.

Four generators: whole diagrams built from hostile parts (names, types, values, wires,
run settings), mutations of the shipped YAML files (characters, tokens, YAML syntax such
as anchors, aliases, merge keys, tags, booleans), and ``--set`` overrides of the shipped
diagrams; and near-valid diagrams (a chain of blocks with plausible values, one of them
now and then hostile) that reach the checks of meaning. ``make test`` runs the default
profile (100 cases each); ``make fuzz`` selects the profile ``fuzz`` with
``BELTSYNC_HYPOTHESIS_PROFILE=fuzz`` (3,000 each, 12,000 in all). Every case counts in :data:`TALLY`, printed at the end of the run with
``-s`` or in the fuzz target's summary.
"""

import os
import tempfile
import time
import warnings
from collections import Counter
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from beltsync.diagram import spec as spec_module
from beltsync.diagram.check import connection_table
from beltsync.diagram.resolve import load_model
from beltsync.diagram.spec import file_kind
from beltsync.errors import BeltsyncError
from beltsync.primitives.base import block_types

ROOT = Path(__file__).resolve().parents[2]
LIBRARY = ROOT / "blocks"
DIAGRAMS = [p for p in sorted((ROOT / "diagrams").rglob("*.yaml"))
            if file_kind(p) == "diagram"]
COMPOSITES = sorted(LIBRARY.glob("*.yaml"))
USES_COMPOSITES = ROOT / "diagrams" / "engagement.yaml"

settings.register_profile("default", max_examples=100, deadline=None, derandomize=True,
                          database=None,
                          suppress_health_check=[HealthCheck.too_slow,
                                                 HealthCheck.data_too_large])
settings.register_profile("fuzz", max_examples=3000, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow,
                                                 HealthCheck.data_too_large])
settings.load_profile(os.environ.get("BELTSYNC_HYPOTHESIS_PROFILE", "default"))

#: A case may take this long (s): the slowest valid load is ~0.05 s alone, so this is
#: far above it even on a loaded 2-core machine, and far below a hang.
TIME_LIMIT = 10.0
#: Outcomes of every generated case: "loaded", "refused".
TALLY: Counter = Counter()


def keeps_the_promise(path, folder, overrides=None, then=None):
    """Load and tabulate `path`; fail on anything but success or one clear line.
    `then(model)` checks more of a loaded model."""
    spec_module._SPEC_CACHE.clear()   # a mutated file may reuse a size and a time stamp
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)   # no raw numpy warnings
        try:
            model = load_model(path, overrides)
            connection_table(model)
            outcome = "loaded"
        except BeltsyncError as error:
            text = str(error)
            assert text and len(text.splitlines()) == 1, repr(text)
            places = [str(p) for p in Path(folder).glob("*.yaml")]
            places += [str(p) for p in LIBRARY.glob("*.yaml")] + [str(path)]
            assert (text.startswith(("--set", "--library"))
                    or any(text.startswith(p + ":") for p in places)), text
            outcome = "refused"
    if outcome == "loaded" and then is not None:
        then(model)            # outside the try: any error here fails the test
    elapsed = time.perf_counter() - started
    assert elapsed < TIME_LIMIT, f"{elapsed:.1f} s"
    TALLY[outcome] += 1
    return outcome


# -- generated diagrams ----------------------------------------------------------------
TYPES = sorted(block_types()) + [p.stem for p in COMPOSITES] + ["nope", "Gain"]
PORTS = ["y", "u", "u1", "u2", "theta", "theta_dot", "tau", "position", "range", "no"]
HOSTILE_TEXT = ["(-1)**0.5", "1e999", "pi/0", "inf - inf", "2**99999", "k", "x", "[1, 2]",
                "true", "sqrt(-1)", "1e-320", "-1", "0", "1e300*1e300", "__import__('os')",
                "physical", "paper", "+-", "*/", "a" * 2100, "$x^2$", "\\undefined", "1.5",
                "[[1, 2], [3]]", "[1e-320, 1]", "log(0)", "k[5]", "-k", "2*k + 1", "", " "]
NAMES = st.one_of(st.sampled_from(["a", "b", "c", "src", "g", "k", "seed", "x1", "_u"]),
                  st.sampled_from(["", "on", "a\n", "1a", "a.b", "t", "time", "a" * 70,
                                   "é", "a b"]),
                  st.from_regex(r"[a-z_][a-z0-9_]{0,8}", fullmatch=True))
NUMBERS = st.one_of(st.integers(-3, 10), st.floats(-10, 10, allow_nan=False),
                    st.sampled_from([0.0, 1e-4, 1e-3, 0.5, 1.0]))
HOSTILE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2 ** 70, 2 ** 70),
    st.booleans(), st.none(), st.sampled_from(HOSTILE_TEXT),
    st.sampled_from([1e-320, 1e300, -0.0, 5e-324, 2 ** 53, 100000, 1000000000]))
SCALAR = st.one_of(NUMBERS, NUMBERS, HOSTILE)
VALUES = st.recursive(SCALAR, lambda inner: st.lists(inner, max_size=4), max_leaves=12)
SMALL = st.one_of(st.integers(1, 3), HOSTILE)


@st.composite
def references(draw, blocks):
    block = draw(st.sampled_from(blocks) if blocks and draw(st.booleans()) else NAMES)
    text = f"{block}.{draw(st.sampled_from(PORTS))}"
    return text + draw(st.sampled_from(["", "", "[0]", "[1]", "[0:2]", "[2:1]", "[99]"]))


@st.composite
def diagrams(draw):
    names = draw(st.lists(NAMES, min_size=1, max_size=5, unique=True))
    types = block_types()
    blocks = {}
    for name in names:
        type_name = draw(st.sampled_from(TYPES))
        body = {"type": type_name}
        known = [p.name for p in types[type_name].params] if type_name in types else []
        for key in draw(st.lists(st.sampled_from(known + ["size", "bogus", "K"]),
                                 max_size=4, unique=True)):
            body[key] = draw(SMALL if key == "size" else VALUES)
        blocks[name] = body
    data = {"diagram": draw(st.one_of(st.just("d"), NAMES)), "blocks": blocks}
    if draw(st.booleans()):
        data["parameters"] = {draw(NAMES): draw(VALUES) for _ in range(draw(st.integers(0, 3)))}
    data["wires"] = [f"{draw(references(names))} -> {draw(references(names))}"
                     for _ in range(draw(st.integers(0, 6)))]
    if draw(st.booleans()):
        keys = draw(st.lists(st.sampled_from(["method", "step", "stop_time", "rtol", "atol",
                                              "bogus"]), max_size=4, unique=True))
        data["solver"] = {k: draw(st.sampled_from(["ode5", "ode1", "RK45", "lsoda", "ode45",
                                                   "nope"]) if k == "method" else SCALAR)
                          for k in keys}
    if draw(st.booleans()):
        data["stop"] = {"signal": draw(references(names)),
                        draw(st.sampled_from(["below", "above"])): draw(SCALAR)}
        if draw(st.booleans()):
            data["stop"]["after"] = draw(SCALAR)
    if draw(st.booleans()):
        data["seed"] = draw(st.one_of(st.integers(0, 100), HOSTILE))
    for key in ("log", "fail_on"):
        if draw(st.booleans()):
            data[key] = [draw(references(names)) for _ in range(draw(st.integers(0, 3)))]
    if draw(st.booleans()):
        data["description"] = draw(st.sampled_from(HOSTILE_TEXT))
    return data


@given(diagrams())
def test_generated_diagrams_keep_the_promise(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "d.yaml"
        path.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
        keeps_the_promise(path, folder)


# -- near-valid diagrams: a chain of single-input blocks, with now and then one hostile value
SOURCES = {"constant": {"value": NUMBERS}, "step": {"step_time": NUMBERS, "final": NUMBERS},
           "ramp": {"slope": NUMBERS}, "clock": {},
           "uniform_noise": {"sample_time": st.sampled_from([1e-3, 2e-3, 1.5e-3]),
                             "seed": st.integers(0, 5)}}
CHAIN = {"gain": {"K": NUMBERS}, "integrator": {"initial": NUMBERS},
         "saturation": {"lower": st.just(-1.0), "upper": NUMBERS},
         "zero_order_hold": {"sample_time": st.sampled_from([1e-3, 5e-3, 1.5e-3, 1e-300])},
         "derivative": {"time_constant": st.sampled_from([0.01, 0.1, 0.0])},
         "transfer_function": {"num": st.sampled_from([[1], [1, 0], [2, 1], [1, 2, 3]]),
                               "den": st.sampled_from([[1, 1], [1, 2, 1], [1e-320, 1],
                                                       [0, 1], [1, 0, 0, 0]])},
         "pid": {"kp": NUMBERS, "ki": NUMBERS, "kd": NUMBERS}}


@st.composite
def near_valid(draw):
    source = draw(st.sampled_from(sorted(SOURCES)))
    blocks = {"s0": {"type": source, **{k: draw(v) for k, v in SOURCES[source].items()}}}
    names = ["s0"]
    for k in range(draw(st.integers(1, 5))):
        kind = draw(st.sampled_from(sorted(CHAIN)))
        name = f"b{k}"
        blocks[name] = {"type": kind, **{p: draw(v) for p, v in CHAIN[kind].items()}}
        names.append(name)
    wires = [f"{a}.y -> {b}.u" for a, b in zip(names, names[1:])]
    data = {"diagram": "chain", "blocks": blocks, "wires": wires,
            "solver": {"method": draw(st.sampled_from(["ode5", "ode4", "ode1", "RK45"])),
                       "step": draw(st.sampled_from([1e-3, 5e-4, 1e-4])),
                       "stop_time": draw(st.sampled_from([0.01, 1, 1e5]))},
            "log": [f"{n}.y" for n in names]}
    if draw(st.booleans()):
        data["stop"] = {"signal": f"{names[-1]}.y", "above": draw(NUMBERS),
                        "after": draw(st.sampled_from([0, 0.5]))}
    if draw(st.booleans()):
        data["fail_on"] = [f"{draw(st.sampled_from(names))}.y"]
    if draw(st.booleans()):
        data["seed"] = draw(st.integers(0, 2 ** 53 + 1))
    if draw(st.integers(0, 2)) == 0:         # one hostile value somewhere
        name = draw(st.sampled_from(names))
        key = draw(st.sampled_from(sorted(blocks[name]) + ["size"]))
        if key != "type":
            blocks[name][key] = draw(HOSTILE)
    return data


def a_run_would_start(model):
    """What a run checks before its first step passes for a loaded model: the solver,
    the number of steps and the sample times on the step grid (the simulator's own
    checks, :func:`beltsync.sim.run.simulate` and :func:`beltsync.sim.layout.make_layout`)."""
    from beltsync.sim.layout import make_layout
    from beltsync.sim.run import MAX_STEPS
    from beltsync.numerics.registry import get_solver
    get_solver(model.solver.method)
    assert model.solver.stop_time / model.solver.step <= MAX_STEPS
    make_layout(model, model.solver.step)


@given(near_valid())
def test_near_valid_diagrams_keep_the_promise(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "chain.yaml"
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        keeps_the_promise(path, folder, then=a_run_would_start)


# -- mutations of the shipped files ----------------------------------------------------
TOKENS = ["&a ", "*a", "<<: *a", "<<: 5", "on: ", "off", "yes", "!!float x", "!!python/name:os.system",
          "!tag ", "? ", "- ", ": ", "{", "}", "[", "]", "'", '"', "\t", "\x00", "\x85",
          "%YAML 1.1\n", "---\n", "...\n", "|\n", ">\n", "~", ".nan", ".inf", "-.inf",
          "0x1F", "1_000", "0o17", "2001-12-14", "!!binary AAAA", "&x [*x]", "1e-320",
          "(-1)**0.5", "1e300", "100000", "#", "\n", "  ", "->", ".", "[0:2]", "\ufeff",
          "&b {type: gain}", "*b", "size: 1000000000", "seed: 1.5", "seed: .nan"]
BASES = DIAGRAMS + COMPOSITES


@st.composite
def mutations(draw):
    base = draw(st.sampled_from(BASES))
    text = base.read_text()
    for _ in range(draw(st.integers(1, 3))):
        at = draw(st.integers(0, len(text)))
        kind = draw(st.sampled_from(["insert", "replace", "delete", "line"]))
        token = draw(st.one_of(st.sampled_from(TOKENS), st.text(max_size=3)))
        if kind == "insert":
            text = text[:at] + token + text[at:]
        elif kind == "replace":
            text = text[:at] + token + text[at + draw(st.integers(1, 12)):]
        elif kind == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 40)):]
        else:
            lines = text.split("\n")
            i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
    return base, text


@given(mutations())
def test_mutated_files_keep_the_promise(case):
    base, text = case
    with tempfile.TemporaryDirectory() as folder:
        if base in COMPOSITES:
            # the mutated composite sits next to a diagram using it: found first
            (Path(folder) / base.name).write_text(text, encoding="utf-8",
                                                  errors="surrogatepass")
            path = Path(folder) / USES_COMPOSITES.name
            path.write_text(USES_COMPOSITES.read_text())
        else:
            path = Path(folder) / base.name
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
        keeps_the_promise(path, folder)


# -- --set values ------------------------------------------------------------------------
def _keys(path: Path) -> list[str]:
    data = yaml.safe_load(path.read_text())
    keys = list(data.get("parameters") or {}) + ["seed"]
    for name, body in (data.get("blocks") or {}).items():
        keys += [f"{name}.{k}" for k in body if k not in ("type", "description")]
        keys += [f"{name}.bogus", f"{name}.x.y"]
    return keys + ["nope", "a..b", ".x", "x.", "solver.step", "", "manipulator.arm.m1",
                   "controller.feedforward", "belt.speed"]


SET_KEYS = {p: _keys(p) for p in DIAGRAMS}
SET_VALUES = st.one_of(st.sampled_from(HOSTILE_TEXT), st.from_regex(r"-?[0-9.e+-]{1,8}",
                                                                    fullmatch=True),
                       st.text(max_size=8), st.floats().map(repr), st.integers().map(str))


@given(st.sampled_from(DIAGRAMS).flatmap(
    lambda p: st.tuples(st.just(p), st.dictionaries(st.sampled_from(SET_KEYS[p]),
                                                    SET_VALUES, min_size=1, max_size=3))))
def test_set_values_keep_the_promise(case):
    path, overrides = case
    keeps_the_promise(path, path.parent, overrides)


@pytest.fixture(scope="module", autouse=True)
def report_the_tally():
    yield
    total = sum(TALLY.values())
    print(f"\nproperty cases: {total} ({TALLY['loaded']} loaded, {TALLY['refused']} "
          "refused with one line); every one kept the promise if the tests passed")
