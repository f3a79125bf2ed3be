"""Tests of the source blocks: constant, step, ramp, clock, uniform_noise, zero_order_hold."""

from __future__ import annotations

import types

import numpy as np
import pytest
from scipy import stats

from beltsync.errors import ParameterError
from beltsync.primitives import make_block, sources
from beltsync.primitives.base import sample_index

NO_INPUT = np.zeros(0)
NO_STATE = np.zeros(0)


def output(block, t):
    """The block's output at time `t` for its initial state and no input."""
    return block.output(t, block.initial_state(), np.zeros(block.n_inputs))


# -- deterministic sources: exact values ------------------------------------------------
def test_constant_scalar_and_vector():
    assert output(make_block("constant", params={"value": 2.5}), 7.0).tolist() == [2.5]
    block = make_block("constant", params={"value": [1.0, -2.0, 3.0]})
    assert block.n_outputs == 3 and block.n_inputs == 0
    assert output(block, 0.0).tolist() == [1.0, -2.0, 3.0]


def test_step_switches_at_step_time_inclusive():
    block = make_block("step", params={"step_time": 0.5, "initial": [1.0, 2.0],
                                       "final": -3.0})
    assert block.n_outputs == 2
    assert output(block, 0.0).tolist() == [1.0, 2.0]
    assert output(block, np.nextafter(0.5, 0.0)).tolist() == [1.0, 2.0]
    # Simulink's semantics: the final value from t = step_time on.
    assert output(block, 0.5).tolist() == [-3.0, -3.0]
    assert output(block, 10.0).tolist() == [-3.0, -3.0]


def test_step_size_broadcasts_scalars():
    block = make_block("step", params={"size": 3})
    assert output(block, 2.0).tolist() == [1.0, 1.0, 1.0]


def test_ramp_values():
    block = make_block("ramp", params={"slope": [2.0, -1.0], "start_time": 1.0,
                                       "initial": 0.5})
    assert output(block, 0.0).tolist() == [0.5, 0.5]
    assert output(block, 1.0).tolist() == [0.5, 0.5]
    # 0.5 + 2 * 2.25 and 0.5 - 2.25: all terms exact in binary floating point.
    assert output(block, 3.25).tolist() == [5.0, -1.75]


def test_clock_is_time():
    block = make_block("clock")
    for t in (0.0, 0.1, 12.375):
        assert output(block, t).tolist() == [t]


def test_noise_python_control_match():
    block = make_block("uniform_noise", params={"sample_time": 0.1, "size": 2, "seed": 4})
    system = block.system()
    x = block.hold(0.35, np.zeros(2), NO_INPUT)     # hold reads no state
    assert np.array_equal(system.output(0.35, x, NO_INPUT), block.output(0.35, x, NO_INPUT))
    assert np.array_equal(system.dynamics(0.35, x, NO_INPUT), np.zeros(2))


@pytest.mark.parametrize("type_name", ["constant", "step", "ramp", "clock"])
def test_stateless_sources_python_control_match(type_name):
    block = make_block(type_name)
    system = block.system()
    for t in (0.0, 0.7, 1.5):
        assert np.array_equal(system.output(t, NO_STATE, NO_INPUT), output(block, t))


def test_mismatched_value_lengths_raise():
    with pytest.raises(ParameterError, match=r"block 'src'.*'initial'.*'final'|"
                                            r"block 'src'.*'final'.*'initial'"):
        make_block("step", "src", {"initial": [1.0, 2.0], "final": [1.0, 2.0, 3.0]})
    with pytest.raises(ParameterError, match=r"block 'src'.*'size' = 2.*'slope'"):
        make_block("ramp", "src", {"slope": [1.0, 2.0, 3.0], "size": 2})


def test_unknown_parameter_names_block_and_parameter():
    with pytest.raises(ParameterError, match=r"block 'src'.*unknown parameter 'stepTime'"
                                            r".*did you mean 'step_time'"):
        make_block("step", "src", {"stepTime": 1.0})


# -- the counter-based generator -------------------------------------------------------
def splitmix64_reference(state: int, count: int) -> list[int]:
    """Vigna's splitmix64.c on Python integers (independent of numpy's uint64)."""
    mask = (1 << 64) - 1
    out = []
    for _ in range(count):
        state = (state + 0x9E3779B97F4A7C15) & mask
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        out.append(z ^ (z >> 31))
    return out


def test_mix64_is_splitmix64():
    reference = splitmix64_reference(0, 4)
    # Published first output of splitmix64 seeded with 0 (Vigna, prng.di.unimi.it).
    assert reference[0] == 0xE220A8397B1DCDAF
    golden = 0x9E3779B97F4A7C15
    states = np.array([(golden * (j + 1)) % 2**64 for j in range(4)], dtype=np.uint64)
    assert [int(v) for v in sources.mix64(states)] == reference


def test_uniform_unit_compiles_with_numba():
    numba = pytest.importorskip("numba")
    namespace = dict(vars(sources), mix64=numba.njit(sources.mix64))
    compiled = numba.njit(types.FunctionType(sources.uniform_unit.__code__, namespace))
    # Same integer operations and one exact int->float conversion: bit-identical.
    assert np.array_equal(compiled(12345, 5, 678), sources.uniform_unit(12345, 5, 678))


def test_uniform_unit_into_compiled_implementation_is_bit_identical():
    """numba runs its own implementation of uniform_unit_into (uint64 scalars, no
    arrays); it must give exactly the numpy values, for extreme seeds and counters."""
    numba = pytest.importorskip("numba")
    from beltsync.sim.numba_support import register_helpers
    register_helpers(sources)

    @numba.njit
    def compiled(seed, k, out):
        sources.uniform_unit_into(seed, k, out)
    for seed in (0, 1, 12345, sources.SEED_LIMIT - 1):
        for k in (0, 1, 678, 10**12):
            out = np.zeros(6)
            compiled(seed, k, out)
            assert np.array_equal(out, sources.uniform_unit(seed, 6, k)), (seed, k)


# -- uniform noise ----------------------------------------------------------------------
N_SAMPLES = 20000


def noise_samples(block, count=N_SAMPLES):
    """Samples 0..count-1 of every element, shape (count, n), through ``hold``."""
    period = block.params.sample_time
    return np.array([block.hold(k * period, block.initial_state(), NO_INPUT)
                     for k in range(count)])


@pytest.fixture(scope="module")
def noise():
    block = make_block("uniform_noise", "noise", {"low": -10.0, "high": [10.0, 30.0],
                                                  "seed": 2024, "sample_time": 1e-3})
    return block, noise_samples(block)


def test_noise_values_inside_range(noise):
    block, samples = noise
    assert samples.shape == (N_SAMPLES, 2)
    assert np.all(samples >= -10.0)
    assert np.all(samples < [10.0, 30.0])


def test_noise_mean_and_variance(noise):
    _, samples = noise
    low, high = -10.0, np.array([10.0, 30.0])
    width = high - low
    n = N_SAMPLES
    # Standard errors for independent uniforms: mean sigma/sqrt(n) with
    # sigma^2 = w^2/12; sample variance sqrt((mu4 - sigma^4)/n) with mu4 = w^4/80.
    # 5 standard errors: a correct generator fails with probability ~6e-7.
    se_mean = np.sqrt(width**2 / 12 / n)
    se_variance = width**2 * np.sqrt((1 / 80 - 1 / 144) / n)
    assert np.all(np.abs(samples.mean(axis=0) - (low + high) / 2) < 5 * se_mean)
    assert np.all(np.abs(samples.var(axis=0) - width**2 / 12) < 5 * se_variance)


def test_noise_distribution_is_uniform(noise):
    _, samples = noise
    for column, (low, high) in zip(samples.T, [(-10.0, 10.0), (-10.0, 30.0)]):
        # Under uniformity the KS p-value is uniform on [0, 1]: p < 1e-4 has
        # probability 1e-4 for a correct generator.
        assert stats.kstest(column, stats.uniform(low, high - low).cdf).pvalue > 1e-4


def test_noise_elements_and_samples_uncorrelated(noise):
    _, samples = noise
    # Sample correlation of independent series ~ N(0, 1/n); 5/sqrt(n) is 5 sigma.
    bound = 5 / np.sqrt(N_SAMPLES)
    assert abs(np.corrcoef(samples[:, 0], samples[:, 1])[0, 1]) < bound
    for column in samples.T:
        assert abs(np.corrcoef(column[:-1], column[1:])[0, 1]) < bound


def test_noise_seeds_reproducible_and_distinct():
    params = {"size": 3, "sample_time": 0.01, "seed": 7}
    first = noise_samples(make_block("uniform_noise", "a", params), 50)
    again = noise_samples(make_block("uniform_noise", "b", params), 50)
    other = noise_samples(make_block("uniform_noise", "c", dict(params, seed=8)), 50)
    assert np.array_equal(first, again)
    # Continuous values: a coincidence has probability ~2**-53 per pair.
    assert np.all(first != other)
    assert np.all(first[:, 0] != first[:, 1])
    # Independent streams: seed 8's values are no shifted copy of seed 7's.
    assert not np.isin(other, first).any()


def test_noise_hold_depends_only_on_sample_index():
    block = make_block("uniform_noise", params={"sample_time": 0.1, "seed": 3})
    x = block.initial_state()
    assert np.array_equal(x, block.hold(0.0, x, NO_INPUT))
    for k in (1, 2, 7, 30):
        at_hit = block.hold(k * 0.1, x, NO_INPUT)
        assert np.array_equal(block.hold(k * 0.1 + 0.05, x, NO_INPUT), at_hit)
        assert np.array_equal(block.hold(k * 0.1 + 0.0999, x, NO_INPUT), at_hit)
    # 0.1 summed 7 times is 0.7000000000000001 and 0.7 / 0.1 = 6.999999999999999:
    # both are hit 7 (base.sample_index allows 1e-9 of a period).
    summed = sum([0.1] * 7)
    assert np.array_equal(block.hold(summed, x, NO_INPUT), block.hold(0.7, x, NO_INPUT))
    assert not np.array_equal(block.hold(0.7, x, NO_INPUT), block.hold(0.6, x, NO_INPUT))


def test_noise_changes_only_at_sample_hits():
    period, dt = 1e-3, 1e-4
    block = make_block("uniform_noise", params={"sample_time": period, "size": 2})
    x = block.initial_state()
    last_hit, outputs, hits = 0, [], []
    for step in range(600):                   # 60 periods, 10 solver steps each
        t = step * dt
        k = sample_index(t, period)
        if k != last_hit:                     # what a simulator does at a hit
            x = block.hold(t, x, NO_INPUT)
            last_hit = k
        outputs.append(block.output(t, x, NO_INPUT))
        hits.append(k)
    outputs, hits = np.array(outputs), np.array(hits)
    changed = np.any(np.diff(outputs, axis=0) != 0, axis=1)
    assert np.array_equal(changed, np.diff(hits) != 0)
    assert np.count_nonzero(changed) == 59


@pytest.mark.parametrize("params, name", [
    ({"sample_time": 0.0}, "sample_time"),
    ({"sample_time": -0.1}, "sample_time"),
    ({"sample_time": 0.1, "seed": -1}, "seed"),
    ({"sample_time": 0.1, "seed": 1.5}, "seed"),
    ({"sample_time": 0.1, "low": 2.0, "high": 1.0}, "low"),
    ({}, "sample_time"),
])
def test_noise_bad_parameters(params, name):
    with pytest.raises(ParameterError, match=rf"block 'noise'.*parameter '{name}'"):
        make_block("uniform_noise", "noise", params)


# -- zero-order hold -------------------------------------------------------------------
def test_zero_order_hold_samples_and_holds():
    period, dt = 0.05, 0.01
    block = make_block("zero_order_hold", params={"sample_time": period,
                                                  "initial": [4.0, 5.0]})
    # feedthrough at a hit (Simulink's Zero-Order Hold): blocks downstream sampled at
    # the same instant see the new sample (sim.semantics, rule 1)
    assert block.feedthrough_pairs() == [("y", "u")]
    x = block.initial_state()
    assert block.output(0.0, x, [0.0, 0.0]).tolist() == [4.0, 5.0]
    x, last_hit = block.hold(0.0, x, [np.sin(0.0), np.cos(0.0)]), 0
    for step in range(1, 100):
        t = step * dt
        k = sample_index(t, period)
        if k != last_hit:
            x, last_hit = block.hold(t, x, [np.sin(t), np.cos(t)]), k
        held_time = k * period
        # The held value was computed at t = step*dt, which equals k*period up to
        # round-off ~1e-16 s; sin and cos have slope <= 1, so 1e-14 is ample.
        assert np.allclose(block.output(t, x, [9.0, 9.0]),
                           [np.sin(held_time), np.cos(held_time)], rtol=0, atol=1e-14)


def test_zero_order_hold_bad_sample_time():
    with pytest.raises(ParameterError, match=r"block 'zoh'.*'sample_time'.*positive number"):
        make_block("zero_order_hold", "zoh", {"sample_time": 0})
