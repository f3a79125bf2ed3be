"""The sweep section of a study file: cases by index, and bad definitions as one line."""

import itertools
import textwrap
from pathlib import Path

import numpy as np
import pytest

from beltsync.sweep.cases import case, cases, chunks
from beltsync.sweep.spec import load_sweep
from cli_run import run_cli as run

ROOT = Path(__file__).resolve().parents[2]
ENGAGEMENT = (ROOT / "diagrams" / "engagement.yaml").as_posix()


def write(tmp_path, body: str, name="study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(body).format(diagram=ENGAGEMENT))
    return path


FULL = """\
study: full
sweep:
  diagram: {diagram}
  set: {{catch_tolerance: 0.02}}
  grid:
    v_belt: [0.5, 1.0, 1.5]
    v_Pe: [3.0, 4.25]
  random:
    count: 4
    seed: 7
    ranges: {{x_P0: [-1.0, -0.5], y_P0: [-0.6, -0.4]}}
  seeds: [5, 6]
  stop_time: 0.5
  chunk: 7
"""


def test_runs_are_the_product_in_index_order(tmp_path):
    spec = load_sweep(write(tmp_path, FULL))
    assert spec.size == 3 * 2 * 4 * 2 and spec.chunk == 7 and spec.stop_time == 0.5
    every = cases(spec)
    # independent: itertools.product, seeds fastest, then random points, then the grid
    expected = list(itertools.product([0.5, 1.0, 1.5], [3.0, 4.25], range(4), [5, 6]))
    assert [(c.values["v_belt"], c.values["v_Pe"], c.seed) for c in every] == \
        [(v, p, s) for v, p, _, s in expected]
    assert [c.index for c in every] == list(range(spec.size))
    # the random points: in their ranges, the same for every grid point and seed, and
    # four different points
    points = {(c.values["x_P0"], c.values["y_P0"]) for c in every}
    assert len(points) == 4
    assert all(-1.0 <= x < -0.5 and -0.6 <= y < -0.4 for x, y in points)
    assert every[0].overrides(spec) == {"catch_tolerance": 0.02, "v_belt": 0.5,
                                        "v_Pe": 3.0, "x_P0": every[0].values["x_P0"],
                                        "y_P0": every[0].values["y_P0"], "seed": 5.0}


def test_a_case_is_the_same_made_alone_and_chunks_cover_the_sweep(tmp_path):
    spec = load_sweep(write(tmp_path, FULL))
    assert case(spec, 29) == cases(spec, 29, 30)[0]
    bounds = list(chunks(spec))
    assert bounds[0] == (0, 7) and bounds[-1] == (42, 48)
    assert sum(stop - start for start, stop in bounds) == spec.size


def test_random_points_are_uniform(tmp_path):
    """A large draw fills its range evenly: the mean of 4000 uniform points on [0, 1)
    is within 4 standard errors (4 * 0.289 / sqrt(4000) = 0.018) of 0.5."""
    body = FULL.replace("count: 4", "count: 4000")
    spec = load_sweep(write(tmp_path, body), check=False)
    x = np.array([case(spec, i * 2).values["x_P0"] for i in range(4000)])
    assert abs((x.mean() + 1.0) / 0.5 - 0.5) < 0.018


BAD = [
    ("grid:\n    v_belt: 0.5\n", 5, "sweep.grid.v_belt", "non-empty list"),
    ("grid:\n    v_belt: [0.5, 0.5]\n", 5, "sweep.grid.v_belt", "listed twice"),
    ("grid:\n    v_belt: [0.5, true]\n", 5, "sweep.grid.v_belt[1]", "expected a number"),
    ("grid:\n    no_such: [1, 2]\n", 5, "sweep.grid.no_such", "does not take"),
    ("grid:\n    v_belt: [0.5]\n  random: {{count: 0, ranges: {{x_P0: [0, 1]}}}}\n",
     6, "sweep.random.count", "whole number"),
    ("random:\n    count: 3\n    ranges: {{x_P0: [-0.5, -1.0]}}\n", 6,
     "sweep.random.ranges.x_P0", "must be below"),
    ("random:\n    count: 3\n    ranges: {{x_P0: [-1.0]}}\n", 6,
     "sweep.random.ranges.x_P0", "two numbers"),
    ("seeds: [1, -2]\n", 4, "sweep.seeds[1]", "[0, 2**53)"),
    ("seeds: {{first: 1}}\n", 4, "sweep.seeds.count", "whole number"),
    ("seeds: [1]\n  grid: {{seed: [1, 2]}}\n", 4, "sweep.grid.seed", "sweep.seeds"),
    ("seeds: [1]\n  stop_time: -1\n", 5, "sweep.stop_time", "positive"),
    ("seeds: [1]\n  chunk: 2.5\n", 5, "sweep.chunk", "whole number"),
    ("seeds: [1]\n  grids: {{v_belt: [1]}}\n", 5, "sweep.grids", "unknown key"),
    ("set: {{v_belt: 1}}\n  grid: {{v_belt: [1, 2]}}\n", 4, "sweep.set.v_belt",
     "also given"),
    ("{{}}\n", 3, "sweep", "needs grid, random or seeds"),
]


@pytest.mark.parametrize("tail, line, field, words", BAD)
def test_bad_sweep_definitions_are_one_line_with_file_line_field(tmp_path, tail, line,
                                                                 field, words):
    body = "study: bad\nsweep:\n  diagram: {diagram}\n  " + tail
    if tail.startswith("{{}}"):
        body = "study: bad\nsweep:\n  " + "{{diagram: {diagram}}}\n"
    path = write(tmp_path, body)
    status, out, err = run("sweep", str(path), "--out", str(tmp_path / "out"))
    assert status == 2 and out == "" and "Traceback" not in err
    assert err.count("\n") == 1, err
    assert f"{path}:{line}: {field}: " in err and words in err, err
    assert not (tmp_path / "out").exists()          # nothing half-written


def test_a_missing_diagram_and_a_study_without_a_sweep(tmp_path):
    path = write(tmp_path, "study: s\nsweep:\n  diagram: nowhere.yaml\n  seeds: [1]\n")
    status, _, err = run("sweep", str(path))
    assert status == 2 and f"{path}:3: sweep.diagram: no diagram 'nowhere.yaml'" in err
    path = write(tmp_path, "study: s\nruns: []\n", "plain.yaml")
    status, _, err = run("sweep", str(path))
    assert status == 2 and f"{path}:1: sweep: this study declares no sweep" in err


def test_options_are_checked(tmp_path):
    path = write(tmp_path, "study: s\nsweep:\n  diagram: {diagram}\n  seeds: [1]\n")
    status, _, err = run("sweep", str(path), "--address", "tcp://127.0.0.1:1")
    assert status == 2 and "--address needs --scheduler dask" in err
    status, _, err = run("sweep", str(path), "--jobs", "-1")
    assert status == 2 and "--jobs -1: must be at least 0" in err


def test_a_missing_extra_is_one_line(tmp_path, monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "pyarrow", None)     # import pyarrow now fails
    path = write(tmp_path, "study: s\nsweep:\n  diagram: {diagram}\n  seeds: [1]\n")
    status, out, err = run("sweep", str(path))
    assert status == 2 and out == "" and err.count("\n") == 1
    assert "needs the 'sweep' extra (missing: pyarrow)" in err
    assert "pip install 'beltsync[sweep]'" in err


def test_the_shipped_example_sweep_loads():
    spec = load_sweep(ROOT / "studies" / "belt_speed_sweep.yaml")
    assert spec.size == 5 * 5 and spec.parameters == ("v_belt",)
    assert spec.seeds == (1, 2, 3, 4, 5) and Path(spec.diagram) == ROOT / "diagrams" / "engagement.yaml"


# -- the limit on a sweep's runs (issue 25, item 3) ---------------------------------------
HUGE = """\
study: huge
sweep:
  diagram: {diagram}
  grid:
    v_belt: {{from: 0.5, to: 1.5, count: 100000}}
    v_Pe: {{from: 3.0, to: 4.0, count: 100000}}
    x_P0: {{from: -1.0, to: -0.5, count: 100000}}
"""


def test_three_long_axes_are_refused_before_anything_loads(tmp_path, monkeypatch):
    """10**15 runs were accepted and started; now refused from the file, before any
    diagram loads (the loader is never called)."""
    import beltsync.sweep.spec as spec_module

    def no_load(*args, **kwargs):
        raise AssertionError("a diagram was loaded")
    monkeypatch.setattr(spec_module, "_load", no_load)
    with pytest.raises(Exception, match=r"study\.yaml:3: sweep: 1000000000000000 runs is "
                       r"over the limit of 1000000 runs of a sweep \(say max_runs: N"):
        load_sweep(write(tmp_path, HUGE))


@pytest.mark.parametrize("part, field", [
    ("  seeds: {{first: 0, count: 1000000000000}}\n", "sweep.seeds.count"),
    ("  random: {{count: 1000000000000, ranges: {{x_P0: [-1, -0.5]}}}}\n",
     "sweep.random.count"),
])
def test_a_huge_count_is_refused_before_it_is_listed(tmp_path, part, field):
    """A seed count of 10**12 would have been listed as a tuple (memory) first."""
    body = "study: s\nsweep:\n  diagram: {diagram}\n" + part
    status, out, err = run("sweep", write(tmp_path, body), "--quiet")
    assert status == 2 and out == "" and err.count("\n") == 1
    assert f"{field}: 1000000000000 runs is over the limit of 1000000" in err


def test_the_limit_is_raised_on_purpose(tmp_path):
    body = ("study: s\nsweep:\n  diagram: {diagram}\n  seeds: {{first: 0, count: 12}}\n"
            "  max_runs: 10\n")
    with pytest.raises(Exception, match="sweep.seeds.count: 12 runs is over the limit of 10"):
        load_sweep(write(tmp_path, body), check=False)
    assert load_sweep(write(tmp_path, body), check=False, max_runs=12).size == 12
    raised = body.replace("max_runs: 10", "max_runs: 2000000").replace("count: 12",
                                                                      "count: 1500000")
    assert load_sweep(write(tmp_path, raised), check=False).size == 1_500_000
    with pytest.raises(Exception, match="max_runs 0: expected a whole number"):
        load_sweep(write(tmp_path, body.replace("max_runs: 10", "max_runs: 0")))
