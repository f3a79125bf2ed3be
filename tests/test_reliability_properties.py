"""Property-based tests of the surfaces of issue 25: sweep specs, data files, lookup
tables and the Python API's arguments. Whatever is generated, the outcome is a result
or one promised refusal, never another exception:

- a sweep spec loads (its run count within its limit, any run listable) or is one
  :class:`~beltsync.errors.BeltsyncError` line naming the study file or ``--max-runs``;
- a diagram reading a generated data file loads (and runs) or is one line naming the
  diagram; the line quotes no more than a short token of the file, and a name leading
  out of the diagram's folder is always refused;
- a diagram with generated lookup tables loads and runs (any stop reason) or is one line;
- an API call with generated arguments returns, or raises ``TypeError`` naming one of the
  arguments given, or ``beltsync.DiagramError`` of one line.

``make test`` runs a few dozen cases of each (the default profile); ``make fuzz``
(``BELTSYNC_HYPOTHESIS_PROFILE=fuzz``) 10,000 of each. :data:`TALLY` counts the
outcomes, printed at the end with ``-s``.
"""

from __future__ import annotations

import io
import math
import os
import tempfile
import time
import warnings
import zipfile
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import beltsync
from beltsync.diagram import spec as spec_module
from beltsync.diagram.resolve import load_model
from beltsync.errors import BeltsyncError
from beltsync.sim.run import simulate

PROFILE = os.environ.get("BELTSYNC_HYPOTHESIS_PROFILE", "default")
#: cases per test: a few dozen in `make test`, 10,000 in `make fuzz`
CASES = int(os.environ.get("BELTSYNC_RELIABILITY_CASES",
                           {"fuzz": 10_000}.get(PROFILE, 40)))
SETTINGS = settings(max_examples=CASES, deadline=None, derandomize=PROFILE != "fuzz",
                    database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])
#: A case may take this long (s): the slowest (a sweep spec loading its diagram a few
#: times, a short python-engine run) takes well under a second alone; ten seconds on a
#: loaded 2-core machine is far above that and far below a hang or a huge read.
TIME_LIMIT = 10.0
#: Outcomes by surface: "SURFACE ok", "SURFACE refused".
TALLY: Counter = Counter()

LOOP = """diagram: loop
parameters: {g: -1, x0: 1}
blocks:
  k: {type: gain, K: g}
  x: {type: integrator, initial: x0}
wires: [x.y -> k.u, k.y -> x.u]
solver: {method: ode1, step: 0.1, stop_time: 0.3}
log: [x.y]
"""


def one_line(error: BaseException) -> str:
    text = str(error)
    assert text and "\n" not in text, repr(text)
    return text


def timed(surface: str, call):
    """`call()` under the time limit, with raw RuntimeWarnings as failures; counts the
    outcome ("ok" or "refused": a BeltsyncError, whose line is returned)."""
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            call()
            outcome, text = "ok", None
        except BeltsyncError as error:
            outcome, text = "refused", one_line(error)
    elapsed = time.perf_counter() - started
    assert elapsed < TIME_LIMIT, f"{elapsed:.1f} s"
    TALLY[f"{surface} {outcome}"] += 1
    return text


HOSTILE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2 ** 70, 2 ** 70),
    st.booleans(), st.none(), st.text(max_size=6),
    st.sampled_from(["1e999", "nan", "-1", "0", "g", "x0", "k.K", "2*g", "__import__('os')",
                     "", " ", "a" * 300, 10 ** 15, 10 ** 6, 1e-320, 0.5, 2 ** 53]))
SMALL_NUMBERS = st.one_of(st.integers(-3, 5), st.floats(-2, 2, allow_nan=False))
VALUE = st.one_of(SMALL_NUMBERS, SMALL_NUMBERS, HOSTILE)
VALUES = st.recursive(VALUE, lambda inner: st.lists(inner, max_size=4), max_leaves=10)


# -- sweep specs -------------------------------------------------------------------------
PATHS = st.sampled_from(["g", "x0", "k.K", "x.initial", "seed", "nope", "k.nope", "a b",
                         "", "index", "stop_time", "x.y"])
COUNTS = st.one_of(st.integers(-2, 6), st.sampled_from([0, 100_000, 10 ** 6, 10 ** 12,
                                                        10 ** 15]), HOSTILE)


@st.composite
def grid_values(draw):
    kind = draw(st.sampled_from(["list", "count", "step", "scenarios", "junk"]))
    if kind == "list":
        return draw(st.lists(VALUE, max_size=4))
    if kind == "count":
        return {"from": draw(VALUE), "to": draw(VALUE), "count": draw(COUNTS)}
    if kind == "step":
        return {"from": draw(VALUE), "to": draw(VALUE), "step": draw(VALUE)}
    if kind == "scenarios":
        return {"scenarios": draw(st.sampled_from(["nope.yaml", "/dev/zero", "loop.yaml"])),
                "conf": draw(st.lists(VALUE, max_size=2))}
    return draw(VALUES)


@st.composite
def sweep_sections(draw):
    section = {}
    keys = draw(st.lists(st.sampled_from(["diagram", "set", "grid", "random", "seeds",
                                          "stop_time", "chunk", "metrics", "max_runs",
                                          "bogus"]), max_size=8, unique=True))
    if draw(st.integers(0, 9)):
        keys = ["diagram"] + [k for k in keys if k != "diagram"]
    for key in keys:
        if key == "diagram":
            section[key] = draw(st.one_of(
                st.sampled_from(["loop.yaml", "loop.yaml", "nope.yaml", "/dev/zero",
                                 "../loop.yaml", ""]),
                st.dictionaries(st.sampled_from(["a", "b", "1x"]),
                                st.sampled_from(["loop.yaml", "nope.yaml"]), max_size=2),
                VALUES))
        elif key == "set":
            section[key] = draw(st.one_of(st.dictionaries(PATHS, VALUE, max_size=2), VALUES))
        elif key == "grid":
            section[key] = draw(st.one_of(st.dictionaries(PATHS, grid_values(), max_size=3),
                                          VALUES))
        elif key == "random":
            section[key] = draw(st.one_of(st.fixed_dictionaries(
                {"count": COUNTS, "ranges": st.dictionaries(
                    PATHS, st.one_of(st.lists(VALUE, max_size=3), VALUE), max_size=2)},
                optional={"seed": VALUE}), VALUES))
        elif key == "seeds":
            section[key] = draw(st.one_of(
                st.lists(st.one_of(st.integers(-1, 5), HOSTILE), max_size=4),
                st.fixed_dictionaries({"count": COUNTS}, optional={"first": VALUE}),
                VALUES))
        elif key == "metrics":
            section[key] = draw(st.one_of(
                st.lists(st.sampled_from(["signals", "max(x.y)", "final(x.y)", "min(nope)",
                                          "table3", "max(", "final(x.y[3])"]), max_size=3),
                VALUES))
        else:
            section[key] = draw(st.one_of(COUNTS, VALUE))
    return section


@st.composite
def near_valid_sweeps(draw):
    """A sweep of the loop that loads, with one part now and then hostile."""
    section = {"diagram": "loop.yaml",
               "grid": {draw(st.sampled_from(["g", "x0", "k.K"])):
                        draw(st.one_of(st.lists(SMALL_NUMBERS, min_size=1, max_size=3,
                                                unique=True),
                                       st.just({"from": -1, "to": 1, "count": 3})))}}
    if draw(st.booleans()):
        section["seeds"] = {"first": 0, "count": draw(st.integers(1, 4))}
    if draw(st.booleans()):
        section["random"] = {"count": draw(st.integers(1, 3)),
                             "ranges": {"x.initial": [0.0, 1.0]}}
    if draw(st.booleans()):
        section["max_runs"] = draw(st.integers(1, 30))
    if draw(st.booleans()):
        section["metrics"] = draw(st.sampled_from([["signals"], ["max(x.y)"],
                                                   [{"peak": "max(x.y)"}]]))
    if draw(st.integers(0, 3)) == 0:
        key = draw(st.sampled_from(sorted(section)))
        section[key] = draw(VALUES)
    return section


@SETTINGS
@given(st.one_of(sweep_sections(), near_valid_sweeps()), st.one_of(st.none(), COUNTS))
def test_sweep_specs_keep_the_promise(section, max_runs):
    from beltsync.sweep.cases import case
    from beltsync.sweep.spec import MAX_RUNS, load_sweep
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "loop.yaml").write_text(LOOP)
        study = Path(folder) / "study.yaml"
        study.write_text(yaml.safe_dump({"study": "s", "sweep": section}))
        given = max_runs if isinstance(max_runs, int) and not isinstance(max_runs, bool) \
            else None

        def load():
            spec = load_sweep(study, max_runs=given)
            limit = given if given is not None else section.get("max_runs", MAX_RUNS)
            assert spec.size <= limit
            for index in {0, spec.size // 2, spec.size - 1}:
                case(spec, index)
        spec_module._SPEC_CACHE.clear()
        text = timed("sweep", load)
        if text is not None:
            assert text.startswith((str(study) + ":", "--max-runs")), text


# -- data files --------------------------------------------------------------------------
SECRET = "root:x:0:0:the-secret-line-of-a-file-outside-the-folder:/root:/bin/bash"
TOKENS = st.one_of(st.sampled_from(["0", "1", "2.5", "-1", "nan", "inf", "1e999", "time",
                                    "a", "", " ", "1,2", "\x00", "é", SECRET]),
                   st.floats().map(repr), st.text(max_size=12))


@st.composite
def data_files(draw):
    """``(name, suffix, content bytes or None (no file) or a special kind)``."""
    suffix = draw(st.sampled_from([".csv", ".npz", ".txt", ""]))
    kind = draw(st.sampled_from(["csv", "csv", "bytes", "npz", "npz", "npz-cut", "npy",
                                 "empty", "folder", "outside", "link-out", "missing"]))
    if kind == "csv":
        if draw(st.booleans()):                   # near-valid: times, then values
            columns = draw(st.integers(1, 3))
            times = sorted(draw(st.lists(st.floats(-1, 3), min_size=1, max_size=5)))
            rows = [[repr(t)] + [draw(st.one_of(st.floats(-9, 9).map(repr), TOKENS))
                                 if draw(st.integers(0, 9)) == 0 else
                                 repr(draw(st.floats(-9, 9))) for _ in range(columns)]
                    for t in times]
            if draw(st.booleans()):
                rows.insert(0, ["time"] + ["y"] * columns)
        else:
            rows = draw(st.lists(st.lists(TOKENS, min_size=1, max_size=4), max_size=6))
        content = "\n".join(",".join(row) for row in rows).encode("utf-8", "surrogatepass")
    elif kind == "bytes":
        content = draw(st.binary(max_size=200))
    elif kind in ("npz", "npz-cut") and draw(st.booleans()):   # near-valid
        n = draw(st.integers(1, 5))
        buffer = io.BytesIO()
        np.savez(buffer, timepts=np.sort(np.array(draw(st.lists(
            st.floats(-1, 3), min_size=n, max_size=n)))), values=np.array(draw(
                st.lists(st.floats(-9, 9), min_size=n, max_size=n))))
        content = buffer.getvalue()
        if kind == "npz-cut":
            content = content[:draw(st.integers(0, max(len(content) - 1, 0)))]
    elif kind in ("npz", "npz-cut"):
        arrays = {}
        for name in draw(st.lists(st.sampled_from(["timepts", "time", "values", "x"]),
                                  max_size=3, unique=True)):
            arrays[name] = draw(st.one_of(
                st.lists(st.floats(), max_size=5).map(np.array),
                st.lists(st.lists(st.floats(-5, 5), min_size=2, max_size=2),
                         max_size=4).map(np.array),
                st.just(np.array(["root", "secret"])),
                st.just(np.zeros((2, 2, 2))), st.just(np.array(3.0))))
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        content = buffer.getvalue()
        if kind == "npz-cut":
            content = content[:draw(st.integers(0, max(len(content) - 1, 0)))]
    elif kind == "npy":
        buffer = io.BytesIO()
        np.save(buffer, np.arange(4.0))
        content = buffer.getvalue()
    elif kind == "empty":
        content = b""
    else:
        content = kind
    name = draw(st.sampled_from(["series", "sub/../series", "./series"]))
    return name, suffix, content


def _place(folder: Path, name: str, suffix: str, content) -> str:
    """Write the data file into `folder` (the diagram's); returns the name the diagram
    writes. A file outside holds SECRET."""
    outside = folder.parent / "outside.csv"
    outside.write_text(SECRET + "\n")
    (folder / "sub").mkdir(exist_ok=True)
    if content == "outside":
        return "../outside.csv"
    if content == "missing":
        return name + suffix
    path = folder / f"series{suffix}"
    if content == "folder":
        path.mkdir()
    elif content == "link-out":
        path.symlink_to(outside)
    else:
        path.write_bytes(content)
    return name + suffix


@SETTINGS
@given(data_files(), st.sampled_from(["linear", "hold"]))
def test_data_files_keep_the_promise(case, interpolation):
    name, suffix, content = case
    with tempfile.TemporaryDirectory() as root:
        folder = Path(root) / "model"
        folder.mkdir()
        written = _place(folder, name, suffix, content)
        diagram = folder / "d.yaml"
        diagram.write_text(yaml.safe_dump({
            "diagram": "data", "blocks": {
                "src": {"type": "from_data", "file": written,
                        "interpolation": interpolation}},
            "log": ["src.y"],
            "solver": {"method": "ode1", "step": 0.5, "stop_time": 1.0}}))

        def load_and_run():
            spec_module._SPEC_CACHE.clear()
            simulate(load_model(diagram), engine="python")
        text = timed("data", load_and_run)
    if content in ("outside", "link-out"):
        assert text is not None and "is outside the folder" in text, text
    if text is not None:
        assert text.startswith(str(diagram) + ":"), text
        assert "secret-line" not in text            # nothing of the file outside
        if isinstance(content, bytes):
            shown = content.decode("latin-1")
            quoted = 24 + len("'...'")
            for start in range(max(len(shown) - quoted, 0)):
                window = shown[start:start + quoted + 1]
                assert window not in text or window.isspace(), (window, text)


# -- lookup tables -----------------------------------------------------------------------
@st.composite
def tables(draw):
    kind = draw(st.sampled_from(["lookup_1d", "lookup_2d"]))
    body = {"type": kind}
    keys = (["breakpoints", "table", "size", "extrapolation"] if kind == "lookup_1d" else
            ["row_breakpoints", "column_breakpoints", "table", "size", "extrapolation"])
    ordered = st.lists(st.floats(-5, 5, allow_nan=False), min_size=2, max_size=4,
                       unique=True).map(sorted)
    if draw(st.booleans()):                       # near-valid: shapes that agree
        rows = draw(ordered)
        if kind == "lookup_1d":
            body.update(breakpoints=rows, table=draw(st.lists(
                st.floats(-5, 5), min_size=len(rows), max_size=len(rows))))
        else:
            columns = draw(ordered)
            body.update(row_breakpoints=rows, column_breakpoints=columns,
                        table=[draw(st.lists(st.floats(-5, 5), min_size=len(columns),
                                             max_size=len(columns))) for _ in rows])
        if draw(st.booleans()):
            body["extrapolation"] = draw(st.sampled_from(["clip", "linear", "zero",
                                                          "nope"]))
        if draw(st.integers(0, 3)) == 0:
            body[draw(st.sampled_from(keys))] = draw(VALUES)
        return body
    for key in draw(st.lists(st.sampled_from(keys), max_size=len(keys), unique=True)):
        if key == "extrapolation":
            body[key] = draw(st.one_of(st.sampled_from(["clip", "linear", "zero"]), VALUE))
        elif key == "size":
            body[key] = draw(st.one_of(st.integers(-1, 3), HOSTILE))
        elif key.endswith("breakpoints"):
            body[key] = draw(st.one_of(ordered, VALUES))
        else:
            body[key] = draw(st.one_of(
                st.lists(st.floats(-5, 5), min_size=2, max_size=4),
                st.lists(st.lists(st.floats(-5, 5), min_size=2, max_size=4), min_size=2,
                         max_size=4), VALUES))
    return body


@SETTINGS
@given(tables())
def test_lookup_tables_keep_the_promise(body):
    two = body["type"] == "lookup_2d"
    wires = ["clock.y -> map.u1", "clock.y -> map.u2"] if two else ["clock.y -> map.u"]
    with tempfile.TemporaryDirectory() as folder:
        diagram = Path(folder) / "d.yaml"
        diagram.write_text(yaml.safe_dump({
            "diagram": "tables", "blocks": {"clock": {"type": "clock"}, "map": body},
            "wires": wires, "log": ["map.y"],
            "solver": {"method": "ode1", "step": 0.5, "stop_time": 2.0}}))

        def load_and_run():
            spec_module._SPEC_CACHE.clear()
            result = simulate(load_model(diagram), engine="python")
            assert result.stop_reason in ("stop_time", "nonfinite"), result.message
        text = timed("tables", load_and_run)
    if text is not None:
        assert text.startswith(str(diagram) + ":"), text


# -- the API's arguments -----------------------------------------------------------------
LAG = """diagram: lag
blocks:
  plant: {type: transfer_function, num: [1], den: [0.5, 1]}
inputs: {u: plant.u}
outputs: {y: plant.y}
solver: {method: ode1, step: 0.1, stop_time: 0.3}
log: [plant.y]
"""

ARGUMENT = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 3), st.integers(-2 ** 70, 2 ** 70),
    st.floats(allow_nan=True, allow_infinity=True), st.floats(1e-2, 0.5),
    st.text(max_size=5), st.sampled_from(["python", "reference", "ode1", "RK45", "a4",
                                          "plant.y", "plant.y[0]", "x.y", "u", "y"]),
    st.lists(st.floats(-1, 1), max_size=3), st.lists(st.integers(0, 5), max_size=3),
    st.dictionaries(st.sampled_from(["k.K", "g", "states", "inputs", 1]), VALUE,
                    max_size=2),
    st.lists(st.dictionaries(st.sampled_from(["k.K", "g"]), VALUE, max_size=1), max_size=2),
    st.just(object()), st.just(np.zeros(1)), st.just(np.zeros((2, 2))),
    st.just(lambda t: np.zeros(1)))
#: Each method's arguments (engines limited to the uncompiled ones: a compile per
#: generated case would take minutes; the compiled engines check the same arguments)
METHODS = {
    "load": ["set", "library", "allow_paths"],
    "simulate": ["engine", "solver", "step", "stop_time", "seed", "inputs", "progress"],
    "simulate_batch": ["seeds", "set", "engine", "step", "stop_time", "log"],
    "linearize": ["point"],
    "operating_point": [],
    "step": ["output", "stop_time", "small_step", "engine", "nonlinear"],
    "bode": ["break_at", "omega"],
    "margins": ["break_at", "omega"],
    "draw": ["expand", "bands", "max_aspect", "page"],
    "layout": ["expand", "bands", "max_aspect", "page"],
}
COMPILED = ("compiled", "auto")
#: Values of the right type (and mostly the right range) for each argument, drawn half
#: the time, so that calls get past the first check and reach the others
PLAUSIBLE = {
    "set": st.dictionaries(st.sampled_from(["g", "x0", "k.K", "plant.den", "nope"]),
                           SMALL_NUMBERS, max_size=2),
    "library": st.just([]), "allow_paths": st.just([]),
    "engine": st.sampled_from(["python", "reference", "fast"]),
    "solver": st.sampled_from(["ode1", "ode4", "RK45", "nope"]),
    "step": st.floats(0.01, 0.3), "stop_time": st.floats(0.05, 1.0),
    "seed": st.integers(-1, 10), "inputs": st.sampled_from([[], [0.5], [1.0, 2.0]]),
    "progress": st.just(print), "seeds": st.lists(st.integers(0, 9), max_size=3),
    "log": st.booleans(), "point": st.fixed_dictionaries(
        {"states": st.lists(st.floats(-1, 1), max_size=2)},
        optional={"inputs": st.lists(st.floats(-1, 1), max_size=2)}),
    "output": st.sampled_from(["y", "nope"]), "small_step": st.floats(-0.1, 0.1),
    "nonlinear": st.booleans(), "break_at": st.sampled_from(["plant.y", "x.y", "k.y[0]",
                                                             "nope.y", "plant.y[3]"]),
    "omega": st.lists(st.floats(0.01, 100), min_size=1, max_size=4),
    "expand": st.booleans(), "bands": st.integers(0, 3), "max_aspect": st.floats(0.5, 4),
    "page": st.sampled_from(["a4", "a3-landscape", "100x50", "nope"]),
}


@pytest.fixture(scope="module")
def api_models():
    return {"loop": beltsync.load(LOOP), "lag": beltsync.load(LAG)}


@SETTINGS
@given(st.sampled_from(sorted(METHODS)), st.sampled_from(["loop", "lag"]), st.data())
def test_api_arguments_keep_the_promise(api_models, method, which, data):
    names = data.draw(st.lists(st.sampled_from(METHODS[method] or ["none"]), max_size=3,
                               unique=True))
    kwargs = {name: data.draw(st.one_of(PLAUSIBLE[name], ARGUMENT), label=name)
              for name in names if name != "none"}
    if method in ("simulate", "simulate_batch", "step"):
        kwargs.setdefault("engine", "python")
        if isinstance(kwargs["engine"], str) and kwargs["engine"] in COMPILED:
            kwargs["engine"] = "python"
        if method == "step":
            kwargs.setdefault("stop_time", 0.5)
    for name, bound in (("step", 0.01), ("small_step", None), ("stop_time", 2.0)):
        # a valid but long run (a step of 1e-5 s, a stop time of an hour) is not a
        # promise to check here: it is kept to at most 200 steps of the python engine
        value = kwargs.get(name)
        if (bound is not None and isinstance(value, (int, float))
                and not isinstance(value, bool) and math.isfinite(value) and value > 0):
            kwargs[name] = max(value, bound) if name == "step" else min(value, bound)
    if method == "margins":
        kwargs.setdefault("break_at", "plant.y")
    model = api_models[which]

    def call():
        import matplotlib.pyplot as plt
        try:
            if method == "load":
                beltsync.load(LOOP if which == "loop" else LAG, **kwargs)
            else:
                getattr(model, method)(**kwargs)
        finally:
            plt.close("all")
    try:
        timed("api", call)
    except TypeError as error:
        text = one_line(error)
        assert any(name in text for name in kwargs), (kwargs, text)
        TALLY["api TypeError"] += 1


@pytest.fixture(scope="module", autouse=True)
def report_the_tally():
    yield
    total = sum(TALLY.values())
    print(f"\nreliability property cases: {total} ({dict(sorted(TALLY.items()))}); every "
          "one kept the promise if the tests passed")
