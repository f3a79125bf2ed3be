"""Zero crossings on the variable-step solvers, against analytic answers: the bouncing
ball (bounce times, the Zeno limit), a relay's oscillation in a first-order loop, a hit
crossing's time, a saturation's corner; ``zero_crossing: off``; the settings' errors."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.errors import DiagramError
from beltsync.resources import data_folder
from beltsync.sim.crossings import ZENO_SPACING, tolerance
from beltsync.sim.run import simulate
from tests.primitives.block_runs import load_text

BALL = data_folder("diagrams") / "examples" / "bouncing_ball.yaml"
G, E, H0 = 9.81, 0.8, 10.0      # the example's parameters


def bounce_times(count: int) -> np.ndarray:
    """t1 = sqrt(2 h0 / g); the k-th flight after it 2 e^k sqrt(2 g h0) / g."""
    t1 = math.sqrt(2 * H0 / G)
    v1 = math.sqrt(2 * G * H0)
    flights = [2 * E ** k * v1 / G for k in range(1, count)]
    return t1 + np.concatenate([[0.0], np.cumsum(flights)])


@pytest.fixture(scope="module")
def ball():
    return load_model(BALL)


@pytest.mark.parametrize("method", ["RK45", "DOP853"])
def test_bouncing_ball_bounce_times_and_zeno_end(ball, method):
    result = simulate(ball, engine="python", solver=method)
    assert result.event_blocks[:10] == ["height"] * 10
    # the criterion: the first 10 bounces to 1e-6 s (free flight is a
    # parabola, integrated to round-off with rtol 1e-10; each bounce is located to
    # tolerance() ~ 1e-12 s, so the errors add up to ~1e-11)
    np.testing.assert_allclose(result.event_times[:10], bounce_times(10), rtol=0,
                               atol=1e-6)
    # the bounces accumulate at t1 (1 + 2 e / (1 - e)); the run ends there, as
    # chattering, when they come closer than ZENO_SPACING (the flights left then
    # last less than ZENO_SPACING e / (1 - e) in all: far below 1e-6 s)
    t_inf = math.sqrt(2 * H0 / G) * (1 + 2 * E / (1 - E))
    assert result.stop_reason == "chattering"
    assert result.stop_time == pytest.approx(t_inf, abs=1e-6)
    assert "block 'height'" in result.message and "t = 12.8505" in result.message
    assert result.events == len(result.event_times) > 100
    assert np.all(result["height"] >= 0.0)                    # never below the floor


def test_bouncing_ball_ends_with_status_3_and_one_line():
    done = subprocess.run([sys.executable, "-m", "beltsync.cli", "simulate", str(BALL),
                           "--engine", "python"],
                          capture_output=True, text=True, timeout=300,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 3, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "chattering" in lines[0] and "'height'" in lines[0]
    assert "Traceback" not in done.stderr
    assert "zero crossings located, the first at t = 1.42784312" in done.stdout


def test_zero_crossing_off_locates_nothing(tmp_path):
    text = BALL.read_text().replace("rtol: 1e-10, atol: 1e-12}",
                                    "rtol: 1e-10, atol: 1e-12, zero_crossing: off}")
    path = tmp_path / "ball.yaml"
    path.write_text(text)
    result = simulate(load_model(path), engine="python", stop_time=2.0)
    assert result.events == 0 and result.stop_reason == "stop_time"
    # without location the integrators act at the major steps of the grid (every
    # 0.01 s, as they are refreshed at every major step): the ball passes the floor at
    # t1 = 1.4278 s; the major step at 1.43 s holds it on the floor and (the hits in
    # data order) resets the velocity to -e times its value there, -g 1.43 m/s
    velocity = result["velocity"]
    assert velocity[142] < 0
    # v = -g t is integrated exactly but for round-off
    assert velocity[143] == pytest.approx(E * G * 1.43, rel=1e-12)
    assert result["height"][143] == 0.0


RELAY = """
diagram: relay_loop
parameters: {tau: 0.5, d: 2.0, a: 0.5}
blocks:
  # y' = (r - y) / tau with r = +-d from a relay on -y with hysteresis +-a
  relay: {type: relay, on_point: a, off_point: -a, on_value: d, off_value: -d,
          initially_on: true, sample_time: 0.01}
  negate: {type: gain, K: -1}
  plant: {type: transfer_function, num: [1], den: [tau, 1]}
wires: [plant.y -> negate.u, negate.y -> relay.u, relay.y -> plant.u]
solver: {method: RK45, step: 0.01, stop_time: 3, rtol: 1e-10, atol: 1e-12}
log: {y: plant.y}
"""


def test_relay_oscillation_period(tmp_path):
    result = simulate(load_text(tmp_path, RELAY), engine="python")
    tau, d, a = 0.5, 2.0, 0.5
    # from y(0) = 0 towards +d: y = a at tau ln(d / (d - a)); then each half period,
    # between -a and +a towards -+d, lasts tau ln((d + a) / (d - a))
    first = tau * math.log(d / (d - a))
    half = tau * math.log((d + a) / (d - a))
    times = result.event_times
    assert set(result.event_blocks) == {"relay"}
    want = first + half * np.arange(times.size)
    # rtol 1e-10 on an exponential: each switch to ~1e-9 s; the errors add
    np.testing.assert_allclose(times, want, rtol=0, atol=1e-8)
    assert times.size == int((3 - first) / half) + 1
    assert np.max(np.abs(result["y"])) <= a + 1e-9        # switches at +-a exactly


HIT = """
diagram: hit
blocks:
  clock: {type: clock}
  area: {type: integrator}                     # t^2 / 2
  hit: {type: hit_crossing, offset: 0.3, direction: rising}
wires: [clock.y -> area.u, area.y -> hit.u]
solver: {method: LSODA, step: 0.1, stop_time: 1.5, rtol: 1e-10, atol: 1e-12}
log: {hit: hit.y, area: area.y}
"""


@pytest.mark.parametrize("engine", ["python", "reference"])
def test_hit_crossing_time(tmp_path, engine):
    result = simulate(load_text(tmp_path, HIT), engine=engine)
    assert result.event_blocks == ["hit"]
    # t^2 / 2 = 0.3 at sqrt(0.6); LSODA with rtol 1e-10 on a polynomial: ~1e-10 s
    assert result.event_times[0] == pytest.approx(math.sqrt(0.6), abs=1e-8)
    assert np.all(result["hit"] == 0.0)     # 1 only until the next major step


def test_hit_crossing_fixed_step_flags_the_step_after(tmp_path):
    text = HIT.replace("method: LSODA", "method: ode4")
    for engine in ("python", "compiled"):
        result = simulate(load_text(tmp_path, text), engine=engine)
        # fixed step: no location; the major step at 0.8 s (the first step start past
        # sqrt(0.6) = 0.7746) sees the crossing, and the flag is 1 for that step
        assert result.events == 0
        np.testing.assert_array_equal(np.flatnonzero(result["hit"]), [8])


SATURATED = """
diagram: corner
blocks:
  clock: {type: clock}
  limit: {type: saturation, lower: -1, upper: 0.5}
  area: {type: integrator}
wires: [clock.y -> limit.u, limit.y -> area.u]
solver: {method: RK45, step: 0.1, stop_time: 2, rtol: 1e-8, atol: 1e-12}
log: {area: area.y}
"""


def test_saturation_corner_located_and_mode_held(tmp_path):
    result = simulate(load_text(tmp_path, SATURATED), engine="python")
    assert result.event_blocks == ["limit"]
    assert result.event_times[0] == pytest.approx(0.5, abs=2 * tolerance(0.5))
    # x = t^2 / 2 up to 0.5, then 0.125 + 0.5 (t - 0.5): polynomials RK45 integrates
    # to round-off between the located corner and the ends
    t = result.time
    want = np.where(t <= 0.5, t ** 2 / 2, 0.125 + 0.5 * (t - 0.5))
    np.testing.assert_allclose(result["area"], want, rtol=0, atol=1e-11)


def test_events_in_the_summary_and_json(tmp_path):
    result = simulate(load_text(tmp_path, SATURATED), engine="python")
    assert result.summary()["events"] == 1
    data = json.loads(result.to_json(tmp_path / "r.json").read_text())
    assert data["events"] == 1 and data["event_blocks"] == ["limit"]


def test_zeno_spacing_is_tighter_than_the_bounce_criterion():
    assert ZENO_SPACING < 1e-6


@pytest.mark.parametrize("value, message", [
    ("maybe", "expected on or off, got 'maybe'"),
    ("1.5", "expected on or off, got 1.5"),
])
def test_bad_zero_crossing_is_one_line(tmp_path, value, message):
    text = SATURATED.replace("atol: 1e-12}", f"atol: 1e-12, zero_crossing: {value}}}")
    with pytest.raises(DiagramError) as error:
        load_text(tmp_path, text)
    assert str(error.value).endswith(f"d.yaml:7: solver.zero_crossing: {message}")


BAD_HEAD = """diagram: bad
blocks:
  one: {type: constant, value: 1}
"""


@pytest.mark.parametrize("text, where", [
    (BAD_HEAD + "  acc: {type: integrator, reset: sideways}\nwires: [one.y -> acc.u]\n",
     ":4: blocks.acc.reset: "),
    (BAD_HEAD + "  hit: {type: hit_crossing, direction: up}\nwires: [one.y -> hit.u]\n",
     ":4: blocks.hit.direction: "),
    (BAD_HEAD + "  hit: {type: hit_crossing}\nwires: [one.y -> hit.u]\n"
     "solver: {method: RK45, zero_crossing: sometimes}\n",
     ":6: solver.zero_crossing: expected on or off"),
])
def test_check_refuses_bad_names_in_one_line(tmp_path, text, where):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    done = subprocess.run([sys.executable, "-m", "beltsync.cli", "check", str(path)],
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and f"{path}{where}" in lines[0], lines
    assert "Traceback" not in done.stderr and done.stdout == ""


def _crossing_types():
    from beltsync.primitives.base import block_types
    return [kind for kind in block_types().values() if kind.mode_output is not None]


@pytest.mark.parametrize("kind", _crossing_types(), ids=lambda kind: kind.type_name)
def test_mode_output_is_the_output_in_its_mode(kind):
    # the mode-held output with the signs of the crossings at (t, x, u) itself must be
    # the block's output there (the mode is then the one the input is in): random
    # inputs, seeded, past the sample hit that refreshes any held state
    from beltsync.primitives.base import call_into, make_block
    params = {"sample_time": 0.1} if "sample_time" in {p.name for p in kind.params} else {}
    block = make_block(kind, **params)
    rng = np.random.default_rng(7)
    for _ in range(50):
        u = rng.uniform(-2, 2, block.n_inputs)
        t = float(rng.uniform(0, 2))
        x = block.initial_state()
        if block.n_held:
            x[block.n_continuous:] = block.hold(t, x, u)
        signs = np.sign(block.crossings(t, x, u))
        moded = call_into(lambda t_, x_, u_, p_, y_: kind.mode_output(t_, x_, u_, p_,
                                                                      signs, y_),
                          block.params, t, x, u, block.n_outputs)
        np.testing.assert_array_equal(moded, block.output(t, x, u))


def test_min_max_of_three_inputs_in_its_mode():
    from beltsync.primitives.base import call_into, make_block
    block = make_block("min_max", function="max", inputs=3, size=2)
    rng = np.random.default_rng(3)
    for _ in range(50):
        u = rng.uniform(-1, 1, 6)
        signs = np.sign(block.crossings(0.0, [], u))
        moded = call_into(lambda t, x, u_, p, y: block.type.mode_output(t, x, u_, p,
                                                                        signs, y),
                          block.params, 0.0, np.zeros(0), u, 2)
        # max over u1, u2, u3 element by element (numpy, independently)
        np.testing.assert_array_equal(moded, u.reshape(3, 2).max(axis=0))
