"""Tests of lookup_1d, lookup_2d and from_data against numpy and scipy's
interpolators, their load-time errors, and a diagram of them on every engine."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator, interp1d

from beltsync.errors import DiagramError, ParameterError
from beltsync.primitives import make_block

from block_runs import assert_engines_agree, load_text, run_engines

# interpolation of numbers of order 1-10 in another order of operations than scipy's
INTERPOLATION_TOL = 1e-13

BREAKS = [-1.0, 0.0, 0.5, 2.0, 3.0]
TABLE = [2.0, -1.0, 4.0, 0.5, 0.0]
POINTS = np.array([-3.0, -1.0, -0.4, 0.0, 0.2, 0.5, 1.7, 2.0, 2.9, 3.0, 5.5])


def out(block, *parts):
    u = np.concatenate([np.atleast_1d(np.asarray(p, float)) for p in parts])
    return block.output(0.0, block.initial_state(), u)


def test_lookup_1d_clip_is_np_interp():
    block = make_block("lookup_1d", breakpoints=BREAKS, table=TABLE, size=POINTS.size)
    np.testing.assert_allclose(out(block, POINTS), np.interp(POINTS, BREAKS, TABLE),
                               rtol=0, atol=INTERPOLATION_TOL)


def test_lookup_1d_linear_extrapolation_is_scipys():
    block = make_block("lookup_1d", breakpoints=BREAKS, table=TABLE,
                       extrapolation="linear", size=POINTS.size)
    expected = interp1d(BREAKS, TABLE, fill_value="extrapolate")(POINTS)
    np.testing.assert_allclose(out(block, POINTS), expected, rtol=0, atol=INTERPOLATION_TOL)


ROWS = [0.0, 1.0, 3.0]
COLUMNS = [-2.0, 0.0, 1.0, 4.0]
GRID = [[1.0, 2.0, 0.0, -1.0], [3.0, -2.0, 5.0, 2.0], [0.5, 1.5, 2.5, 7.0]]


@pytest.mark.parametrize("extrapolation", ["clip", "linear"])
def test_lookup_2d_is_scipys_bilinear_interpolation(extrapolation):
    rng = np.random.default_rng(5)
    u1, u2 = rng.uniform(-1.0, 4.0, 50), rng.uniform(-4.0, 6.0, 50)
    block = make_block("lookup_2d", row_breakpoints=ROWS, column_breakpoints=COLUMNS,
                       table=GRID, extrapolation=extrapolation, size=50)
    interpolator = RegularGridInterpolator((ROWS, COLUMNS), np.array(GRID),
                                           bounds_error=False, fill_value=None)
    if extrapolation == "clip":
        points = np.column_stack([np.clip(u1, 0.0, 3.0), np.clip(u2, -2.0, 4.0)])
    else:
        points = np.column_stack([u1, u2])
    np.testing.assert_allclose(out(block, u1, u2), interpolator(points), rtol=0,
                               atol=INTERPOLATION_TOL)


@pytest.mark.parametrize("params, field", [
    ({"breakpoints": [0.0, 1.0, 1.0], "table": [0.0, 1.0, 2.0]}, "strictly increasing"),
    ({"breakpoints": [0.0], "table": [1.0]}, "at least two"),
    ({"breakpoints": [0.0, 1.0], "table": [1.0, 2.0, 3.0]}, "'table' has 3"),
])
def test_lookup_1d_refuses_bad_tables(params, field):
    with pytest.raises(ParameterError, match=field):
        make_block("lookup_1d", **params)


def test_table_sizes_are_checked_at_load_on_one_line(tmp_path):
    text = """
    diagram: bad
    blocks:
      map: {type: lookup_2d, row_breakpoints: [0, 1], column_breakpoints: [0, 1, 2],
            table: [[1, 2], [3, 4]]}
      a: {type: constant}
      b: {type: constant}
    wires:
      - a.y -> map.u1
      - b.y -> map.u2
    """
    with pytest.raises(DiagramError) as error:
        load_text(tmp_path, text)
    message = str(error.value)
    assert "\n" not in message and "d.yaml:4: blocks.map.table:" in message
    assert "(2, 3)" in message


# -- from_data ---------------------------------------------------------------------------
TIMES = [0.0, 1.0, 1.0, 2.5, 4.0]
VALUES = [[0.0, 10.0], [2.0, 10.0], [-1.0, 0.0], [2.0, 3.0], [2.0, 6.0]]


def at(block, t):
    return block.output(t, np.zeros(0), np.zeros(0))


def test_from_data_interpolates_holds_and_jumps():
    linear = make_block("from_data", timepts=TIMES, values=VALUES)
    assert linear.n_outputs == 2
    assert at(linear, -1.0).tolist() == [0.0, 10.0]
    assert at(linear, 0.5).tolist() == [1.0, 10.0]
    # a repeated time is a jump: from t = 1 the later row
    assert at(linear, 1.0).tolist() == [-1.0, 0.0]
    assert at(linear, 1.75).tolist() == [0.5, 1.5]
    assert at(linear, 9.0).tolist() == [2.0, 6.0]
    held = make_block("from_data", timepts=TIMES, values=VALUES, interpolation="hold",
                      after_end="zero")
    assert at(held, 0.99).tolist() == [0.0, 10.0]
    assert at(held, 3.0).tolist() == [2.0, 3.0]
    assert at(held, 4.0).tolist() == [2.0, 6.0] and at(held, 4.5).tolist() == [0.0, 0.0]


def test_from_data_reads_csv_and_npz(tmp_path):
    csv = tmp_path / "series.csv"
    csv.write_text("time,a,b\n" + "\n".join(f"{t},{a},{b}" for t, (a, b) in
                                            zip(TIMES, VALUES)) + "\n")
    npz = tmp_path / "series.npz"
    np.savez(npz, timepts=np.array(TIMES), values=np.array(VALUES))
    for path in (csv, npz):
        block = make_block("from_data", file=str(path))
        assert at(block, 1.75).tolist() == [0.5, 1.5], path.suffix
    vector = make_block("from_data", timepts=[0.0, 2.0], values=[1.0, 3.0])
    assert vector.n_outputs == 1 and at(vector, 0.5).tolist() == [1.5]


@pytest.mark.parametrize("params, field", [
    ({"timepts": [0.0, 1.0, 2.0], "values": [1.0, 2.0]}, "'values' have 2 rows for 3 times"),
    ({"timepts": [0.0, 2.0, 1.0], "values": [1.0, 2.0, 3.0]}, "non-decreasing"),
    ({"file": "missing.csv"}, "cannot read"),
    ({"file": "x.csv", "timepts": [0.0, 1.0], "values": [0.0, 1.0]}, "one or the other"),
])
def test_from_data_refuses_bad_series(params, field):
    with pytest.raises(ParameterError, match=field):
        make_block("from_data", **params)


DIAGRAM = """
diagram: tables
blocks:
  series: {type: from_data, timepts: [0, 1, 1, 2.5, 4], values: [0, 2, -1, 2, 2]}
  clock: {type: clock}
  curve: {type: lookup_1d, breakpoints: [-1, 0, 0.5, 2, 3], table: [2, -1, 4, 0.5, 0],
          extrapolation: linear}
  map: {type: lookup_2d, row_breakpoints: [0, 1, 3], column_breakpoints: [-2, 0, 1, 4],
        table: [[1, 2, 0, -1], [3, -2, 5, 2], [0.5, 1.5, 2.5, 7]]}
wires:
  - series.y -> curve.u
  - series.y -> map.u1
  - clock.y -> map.u2
solver: {method: ode4, step: 0.01, stop_time: 5}
log: [series.y, curve.y, map.y]
"""


def test_diagram_on_every_engine(tmp_path):
    results = run_engines(load_text(tmp_path, DIAGRAM))
    assert_engines_agree(results)
    r = results["compiled"]
    t = r.time
    series = np.where(t < 1.0, 2.0 * t, np.interp(t, [1.0, 2.5, 4.0], [-1.0, 2.0, 2.0]))
    np.testing.assert_allclose(r["series.y"], series, rtol=0, atol=INTERPOLATION_TOL)
    curve = interp1d(BREAKS, TABLE, fill_value="extrapolate")(series)
    np.testing.assert_allclose(r["curve.y"], curve, rtol=0, atol=INTERPOLATION_TOL)
    grid = RegularGridInterpolator((ROWS, COLUMNS), np.array(GRID))
    points = np.column_stack([np.clip(series, 0.0, 3.0), np.clip(t, -2.0, 4.0)])
    np.testing.assert_allclose(r["map.y"], grid(points), rtol=0, atol=INTERPOLATION_TOL)
