"""Tests of dead zone, quantizer, rate limiter, backlash and relay: hand values, and
responses in diagrams against their analytic forms, on every engine."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beltsync.errors import ParameterError
from beltsync.primitives import make_block

from block_runs import assert_engines_agree, load_text, run_engines


def out(block, u, x=None, t=0.0):
    x = block.initial_state() if x is None else x
    return block.output(t, x, np.atleast_1d(np.asarray(u, float))).tolist()


def test_dead_zone_by_hand():
    block = make_block("dead_zone", start=-1.0, end=2.0, size=5)
    assert out(block, [-3.0, -1.0, 0.5, 2.0, 2.5]) == [-2.0, 0.0, 0.0, 0.0, 0.5]
    with pytest.raises(ParameterError, match="'start'"):
        make_block("dead_zone", start=1.0, end=0.0)


def test_quantizer_rounds_halves_away_from_zero():
    block = make_block("quantizer", interval=0.5, size=6)
    # 0.25 / 0.5 = 0.5 exactly: away from zero (numpy's round would give 0)
    assert out(block, [0.25, -0.25, 0.74, -0.76, 1.0, 0.0]) == [0.5, -0.5, 0.5, -1.0, 1.0, 0.0]


def test_memory_blocks_need_a_sample_time():
    for name in ("rate_limiter", "backlash", "relay"):
        with pytest.raises(ParameterError, match="sample_time"):
            make_block(name)
    with pytest.raises(ParameterError, match="'falling'"):
        make_block("rate_limiter", falling=1.0, sample_time=0.1)
    with pytest.raises(ParameterError, match="'off_point'"):
        make_block("relay", on_point=0.0, off_point=1.0, sample_time=0.1)


def test_relay_keeps_its_state_inside_the_band():
    block = make_block("relay", on_point=0.5, off_point=-0.5, on_value=3.0,
                       off_value=-3.0, sample_time=1.0)
    off, on = np.array([0.0]), np.array([1.0])
    assert out(block, 0.0, off) == [-3.0] and out(block, 0.0, on) == [3.0]
    assert out(block, 0.5, off) == [3.0] and out(block, -0.5, on) == [-3.0]
    assert block.hold(0.0, off, [0.7]).tolist() == [1.0]


STEP = 1e-3
DIAGRAM = f"""
diagram: nonlinear
parameters:
  h: {STEP}
blocks:
  up: {{type: step, step_time: 0.1, final: 1}}
  down: {{type: step, step_time: 1.0, final: -1}}
  target: {{type: sum, signs: "++"}}
  limiter: {{type: rate_limiter, rising: 2, falling: -4, sample_time: h}}
  clock: {{type: clock}}
  omega: {{type: gain, K: 2 * pi}}
  sine: {{type: math_function, function: sin}}
  amplitude: {{type: gain, K: 2}}
  play: {{type: backlash, width: 1, sample_time: h}}
  relay: {{type: relay, on_point: 0.5, off_point: -0.5, sample_time: h}}
  zone: {{type: dead_zone, start: -1, end: 1}}
  steps: {{type: quantizer, interval: 0.25}}
wires:
  - up.y -> target.u1
  - down.y -> target.u2
  - target.y -> limiter.u
  - clock.y -> omega.u
  - omega.y -> sine.u
  - sine.y -> amplitude.u
  - amplitude.y -> play.u
  - sine.y -> relay.u
  - amplitude.y -> zone.u
  - amplitude.y -> steps.u
solver: {{method: ode5, step: h, stop_time: 1.5}}
log: [limiter.y, amplitude.y, play.y, relay.y, zone.y, steps.y]
"""


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return run_engines(load_text(tmp_path_factory.mktemp("nonlinear"), DIAGRAM))


def test_engines_agree(runs):
    assert_engines_agree(runs)


def test_rate_limiter_ramps_at_its_rates(runs):
    result = runs["compiled"]
    t = result.time
    # the target steps to 1 at 0.1 s and back to 0 at 1 s. At the step where the
    # target jumps, the limit is relative to the previous step's output, one step h
    # earlier (Simulink's: y_n = y_(n-1) + rate h), so the ramps start from 0.1 - h
    # and 1 - h: rising 2/s reaches 1 at 0.6 - h, falling 4/s reaches 0 at 1.25 - h
    expected = np.where(t >= 0.1, np.clip(2.0 * (t - 0.1 + STEP), 0.0, 1.0), 0.0)
    expected = np.where(t >= 1.0, np.clip(1.0 - 4.0 * (t - 1.0 + STEP), 0.0, 1.0),
                        expected)
    # the limits accumulate h-steps: round-off of ~1000 additions of 2e-3
    np.testing.assert_allclose(result["limiter.y"], expected, rtol=0, atol=1e-12)


def test_backlash_follows_the_sine_with_play(runs):
    result = runs["compiled"]
    t, u, y = result.time, result["amplitude.y"], result["play.y"]
    # u = 2 sin(2 pi t), w = 1, y(0) = 0. First quarter: y = max(0, u - 1/2); then y
    # stays at 3/2 until u falls to 1 (sin = 1/2 falling, t = 5/12); then y = u + 1/2
    # down to -3/2 at t = 3/4, stays until u rises to -1 (sin = -1/2 rising, t = 11/12);
    # then y = u - 1/2 up to 3/2 at t = 5/4, stays until u falls to 1 at t = 17/12.
    phase = np.select(
        [t <= 0.25, t < 5 / 12, t <= 0.75, t < 11 / 12, t <= 1.25, t < 17 / 12],
        [np.maximum(0.0, u - 0.5), 1.5, u + 0.5, -1.5, u - 0.5, 1.5], u + 0.5)
    # the peaks t = 1/4, 3/4, 5/4 are grid points, so the held values are the exact
    # peaks up to the round-off of sin near pi/2 (a few ulps of 2)
    np.testing.assert_allclose(y, phase, rtol=0, atol=1e-14)


def test_relay_switches_at_the_first_step_past_its_points(runs):
    result = runs["compiled"]
    t = result.time
    # sin(2 pi t) >= 1/2 from t = 1/12, <= -1/2 from t = 7/12, on again from 13/12;
    # no switch point falls on the 1 ms grid
    on = ((t >= 1 / 12) & (t < 7 / 12)) | (t >= 13 / 12)
    np.testing.assert_array_equal(result["relay.y"], on.astype(float))


def test_dead_zone_and_quantizer_in_the_loop(runs):
    result = runs["compiled"]
    u = result["amplitude.y"]
    np.testing.assert_array_equal(result["zone.y"],
                                  np.where(u > 1, u - 1, np.where(u < -1, u + 1, 0.0)))
    grid = 0.25 * np.sign(u) * np.floor(np.abs(u) / 0.25 + 0.5)
    np.testing.assert_array_equal(result["steps.y"], grid)


def test_sine_source_is_the_clock_through_sin(runs):
    t = runs["compiled"].time
    # the same sin of the same t, scaled by 2 in another order: a few ulps of 2
    np.testing.assert_allclose(runs["compiled"]["amplitude.y"],
                               2 * np.sin(2 * math.pi * t), rtol=0, atol=1e-15 * 8)
