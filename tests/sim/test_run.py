"""Tests of running a diagram (:mod:`beltsync.sim.run`), its results and ``beltsync simulate``.

The semantics under test are those of the module docstring of ``beltsync.sim.run``:
integer-counter time, sample hits at step starts with every stage of a step seeing the
same held values, stop conditions located inside the step, clean ends on non-finite
values and raised flags, and export to CSV, NPZ and JSON.

Reference values are analytic, never the code's own output: ``exp(-t)`` solves
y' = -y from 1, so y = 1/2 at ln 2 and y = 0.9 at ln(10/9); ``exp(t)`` reaches 2 at
ln 2; ``10 / (1 - 10 t)`` solves y' = y^2 from 10 and is infinite at t = 0.1; the
integral of a piecewise-constant signal is the sum of step length times value; noise
samples are recomputed from :func:`beltsync.primitives.sources.uniform_unit` at the hit
index ``k = n // 5``; a fixed-step method of order p has global error ~ C h^p.

Two small diagrams are written here. ``bench`` holds every feature (decay loop with a
stop condition, two-element uniform noise, its integral, a clock and two zero-order
holds of it with periods 5 and 3 steps, a y' = y^2 loop that is idle from 0, and a
step used as a ``fail_on`` flag); all its variants differ only in parameter values,
so the compiled engine builds it once (numba: ~10-60 s the first time, then cached on
disk). ``decay`` (y' = -y alone) serves the solver-order and integer-time tests.
"""

import csv
import json
import math
import os
import stat

import control as ct
import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.errors import DiagramError, SimulationError
from beltsync.primitives.sources import uniform_unit
from beltsync.sim.results import Run
from beltsync.sim.run import simulate
from cli_run import run_cli

ENGINES = ["compiled", "python", "reference"]
EPS = np.finfo(float).eps
STEP = 1e-3            # the bench's step (s)
PERIOD = 5             # steps per sample of the noise and the first hold
PERIOD_3 = 3           # steps per sample of the second hold

BENCH = """\
diagram: bench
parameters:
  rate: 1            # 1/s, decay.y' = -rate * decay.y
  y0: 1
  blow0: 0           # blow.y' = blow.y^2: idle from 0
  threshold: 0.5
  after: 0
  Ts: 5.0e-3         # s, noise and zoh sample time (5 steps)
  Ts3: 3.0e-3        # s, zoh3 sample time (3 steps)
  flag_time: 100     # s, when the fail_on flag rises
seed: 1
blocks:
  decay: {{type: integrator, initial: y0}}
  minus: {{type: gain, K: -rate}}
  noise: {{type: uniform_noise, low: -1, high: 2, size: 2, seed: seed, sample_time: Ts}}
  acc: {{type: integrator}}
  clock: {{type: clock}}
  zoh: {{type: zero_order_hold, sample_time: Ts}}
  zoh3: {{type: zero_order_hold, sample_time: Ts3}}
  blow: {{type: integrator, initial: blow0}}
  square: {{type: product, ops: "**"}}
  flag: {{type: step, step_time: flag_time, final: 1}}
wires:
  - decay.y -> minus.u
  - minus.y -> decay.u
  - noise.y[0] -> acc.u
  - clock.y -> zoh.u
  - clock.y -> zoh3.u
  - blow.y -> square.u1
  - blow.y -> square.u2
  - square.y -> blow.u
solver: {{method: ode5, step: 1.0e-3, stop_time: 1, rtol: 1.0e-8, atol: 1.0e-12}}
stop: {{signal: decay.y, {direction}: threshold, after: after}}
fail_on: [flag.y]
log: [decay.y, noise.y, acc.y, clock.y, zoh.y, zoh3.y, blow.y, flag.y]
"""

DECAY = """\
diagram: decay
blocks:
  decay: {type: integrator, initial: 1}
  minus: {type: gain, K: -1}
wires:
  - decay.y -> minus.u
  - minus.y -> decay.u
solver: {method: ode5, step: 1.0e-3, stop_time: 1, rtol: 1.0e-8, atol: 1.0e-12}
log: [decay.y]
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("diagrams")
    out = {}
    for name, text in [("bench", BENCH.format(direction="below")),
                       ("bench_above", BENCH.format(direction="above")),
                       ("decay", DECAY)]:
        out[name] = folder / f"{name}.yaml"
        out[name].write_text(text)
    return out


@pytest.fixture(scope="module")
def bench(files):
    """bench(**overrides) -> the bench model with parameter overrides."""
    def make(direction="below", **overrides):
        path = files["bench" if direction == "below" else "bench_above"]
        return load_model(path, {k: str(v) for k, v in overrides.items()})
    return make


def noise_samples(seed, n_rows, low=-1.0, high=2.0):
    """The noise block's output row by row: sample k = n // PERIOD of the stream."""
    return np.array([low + (high - low) * uniform_unit(seed, 2, n // PERIOD)
                     for n in range(n_rows)])


# ---------------------------------------------------------------------------------------
# Stop conditions

@pytest.mark.parametrize("engine", ENGINES)
def test_stop_below_ends_at_ln2_with_the_last_row_there(bench, engine):
    result = simulate(bench(), engine=engine)
    assert result.stop_reason == "condition"
    # ode5 at h = 1e-3: global error ~ h^5 ~ 1e-15, dense output (order 4) ~ h^5 per
    # step, root located to 1e-14 s; 1e-9 is the requested bound with ample room.
    assert abs(result.stop_time - math.log(2)) <= 1e-9
    assert result.time[-1] == result.stop_time
    assert abs(result["decay.y"][-1] - 0.5) <= 1e-9          # same reasons as above
    # every earlier row is a whole step n * h, before the crossing, above 1/2
    n_rows = result.time.size - 1
    assert n_rows == math.floor(math.log(2) / STEP) + 1
    assert np.array_equal(result.time[:-1], [n * STEP for n in range(n_rows)])
    assert np.all(result["decay.y"][:-1] > 0.5)
    assert "decay.y < 0.5" in result.message


@pytest.mark.parametrize("engine", ENGINES)
def test_after_arms_the_condition_later(bench, engine):
    # y = 0.9 at ln(10/9) = 0.105 s; armed at 0.5 s the condition already holds, so the
    # run ends when it is armed, not at the crossing nor at the next whole step.
    unarmed = simulate(bench(threshold=0.9), engine=engine)
    assert abs(unarmed.stop_time - math.log(10 / 9)) <= 1e-9   # as for ln 2 above
    for after in (0.5, 0.5005):          # on a step boundary, and inside a step
        armed = simulate(bench(threshold=0.9, after=after), engine=engine)
        assert armed.stop_reason == "condition"
        # `after` is reached either as a step start (500 * 1e-3, exact to ~1e-16) or
        # located inside a step exactly at `after`: 1e-12 leaves room for round-off.
        assert abs(armed.stop_time - after) <= 1e-12
        assert armed.time[-1] == armed.stop_time
        assert abs(armed["decay.y"][-1] - math.exp(-after)) <= 1e-9   # ode5, as above


@pytest.mark.parametrize("engine", ENGINES)
def test_stop_above(bench, engine):
    result = simulate(bench("above", rate=-1, threshold=2), engine=engine)  # y = e^t
    assert result.stop_reason == "condition"
    # ode5 on y' = y at h = 1e-3: global error ~ h^5 e^t ~ 1e-15; as for ln 2 above.
    assert abs(result.stop_time - math.log(2)) <= 1e-9
    assert result.time[-1] == result.stop_time
    assert np.all(result["decay.y"][:-1] < 2)
    assert "decay.y > 2" in result.message


def test_a_condition_that_holds_at_the_start_ends_the_run_there(bench):
    for engine, solver in [("compiled", None), ("python", None), ("python", "RK45")]:
        result = simulate(bench(threshold=2), engine=engine, solver=solver)
        assert (result.stop_reason, result.stop_time, result.time.tolist()) == \
            ("condition", 0.0, [0.0])


# ---------------------------------------------------------------------------------------
# Sample and hold

@pytest.mark.parametrize("engine", ENGINES)
def test_held_values_change_only_at_hits_and_are_the_pure_samples(bench, engine):
    result = simulate(bench(threshold=-1), engine=engine, stop_time=0.1)
    n = np.arange(result.time.size)
    assert n[-1] == 100
    noise = result["noise.y"]
    # the block's pure function of the hit index, computed here independently
    assert np.array_equal(noise, noise_samples(1, n.size))
    changed = np.any(noise[1:] != noise[:-1], axis=1)
    assert np.array_equal(changed, n[1:] % PERIOD == 0)
    # a zero-order hold of the clock holds t_k = k * Ts exactly (the step start's time)
    assert np.array_equal(result["zoh.y"], (PERIOD * (n // PERIOD)) * STEP)
    assert np.array_equal(result["zoh3.y"], (PERIOD_3 * (n // PERIOD_3)) * STEP)
    # Every stage of a step sees that step's held value, so the integral of the noise
    # is exactly h * (sum of the held values so far). Each step adds h * value through
    # seven stage weights summing to 1 (~8 eps relative) to |acc| <= 0.2: 100 steps stay
    # below 1e-13; a stage seeing the next sample would be off by ~h * 3 = 3e-3.
    expected = np.concatenate([[0.0], np.cumsum(noise[:-1, 0]) * STEP])
    assert np.max(np.abs(result["acc.y"] - expected)) <= 1e-13


def test_same_seed_same_noise_across_runs_and_a_new_seed_differs(bench):
    first = simulate(bench(threshold=-1), stop_time=0.05, engine="compiled")
    again = simulate(bench(threshold=-1), stop_time=0.05, engine="compiled")
    assert np.array_equal(first["noise.y"], again["noise.y"])
    other = simulate(bench(threshold=-1, seed=2), stop_time=0.05, engine="compiled")
    assert other.seed == 2 and first.seed == 1
    assert np.array_equal(other["noise.y"], noise_samples(2, other.time.size))
    assert np.all(other["noise.y"] != first["noise.y"])


@pytest.mark.parametrize("engine", ENGINES)
def test_a_shorter_run_is_the_start_of_a_longer_one(bench, engine):
    # t = 0.05 is a sample hit (n = 50): the short run's last row shows the new held
    # values too (it used to keep the old ones).
    long = simulate(bench(threshold=-1), engine=engine, stop_time=0.1)
    short = simulate(bench(threshold=-1), engine=engine, stop_time=0.05)
    assert short.time.size == 51
    for label, values in short.signals.items():
        assert np.array_equal(values, long[label][:51]), label


@pytest.mark.parametrize("solver", ["RK45", "DOP853", "LSODA"])
def test_variable_step_solvers_keep_the_sample_hits(bench, solver):
    result = simulate(bench(threshold=-1), engine="python", solver=solver, stop_time=0.1)
    n = np.arange(result.time.size)
    assert np.array_equal(result.time, [k * STEP for k in n])
    assert np.array_equal(result["noise.y"], noise_samples(1, n.size))
    # holds of periods 5 and 3 steps: every hit starts a segment (both periods)
    assert np.array_equal(result["zoh.y"], (PERIOD * (n // PERIOD)) * STEP)
    assert np.array_equal(result["zoh3.y"], (PERIOD_3 * (n // PERIOD_3)) * STEP)
    # Within a segment acc' is a constant, which Runge-Kutta (weights summing to 1) and
    # LSODA's Adams/BDF formulas integrate exactly: only round-off remains, ~eps |acc|
    # (|acc| <= 0.2) per internal step, and far fewer than 5000 steps are taken: < 1e-12.
    # A segment that saw the wrong held value would be off by ~h * 3 = 3e-3.
    expected = np.concatenate([[0.0], np.cumsum(result["noise.y"][:-1, 0]) * STEP])
    assert np.max(np.abs(result["acc.y"] - expected)) <= 1e-12


@pytest.mark.parametrize("sample_time", [2.5e-3, 5e-4])
def test_a_sample_time_that_is_not_whole_steps_is_refused(bench, sample_time):
    # at load, as check refuses what a run would (the diagram's own step)
    with pytest.raises(DiagramError, match=r"blocks.noise.sample_time: .*not a whole "
                                           "number of solver steps"):
        bench(Ts=sample_time)
    # and by a run whose step puts a good sample time (5e-3 s) off the grid
    model = bench()
    for engine in ("compiled", "python"):
        with pytest.raises(SimulationError, match="'noise'.*not a whole number of steps"):
            simulate(model, engine=engine, step=2e-3)


# ---------------------------------------------------------------------------------------
# Time

@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_time_is_an_integer_counter_times_the_step(files, engine):
    h = 1e-4
    result = simulate(load_model(files["decay"]), engine=engine, step=h, stop_time=1.0)
    expected = [n * h for n in range(10001)]
    assert result.time.tolist() == expected
    # the test can tell: a summed time drifts away from n * h
    summed = np.cumsum([0.0] + [h] * 10000)
    assert not np.array_equal(summed, expected)


def test_a_stop_time_off_the_grid_ends_with_a_short_step(files):
    result = simulate(load_model(files["decay"]), engine="python", step=0.3, stop_time=1.0)
    # four whole steps n * 0.3 (not summed), then a last step of 0.1 s to the stop time
    assert result.time.tolist() == [n * 0.3 for n in range(4)] + [1.0]
    # the short last step integrates exactly that far: ode5 with h = 0.3, error ~1e-5
    assert abs(result["decay.y"][-1] - math.exp(-1)) <= 1e-5


# ---------------------------------------------------------------------------------------
# Ending on trouble

@pytest.mark.parametrize("engine", ENGINES)
def test_a_blow_up_ends_cleanly_naming_the_block(bench, engine):
    result = simulate(bench(blow0=10, threshold=-1), engine=engine, stop_time=0.5)
    assert result.stop_reason == "nonfinite"      # the same reason on every engine
    assert "'blow'" in result.message or "'square'" in result.message
    # y = 10/(1 - 10 t) is finite (and computed accurately) for t < 0.1 and infinite
    # at 0.1; past it the discrete solution grows by squaring, overflowing in a few
    # steps: the run ends in (0.095, 0.2).
    assert 0.095 < result.stop_time < 0.2
    # every step up to the end is kept
    rows = result.time.size
    assert result.time.tolist() == [n * STEP for n in range(rows)]
    assert rows >= round(result.stop_time / STEP)
    early = result.time <= 0.05
    exact = 10 / (1 - 10 * result.time[early])
    # ode5 with h y <= 0.02 for t <= 0.05: relative global error ~ (h y)^5 ~ 1e-9
    assert np.max(np.abs(result["blow.y"][early] / exact - 1)) <= 1e-7


@pytest.mark.parametrize("engine", ENGINES)
def test_a_raised_flag_ends_the_run(bench, engine):
    result = simulate(bench(flag_time=0.05, threshold=-1), engine=engine)
    assert result.stop_reason == "flag"
    assert result.stop_time == 50 * STEP == 0.05
    assert result.time[-1] == 0.05
    assert result["flag.y"][-1] == 1 and np.all(result["flag.y"][:-1] == 0)
    assert "flag.y" in result.message


# ---------------------------------------------------------------------------------------
# Solvers through simulate

FIXED_ORDERS = {"ode1": 1, "ode2": 2, "ode3": 3, "ode4": 4, "ode5": 5}


@pytest.mark.parametrize("solver", FIXED_ORDERS)
def test_fixed_step_solvers_converge_with_their_order(files, solver):
    model = load_model(files["decay"])
    steps = [1 / 4, 1 / 8, 1 / 16, 1 / 32]
    errors = [abs(simulate(model, engine="python", solver=solver, step=h)["decay.y"][-1]
                  - math.exp(-1)) for h in steps]
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    # the smallest error (ode5, h = 1/32: ~3e-12) is far above round-off (~1e-15), so
    # the log-log slope is the order up to the asymptotic regime's drift: within 0.2.
    assert abs(slope - FIXED_ORDERS[solver]) <= 0.2


@pytest.mark.parametrize("solver", ["RK45", "DOP853", "LSODA"])
def test_variable_step_solvers_match_the_exact_solution(files, solver):
    model = load_model(files["decay"])        # rtol 1e-8, atol 1e-12
    result = simulate(model, engine="python", solver=solver, step=1e-2)
    assert result.solver == solver
    assert result.time.tolist() == [n * 1e-2 for n in range(101)]
    error = np.abs(result["decay.y"] - np.exp(-result.time))
    # The controllers keep each step's local error estimate below atol + rtol |y|; on
    # the contractive y' = -y global errors do not grow, and stay within a small
    # multiple of rtol (measured ~0.3-3 rtol): 10 (rtol |y| + atol) is the bound.
    assert np.all(error <= 10 * (1e-8 * np.abs(result["decay.y"]) + 1e-12))


def test_variable_step_stop_condition(bench):
    result = simulate(bench(), engine="python", solver="RK45")
    assert result.stop_reason == "condition"
    # the event is located on the dense output, whose error is ~rtol |y| = 5e-9 in y;
    # with |y'| = 1/2 at the crossing that is 1e-8 s: 1e-7 bounds it with room.
    assert abs(result.stop_time - math.log(2)) <= 1e-7
    assert result.time[-1] == result.stop_time


def test_bad_settings_are_refused(files):
    model = load_model(files["decay"])
    for kwargs in ({"step": -1e-3}, {"step": 0.0}, {"step": math.nan},
                   {"stop_time": 0.0}, {"stop_time": math.inf}, {"step": 1e-300},
                   {"solver": "ode9"}, {"engine": "fast"}):
        with pytest.raises(SimulationError):
            simulate(model, **kwargs)


# ---------------------------------------------------------------------------------------
# Results

@pytest.fixture(scope="module")
def result(bench):
    return simulate(bench(threshold=-1), engine="python", stop_time=0.02)


def test_csv_npz_json_round_trip_exactly(result, tmp_path):
    names = result.column_names()
    assert names[:4] == ["time", "decay.y", "noise.y[0]", "noise.y[1]"]
    table = result.table()
    assert table.shape == (21, len(names))

    with open(result.to_csv(tmp_path / "run.csv"), newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == names
    # repr floats: the text gives back every value bit for bit
    assert np.array_equal(np.array(rows[1:], dtype=float), table)

    with np.load(result.to_npz(tmp_path / "run.npz")) as data:
        assert set(data.files) == {"time", *result.signals}
        assert np.array_equal(data["time"], result.time)
        for label, values in result.signals.items():
            assert np.array_equal(data[label], values)

    data = json.loads(result.to_json(tmp_path / "run.json").read_text())
    assert data["stop_reason"] == "stop_time" and data["n_times"] == 21
    assert np.array_equal(data["time"], result.time)
    for label, values in result.signals.items():
        assert np.array_equal(np.array(data["signals"][label]), values)


def test_time_response_data_has_the_labels(result):
    response = result.to_response()
    assert isinstance(response, ct.TimeResponseData)
    assert response.output_labels == result.column_names()[1:]
    assert np.array_equal(response.time, result.time)
    assert np.array_equal(response.outputs, result.table()[:, 1:].T)


def test_writing_into_a_missing_folder_creates_it(result, tmp_path):
    path = result.to_csv(tmp_path / "new" / "deeper" / "run.csv")
    assert path.exists()
    assert os.listdir(path.parent) == ["run.csv"]


def test_a_failed_write_leaves_no_partial_file(result, tmp_path, monkeypatch):
    target = tmp_path / "run.npz"
    result.to_npz(target)
    before = target.read_bytes()

    def fail(handle, **arrays):
        handle.write(b"partial")
        raise OSError("disk full")
    monkeypatch.setattr(np, "savez", fail)
    with pytest.raises(OSError, match="disk full"):
        result.to_npz(target)
    assert target.read_bytes() == before                 # the earlier file is intact
    assert os.listdir(tmp_path) == ["run.npz"]           # and no temporary file is left


def test_a_read_only_or_impossible_folder_works_or_leaves_nothing(result, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        try:
            result.to_json(locked / "run.json")
        except OSError:
            assert os.listdir(locked) == []
        else:                       # e.g. as root, permissions do not apply
            assert os.listdir(locked) == ["run.json"]
    finally:
        locked.chmod(stat.S_IRWXU)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(OSError):
        result.to_csv(blocker / "run.csv")
    assert sorted(os.listdir(tmp_path)) == ["file", "locked"]


def test_summary_is_json_ready(result):
    summary = result.summary()
    assert json.loads(json.dumps(summary)) == summary
    assert isinstance(result, Run) and summary["path"] == "python"


# ---------------------------------------------------------------------------------------
# The command line, in this process (see tests/test_cli.py)


def test_cli_json_prints_one_object(files):
    status, out, err = run_cli("simulate", files["bench"], "--json", "--stop-time", "0.02",
                               "--set", "threshold=-1")
    assert (status, err) == (0, "")
    data = json.loads(out)
    for key in ("stop_reason", "stop_time", "solver", "step", "seed", "metrics"):
        assert key in data
    assert (data["stop_reason"], data["stop_time"], data["solver"], data["step"],
            data["seed"], data["n_times"]) == ("stop_time", 0.02, "ode5", STEP, 1, 21)
    decay = data["metrics"]["decay.y"]
    # decay.y = exp(-t) on [0, 0.02]; ode5 at h = 1e-3 is exact to ~1e-15
    assert decay["max"] == 1.0 and abs(decay["final"] - math.exp(-0.02)) <= 1e-12
    noise = noise_samples(1, 21)
    assert data["metrics"]["noise.y[1]"]["min"] == noise[:, 1].min()


def test_cli_options_are_honoured(bench, files):
    status, out, err = run_cli("simulate", files["bench"], "--json", "--engine", "python",
                               "--solver", "ode4", "--step", "5e-4", "--stop-time", "0.01",
                               "--seed", "5", "--set", "threshold=-1")
    assert (status, err) == (0, "")
    data = json.loads(out)
    assert (data["solver"], data["step"], data["stop_time"], data["seed"],
            data["n_times"], data["path"]) == ("ode4", 5e-4, 0.01, 5, 21, "python")
    expected = simulate(bench(threshold=-1, seed=5), engine="python", solver="ode4",
                        step=5e-4, stop_time=0.01)
    assert data["metrics"]["decay.y"]["final"] == expected["decay.y"][-1]
    assert data["metrics"]["noise.y[0]"]["max"] == expected["noise.y"][:, 0].max()
    # seed 5 is not seed 1: the noise differs
    assert expected["noise.y"][0, 0] != noise_samples(1, 1)[0, 0]


def strict_json(text: str):
    """json.loads refusing NaN and Infinity, as standard JSON (RFC 8259) does."""
    def refuse(constant):
        raise ValueError(f"not JSON: {constant}")
    return json.loads(text, parse_constant=refuse)


def test_a_failed_run_still_gives_standard_json(bench, files, tmp_path):
    status, out, err = run_cli("simulate", files["bench"], "--json", "--stop-time", "0.5",
                               "--set", "blow0=10", "--set", "threshold=-1")
    assert (status, err) == (0, "")
    data = strict_json(out)
    assert data["stop_reason"] == "nonfinite" and "'blow'" in data["message"]
    result = simulate(bench(blow0=10, threshold=-1), stop_time=0.5, engine="compiled")
    assert not np.isfinite(result["blow.y"][-1])
    saved = strict_json(result.to_json(tmp_path / "run.json").read_text())
    assert saved["signals"]["blow.y"][-1] is None                  # NaN -> null
    assert saved["signals"]["blow.y"][:-1] == result["blow.y"][:-1].tolist()


def test_cli_out_writes_tables_and_figures(files, tmp_path):
    out = tmp_path / "out"
    status, text, err = run_cli("simulate", files["decay"], "--out", out,
                                "--stop-time", "0.1")
    assert (status, err) == (0, "")
    names = sorted(p.name for p in out.iterdir())
    assert names == ["decay.csv", "decay.json", "decay.npz", "decay_y.png"]
    assert (out / "decay_y.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with np.load(out / "decay.npz") as data:
        # ode5 at h = 1e-3 on y' = -y: ~1e-15
        assert np.max(np.abs(data["decay.y"] - np.exp(-data["time"]))) <= 1e-12
    assert json.loads((out / "decay.json").read_text())["n_times"] == 101
    assert "wrote" in text


@pytest.mark.parametrize("option, value", [
    ("--step", "-1"), ("--step", "0"), ("--step", "abc"), ("--solver", "ode9"),
    ("--seed", "-3"), ("--stop-time", "0"), ("--stop-time", "nan"), ("--step", "1e-300"),
])
def test_cli_bad_values_exit_2_with_one_line(files, option, value):
    status, out, err = run_cli("simulate", files["bench"], option, value)
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("beltsync: ")
    assert "Traceback" not in err


def test_cli_bad_sample_time_and_output_folder_exit_2(files, tmp_path):
    status, _, err = run_cli("simulate", files["bench"], "--set", "Ts=2.5e-3")
    assert status == 2 and err.count("\n") == 1 and "blocks.noise.sample_time: Ts = " in err
    blocker = tmp_path / "file"
    blocker.write_text("")
    status, _, err = run_cli("simulate", files["decay"], "--stop-time", "0.01",
                             "--out", blocker / "sub")
    assert status == 2 and err.count("\n") == 1 and "Traceback" not in err
