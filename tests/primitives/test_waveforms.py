"""The waveform and Gaussian sources against independent definitions (scipy.signal's
waveforms, hand-computed tables, the normal distribution), and in one diagram on every
engine (one compile for all of them)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal, stats

from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block
from beltsync.primitives.random_sources import standard_normal

from block_runs import assert_engines_agree, load_text, run_engines

NO = np.zeros(0)


def out(block, t):
    return block.output(t, block.initial_state(), np.zeros(block.n_inputs))


def test_sine_wave_time_and_sample_based():
    block = make_block("sine_wave", amplitude=2.0, bias=0.5, frequency=3.0, phase=0.2)
    for t in (0.0, 0.37, 2.5):
        assert out(block, t)[0] == pytest.approx(2.0 * math.sin(3.0 * t + 0.2) + 0.5,
                                                 abs=1e-15)
    held = make_block("sine_wave", frequency=3.0, sample_time=0.1)
    # 0.37 s lies after the hit at 0.3 s: the value of 0.3 s is held
    assert out(held, 0.37)[0] == pytest.approx(math.sin(0.9), abs=1e-15)


def test_pulse_generator_table():
    block = make_block("pulse_generator", amplitude=3.0, period=0.5, pulse_width=40.0,
                       phase_delay=0.1)
    # on for [0.1, 0.3), [0.6, 0.8), ... (40 % of 0.5 s from each start)
    table = {0.0: 0.0, 0.1: 3.0, 0.25: 3.0, 0.35: 0.0, 0.6: 3.0, 0.79: 3.0, 0.85: 0.0}
    for t, expected in table.items():
        assert out(block, t)[0] == expected, t


@pytest.mark.parametrize("waveform, truth", [
    ("square", lambda theta: signal.square(theta)),
    ("sawtooth", lambda theta: signal.sawtooth(theta)),
    ("sine", np.sin),
])
def test_signal_generator_matches_scipy(waveform, truth):
    block = make_block("signal_generator", waveform=waveform, amplitude=1.5, frequency=5.0)
    t = np.linspace(0.013, 3.0, 97)        # no sample lands on a jump of the waves
    got = np.array([out(block, s)[0] for s in t])
    np.testing.assert_allclose(got, 1.5 * truth(5.0 * t), rtol=0, atol=1e-12)


def test_chirp_matches_scipy():
    block = make_block("chirp", amplitude=2.0, initial_frequency=0.5, target_time=2.0,
                       target_frequency=3.0)
    t = np.linspace(0.0, 4.0, 201)       # also past target_time: the sweep goes on
    got = np.array([out(block, s)[0] for s in t])
    # scipy's linear chirp is cos(2 pi (f0 t + (f1 - f0) t^2 / (2 t1)) + phi);
    # phi = -90 degrees makes it the sine; 1e-11: the phase reaches 2 pi * 20 rad,
    # whose round-off (about 1e-14 rad) the two evaluate in different orders
    np.testing.assert_allclose(got, 2.0 * signal.chirp(t, 0.5, 2.0, 3.0, phi=-90.0),
                               rtol=0, atol=1e-11)


def test_repeating_sequence_table():
    block = make_block("repeating_sequence", timepts=[0.0, 0.2, 0.2, 0.35],
                       values=[0.0, 1.0, -1.0, 0.0])
    # hand-computed: rising 0 -> 1 over 0.2 s, jump to -1, rising to 0 at 0.35 s
    table = {0.0: 0.0, 0.1: 0.5, 0.2: -1.0, 0.25: -2.0 / 3.0, 0.35: 0.0, 0.45: 0.5,
             0.75: 0.25}
    for t, expected in table.items():
        assert out(block, t)[0] == pytest.approx(expected, abs=1e-12), t


def test_repeating_sequence_of_rows():
    block = make_block("repeating_sequence", timepts=[0.0, 1.0], values=[[0.0, 2.0],
                                                                          [1.0, 0.0]])
    assert out(block, 1.25).tolist() == pytest.approx([0.25, 1.5])


def test_digital_clock():
    block = make_block("digital_clock", sample_time=0.25)
    assert [out(block, t)[0] for t in (0.0, 0.3, 0.75, 1.1)] == [0.0, 0.25, 0.75, 1.0]


@pytest.mark.parametrize("type_name, params, mean, variance", [
    ("random_number", {"mean": 1.5, "variance": 4.0, "seed": 11, "sample_time": 0.1},
     1.5, 4.0),
    # variance = power / sample time (Simulink's definition): 0.02 / 0.04 = 0.5
    ("band_limited_white_noise", {"noise_power": 0.02, "sample_time": 0.04, "seed": 5},
     0.0, 0.5),
])
def test_gaussian_sources_have_their_distribution(type_name, params, mean, variance):
    block = make_block(type_name, **params)
    ts = params["sample_time"]
    x = block.initial_state()
    samples = np.array([block.hold(k * ts, x, NO)[0] for k in range(20000)])
    # Kolmogorov-Smirnov against the normal distribution; a fixed seed makes this
    # deterministic, and p > 0.01 is what a correct generator gives for 99 % of seeds
    scale = math.sqrt(variance)
    assert stats.kstest((samples - mean) / scale, "norm").pvalue > 0.01
    # the mean within 4 standard errors (sd / sqrt(20000))
    assert abs(samples.mean() - mean) < 4 * scale / math.sqrt(samples.size)
    # successive samples uncorrelated: |r| < 4 / sqrt(n)
    r = np.corrcoef(samples[:-1], samples[1:])[0, 1]
    assert abs(r) < 4 / math.sqrt(samples.size)


def test_gaussian_elements_and_seeds_are_distinct_streams():
    two = make_block("random_number", size=2, seed=3, sample_time=0.1)
    other = make_block("random_number", size=2, seed=4, sample_time=0.1)
    a, b = two.hold(0.5, np.zeros(2), NO), other.hold(0.5, np.zeros(2), NO)
    assert a[0] != a[1] and a[0] != b[0]
    assert a[0] == standard_normal(3, 0, 5) and a[1] == standard_normal(3, 1, 5)


@pytest.mark.parametrize("type_name, params, message", [
    ("pulse_generator", {"pulse_width": 100.0}, "must be below 100"),
    ("signal_generator", {"waveform": "random"}, "'sample_time' must be positive"),
    ("repeating_sequence", {"timepts": [0.0, 0.5, 0.3], "values": [0.0, 1.0, 2.0]},
     "must start at 0, not decrease"),
    ("repeating_sequence", {"timepts": [0.0, 1.0], "values": [0.0, 1.0, 2.0]},
     "has 3 rows; expected one per time point"),
    ("random_number", {"sample_time": 0.1, "seed": -1}, "must be in"),
    ("random_number", {"sample_time": 0.1, "variance": -1.0}, "must be non-negative"),
])
def test_bad_parameters_are_refused(type_name, params, message):
    with pytest.raises(ParameterError, match=message):
        make_block(type_name, **params)


SOURCES = """
diagram: sources
blocks:
  sine: {type: sine_wave, amplitude: 2.0, bias: 0.5, frequency: 3.0, phase: 0.2}
  sampled: {type: sine_wave, frequency: 3.0, sample_time: 0.1}
  pulse: {type: pulse_generator, amplitude: 3.0, period: 0.3, pulse_width: 40.0,
          phase_delay: 0.105}
  square: {type: signal_generator, waveform: square, amplitude: 1.5, frequency: 5.0}
  saw: {type: signal_generator, waveform: sawtooth, frequency: 7.0}
  uniform: {type: signal_generator, waveform: random, sample_time: 0.05, seed: 4}
  chirp: {type: chirp, initial_frequency: 0.5, target_time: 1.0, target_frequency: 3.0}
  sequence: {type: repeating_sequence, timepts: [0.0, 0.2, 0.2, 0.35],
             values: [0.0, 1.0, -1.0, 0.0]}
  clock: {type: digital_clock, sample_time: 0.07}
  gauss: {type: random_number, mean: 1.0, variance: 4.0, seed: 11, sample_time: 0.05,
          size: 2}
  white: {type: band_limited_white_noise, noise_power: 0.02, sample_time: 0.04, seed: 5}
solver: {method: ode4, step: 0.01, stop_time: 1.0}
log: [sine.y, sampled.y, pulse.y, square.y, saw.y, uniform.y, chirp.y, sequence.y,
      clock.y, gauss.y, white.y]
"""


@pytest.fixture(scope="module")
def source_runs(tmp_path_factory):
    return run_engines(load_text(tmp_path_factory.mktemp("sources"), SOURCES))


def test_sources_agree_on_every_engine(source_runs):
    # the same formulas in the same order: equal to round-off (and the noise the same
    # numbers: a different sample would differ by order 1)
    assert_engines_agree(source_runs, atol=1e-12)


def test_sources_in_a_diagram_are_their_definitions(source_runs):
    r = source_runs["compiled"]
    t = r.time
    np.testing.assert_allclose(r["sine.y"], 2.0 * np.sin(3.0 * t + 0.2) + 0.5, atol=1e-14)
    hits = np.floor(t / 0.1 + 1e-9) * 0.1
    np.testing.assert_allclose(r["sampled.y"], np.sin(3.0 * hits), atol=1e-14)
    phase = np.mod(t - 0.105, 0.3)
    on = (t >= 0.105) & (phase < 0.12)
    np.testing.assert_array_equal(r["pulse.y"], np.where(on, 3.0, 0.0))
    away = np.abs(np.mod(5.0 * t / np.pi + 1e-6, 1.0)) > 1e-5   # off the square's jumps
    np.testing.assert_allclose(r["square.y"][away], 1.5 * signal.square(5.0 * t[away]),
                               atol=0)
    np.testing.assert_allclose(r["chirp.y"], signal.chirp(t, 0.5, 1.0, 3.0, phi=-90.0),
                               atol=1e-12)
    np.testing.assert_allclose(r["clock.y"], np.floor(t / 0.07 + 1e-9) * 0.07, atol=1e-15)
    k = np.floor(t / 0.05 + 1e-9).astype(int)
    gauss = np.array([[1.0 + 2.0 * standard_normal(11, i, j) for i in (0, 1)] for j in k])
    # compiled: numba's log, sqrt and cos against the C library's, within a few ulps
    np.testing.assert_allclose(r["gauss.y"], gauss, rtol=0, atol=1e-13)


@pytest.mark.parametrize("block, expected", [
    ("{type: repeating_sequence, timepts: [0.0, 1.0], values: [0.0, 1.0, 2.0]}",
     "blocks.seq.values: block 'seq' (repeating_sequence): parameter 'values' has 3 rows"),
    ("{type: repeating_sequence, timepts: [0.0, 1.0], values: [[[1.0]]]}",
     "expected a list of numbers or a list of rows, got shape (1, 1, 1)"),
    ("{type: selector, indices: [0, 5], input_size: 3}",
     "index 5 is outside 0 .. 2"),
], ids=["sequence rows", "sequence shape", "selector index"])
def test_a_table_of_the_wrong_shape_is_one_line_exit_2(tmp_path, block, expected):
    from cli_run import run_cli
    path = tmp_path / "bad.yaml"
    source = "" if "selector" not in block else \
        "  src: {type: constant, value: [1.0, 2.0, 3.0]}\n"
    wire = "wires:\n  - src.y -> seq.u\n" if source else ""
    path.write_text(f"diagram: bad\nblocks:\n{source}  seq: {block}\n{wire}"
                    "solver: {method: ode4, step: 0.01, stop_time: 0.1}\nlog: [seq.y]\n")
    status, out, err = run_cli("simulate", path, "--out", tmp_path / "out")
    assert status == 2 and out == "" and err.count("\n") == 1
    assert expected in err and str(path) in err
    assert not (tmp_path / "out").exists()           # nothing written
