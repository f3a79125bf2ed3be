"""The metrics a study asks for: final/min/max of logged signals on a first-order lag
whose answers are known in closed form, through the whole sweep (chunks, batch, table);
bad metrics, grids and diagram choices as one line."""

import math
import textwrap

import pytest

from cli_run import run_cli as run

pytest.importorskip("pyarrow")
pytest.importorskip("tqdm")

import pyarrow.parquet as pq  # noqa: E402

from beltsync.sweep import load_sweep, run_sweep  # noqa: E402
from beltsync.sweep.cases import cases  # noqa: E402
from beltsync.sweep.runner import run_case, run_chunk  # noqa: E402

# y' = (level - y) / tau from y(0) = 0 under a constant level: y(t) = level (1 - e^(-t/tau))
# rises monotonically, so min(y) = y(0) = 0, max(y) = final(y) = y(T); the error
# e = level - y falls from level to level e^(-T/tau). `both` is [y, e] (a mux).
LAG = """\
diagram: lag
parameters: {level: 1.0, tau: 0.2}
blocks:
  drive: {type: constant, value: level}
  error: {type: sum, signs: "+-"}
  lag: {type: transfer_function, num: [1], den: [tau, 1]}
  both: {type: mux, sizes: [1, 1]}
wires:
  - drive.y -> error.u1
  - lag.y -> error.u2
  - drive.y -> lag.u
  - lag.y -> both.u1
  - error.y -> both.u2
solver: {method: ode5, step: 1.0e-3, stop_time: 0.5}
log:
  y: lag.y
  e: error.y
  both: both.y
"""

STUDY = """\
study: lag_metrics
sweep:
  diagram: lag.yaml
  grid:
    level: [1.0, -2.0]
    tau: {{from: 0.1, to: 0.3, count: 3}}
  chunk: 4
  metrics:
{metrics}
"""

METRICS = """\
    - final(y)
    - min(y)
    - max(lag.y)
    - max(both[1])
    - e_end: final(e)
    - min(both[0])
"""

# ODE5 on a linear lag with h = 1e-3 and tau >= 0.1 s: local error ~ (h/tau)^6 / 720,
# about 1e-15 a step; 500 steps stay within 1e-12 of the closed form.
TOL = 1e-12


def write(tmp_path, metrics=METRICS, diagram=LAG, study=STUDY):
    (tmp_path / "lag.yaml").write_text(diagram)
    path = tmp_path / "study.yaml"
    path.write_text(study.format(metrics=metrics))
    return path


def expected(level, tau, T=0.5):
    y_end = level * (1 - math.exp(-T / tau))
    return {"final(y)": y_end, "min(y)": min(0.0, y_end), "max(lag.y)": max(0.0, y_end),
            "max(both[1])": max(level, level - y_end), "e_end": level - y_end,
            "min(both[0])": min(0.0, y_end)}


def test_final_min_max_against_the_closed_form(tmp_path):
    spec = load_sweep(write(tmp_path))
    out = tmp_path / "out"
    run_sweep(spec, out, jobs=1, progress=False)
    table = pq.read_table(out / "runs.parquet")
    assert table.column_names == ["index", "level", "tau", "seed", "stop_reason",
                                  "stop_time", "message", "final(y)", "min(y)",
                                  "max(lag.y)", "max(both[1])", "e_end", "min(both[0])"]
    rows = table.to_pylist()
    assert len(rows) == 6
    for row in rows:
        assert row["stop_reason"] == "stop_time" and row["stop_time"] == pytest.approx(0.5)
        for name, value in expected(row["level"], row["tau"]).items():
            assert row[name] == pytest.approx(value, abs=TOL), (name, row)
    # a falling response (level -2): its smallest value is at the end, its largest at 0
    falling = next(r for r in rows if r["level"] == -2.0 and r["tau"] == 0.1)
    assert falling["min(y)"] == pytest.approx(-2.0 * (1 - math.exp(-5.0)), abs=TOL)
    assert falling["max(lag.y)"] == 0.0


def test_batched_rows_equal_single_runs(tmp_path):
    """A chunk (one batch) gives each case's row as the case run alone does."""
    spec = load_sweep(write(tmp_path))
    chunk = cases(spec, 0, 6)
    assert run_chunk(spec, chunk) == [run_case(spec, case) for case in chunk]


def test_the_signals_set_is_the_default(tmp_path):
    body = STUDY.replace("  metrics:\n{metrics}\n", "")
    spec = load_sweep(write(tmp_path, study=body))
    row = run_chunk(spec, cases(spec, 0, 1))[0]
    names = [k for k in row if "(" in k]
    assert names == [f"{f}({s})" for s in ("y", "e") for f in ("final", "min", "max")] + \
        [f"{f}(both[{k}])" for k in (0, 1) for f in ("final", "min", "max")]
    assert row["final(both[1])"] == pytest.approx(row["final(e)"], abs=0.0)
    assert row["max(e)"] == 1.0          # e(0) = level - 0


BAD = [
    ("    - mean(y)\n", 9, "sweep.metrics[0]", "unknown metric 'mean'"),
    ("    - max(z)\n", 9, "sweep.metrics[0]", "no logged signal 'z'"),
    ("    - final(y)\n    - max(both)\n", 10, "sweep.metrics[1]", "has 2 elements"),
    ("    - max(both[2])\n", 9, "sweep.metrics[0]", "has 2 elements (0 to 1)"),
    ("    - max y\n", 9, "sweep.metrics[0]", "expected final(SIGNAL)"),
    ("    - table3\n", 9, "sweep.metrics[0]", "table3 needs the diagram to log"),
    ("    - final(y)\n    - final(y)\n", 10, "sweep.metrics[1]", "asked for twice"),
    ("    - seed: final(y)\n", 9, "sweep.metrics[0]", "column 'seed'"),
    ("    - level: final(y)\n", 9, "sweep.metrics[0]", "a swept parameter"),
]


@pytest.mark.parametrize("metrics, line, field, words", BAD)
def test_bad_metrics_are_one_line(tmp_path, metrics, line, field, words):
    path = write(tmp_path, metrics=metrics)
    status, out, err = run("sweep", path, "--out", tmp_path / "out")
    assert status == 2 and out == "" and err.count("\n") == 1, err
    assert f"{path}:{line}: {field}: " in err and words in err, err
    assert not (tmp_path / "out").exists()


BAD_GRIDS = [
    ("{from: 0.3, to: 0.1, count: 3}", "sweep.grid.tau.to", "must be below"),
    ("{from: 0.1, to: 0.3, count: 1}", "sweep.grid.tau.count", "2 to"),
    ("{from: 0.1, to: 0.3}", "sweep.grid.tau", "expected {from, to, count}"),
    ("{from: 0.1, to: 0.3, step: 0}", "sweep.grid.tau.step", "positive"),
    ("{from: 0.1, to: 0.3, step: 1.0e-9}", "sweep.grid.tau.step", "at most"),
    ("{scenarios: nowhere.yaml}", "sweep.grid.tau.scenarios", "no scenarios file"),
]


@pytest.mark.parametrize("grid, field, words", BAD_GRIDS)
def test_bad_grids_are_one_line(tmp_path, grid, field, words):
    study = STUDY.replace("{{from: 0.1, to: 0.3, count: 3}}", grid.replace("{", "{{")
                          .replace("}", "}}"))
    path = write(tmp_path, study=study)
    status, out, err = run("sweep", path, "--out", tmp_path / "out")
    assert status == 2 and out == "" and err.count("\n") == 1, err
    assert f"{path}:" in err and f": {field}: " in err and words in err, err


def test_ranges_and_a_ladder_give_their_values(tmp_path):
    study = STUDY.replace("{{from: 0.1, to: 0.3, count: 3}}",
                          "{{from: 0.1, to: 0.3, step: 0.1}}")
    spec = load_sweep(write(tmp_path, study=study))
    # 0.1 + 2 * 0.1 is 0.30000000000000004 in floating point: written 0.3
    assert dict(spec.grid)["tau"] == (0.1, 0.2, 0.3)
    spec = load_sweep(write(tmp_path))
    assert dict(spec.grid)["tau"] == (0.1, 0.2, 0.3)


def test_a_choice_of_diagrams(tmp_path):
    """Two diagrams, one with the lag's block changed into an integrator (y = level t):
    the diagram varies slowest, the column names it, each row is its own diagram's."""
    study = textwrap.dedent("""\
        study: choice
        sweep:
          diagram:
            lag: lag.yaml
            ramp: {file: lag.yaml, blocks: {lag: {type: integrator, num: null, den: null}}}
          grid: {level: [1.0, 3.0]}
          metrics: [final(y)]
        """)
    (tmp_path / "choice.yaml").write_text(study)
    (tmp_path / "lag.yaml").write_text(LAG)
    spec = load_sweep(tmp_path / "choice.yaml")
    rows = run_chunk(spec, cases(spec))
    assert [(r["diagram"], r["level"]) for r in rows] == [
        ("lag", 1.0), ("lag", 3.0), ("ramp", 1.0), ("ramp", 3.0)]
    assert rows[1]["final(y)"] == pytest.approx(3.0 * (1 - math.exp(-2.5)), abs=TOL)
    # the integrator of a constant: exact to round-off
    assert rows[3]["final(y)"] == pytest.approx(3.0 * 0.5, rel=1e-12)
    bad = study.replace("type: integrator", "type: no_such_block")
    (tmp_path / "choice.yaml").write_text(bad)
    status, _, err = run("sweep", tmp_path / "choice.yaml")
    assert status == 2 and err.count("\n") == 1
    assert f"{tmp_path / 'choice.yaml'}:5: sweep.diagram.ramp: " in err, err


def test_a_changed_block_takes_a_list(tmp_path):
    """A choice that gives the lag a numerator of 2 (a list in the study, as in the
    diagram): its final value is twice the lag's, 2 (1 - e^(-T/tau))."""
    (tmp_path / "lag.yaml").write_text(LAG)
    (tmp_path / "two.yaml").write_text(textwrap.dedent("""\
        study: two
        sweep:
          diagram:
            double: {file: lag.yaml, blocks: {lag: {num: [2]}}}
          metrics: [final(y)]
        """))
    spec = load_sweep(tmp_path / "two.yaml")
    (row,) = run_chunk(spec, cases(spec))
    assert row["diagram"] == "double"
    assert row["final(y)"] == pytest.approx(2 * (1 - math.exp(-2.5)), abs=TOL)
