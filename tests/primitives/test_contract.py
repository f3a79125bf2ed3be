"""The block contract of beltsync.primitives.base, checked on every registered type.

Block functions write their results into the array they are given
(``output(t, x, u, p, y)``); a function that forgot an element would leave whatever
the array held before: NaN in the Python wrappers, a stale value on the compiled path.
So each type, uncompiled and compiled, is called on a NaN-filled array with finite
inputs and must leave no NaN, and both must give the same numbers.
"""

import numpy as np
import pytest

from beltsync.primitives.base import Primitive, block_types, make_block

# the parameters a type needs beyond its defaults (required ones, or a held state)
NEEDED = {
    "uniform_noise": {"sample_time": 0.1, "size": 3},
    "zero_order_hold": {"sample_time": 0.1, "size": 2},
    "derivative": {"time_constant": 0.05, "initial": [0.5, -1.0]},
    "state_space": {"A": [[-1.0, 2.0], [0.0, -3.0]], "B": [[1.0], [0.5]],
                    "C": [[1.0, 0.0], [2.0, 1.0], [0.0, 1.0]], "D": [[0.0], [1.0], [0.0]]},
    "transfer_function": {"num": [1.0, 2.0, 3.0], "den": [2.0, 3.0, 4.0]},
    "computed_torque_pi": {"gain_update_period": 0.01},
    "gain": {"K": [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]},
    "sum": {"signs": "+-+", "size": 2},
    "product": {"ops": "*/*", "size": 2},
    "pid": {"kp": [1.0, 2.0], "ki": 0.5, "kd": 0.1},
    "saturation": {"lower": [-1.0, 0.0, 0.2], "upper": 0.5},
    # discrete (t = 0.25 is a hit of each)
    "unit_delay": {"sample_time": 0.05, "size": 2},
    "backward_difference": {"sample_time": 0.05, "initial": [1.0, -2.0]},
    "discrete_transfer_function": {"num": [1.0, 0.5], "den": [2.0, -0.5, 0.1],
                                   "sample_time": 0.05},
    "discrete_state_space": {"A": [[0.5, 0.1], [0.0, 0.3]], "B": [[1.0], [0.5]],
                             "C": [[1.0, 0.0], [2.0, 1.0]], "D": [[0.0], [1.0]],
                             "sample_time": 0.25},
    "discrete_integrator": {"method": "trapezoidal", "sample_time": 0.125,
                            "size": 2},
    "discrete_pid": {"kp": [1.0, 2.0], "ki": 0.5, "kd": 0.1, "limit_output": True,
                     "lower": -0.1, "upper": 0.4, "anti_windup": "back_calculation",
                     "method": "trapezoidal", "sample_time": 0.1, "offset": 0.05},
    # nonlinear, functions, routing
    "rate_limiter": {"sample_time": 0.1, "rising": [0.5, 2.0]},
    "backlash": {"sample_time": 0.1, "width": [0.1, 0.3]},
    "relay": {"sample_time": 0.1, "on_point": 0.4, "off_point": 0.3, "size": 2},
    "math_function": {"function": "pow", "size": 2},
    "min_max": {"function": "max", "inputs": 3, "size": 2},
    "switch": {"elementwise": True, "size": 2, "threshold": 0.4},
    "mux": {"sizes": [2, 1, 3]},
    "demux": {"sizes": [1, 3]},
    # tables and data
    "lookup_1d": {"breakpoints": [0.0, 0.3, 1.0], "table": [1.0, -1.0, 2.0], "size": 2},
    "lookup_2d": {"row_breakpoints": [0.0, 0.5], "column_breakpoints": [0.0, 0.3, 1.0],
                  "table": [[1.0, 2.0, 3.0], [0.0, -1.0, 4.0]], "size": 2},
    "python_function": {"output": lambda t, x, u: np.array([u[0] + t, 2.0 * u[1] * x[0]]),
                        "update": lambda t, x, u: np.array([-x[0] + u[0]]),
                        "inputs": 2, "outputs": 2, "states": 1},
    # round 2 (t = 0.25 is a hit of each sampled one)
    "random_number": {"mean": [1.0, -1.0], "variance": 0.5, "seed": 3, "sample_time": 0.05},
    "band_limited_white_noise": {"noise_power": [0.1, 0.2], "sample_time": 0.05, "seed": 9},
    "signal_generator": {"waveform": "random", "sample_time": 0.05, "amplitude": [1.0, 2.0]},
    "sine_wave": {"amplitude": [1.0, 2.0], "phase": 0.3, "sample_time": 0.1},
    "repeating_sequence": {"timepts": [0.0, 0.1, 0.1, 0.3], "values": [[0.0, 1.0], [1.0, 0.0],
                                                                      [2.0, 2.0], [0.0, 1.0]]},
    "zero_pole": {"zeros": [-2.0], "poles": [[-1.0, 2.0], [-3.0, 0.0]], "gain": 2.0},
    "discrete_zero_pole": {"zeros": [0.5], "poles": [[0.3, 0.4]], "sample_time": 0.05},
    "discrete_filter": {"num": [0.5, 0.3], "den": [1.0, -0.4, 0.1], "size": 2,
                        "sample_time": 0.05},
    "first_order_hold": {"size": 2, "sample_time": 0.1},
    "selector": {"indices": [2, 0, 2], "input_size": 3},
    "logical_operator": {"operator": "xor", "inputs": 3, "size": 2},
    "polynomial": {"coefficients": [1.0, -2.0, 0.5], "size": 2},
    "limited_integrator": {"lower": -0.1, "upper": 0.2, "size": 2},
    "transport_delay": {"delay": 0.1, "size": 2, "sample_time": 0.05},
    "variable_transport_delay": {"max_delay": 0.2, "sample_time": 0.05},
    "from_data": {"timepts": [0.0, 0.2, 0.4], "values": [[1.0, 0.0], [2.0, 1.0],
                                                         [0.0, 3.0]]},
}


def blocks():
    return [make_block(name, params=NEEDED.get(name, {})) for name in block_types()]


def arguments(block):
    rng = np.random.default_rng(7)
    x = block.initial_state() + rng.uniform(0.1, 0.3, block.n_states)
    u = rng.uniform(0.2, 0.6, block.n_inputs)
    return 0.25, x, u


@pytest.mark.parametrize("block", blocks(), ids=lambda b: b.type.type_name)
def test_every_element_is_written(block):
    t, x, u = arguments(block)
    y = block.output(t, x, u)
    assert y.shape == (block.n_outputs,) and np.all(np.isfinite(y))
    dx = block.update(t, x, u)
    assert dx.shape == (block.n_states,) and np.all(np.isfinite(dx))
    if block.n_held:
        held = block.hold(t, x, u)
        assert held.shape == (block.n_held,) and np.all(np.isfinite(held))


@pytest.mark.parametrize("block", blocks(), ids=lambda b: b.type.type_name)
def test_compiled_functions_write_the_same_numbers(block):
    pytest.importorskip("numba")
    from beltsync.sim.numba_support import kernel, kernel_function, prepare
    prepare([block.type])
    t, x, u = arguments(block)
    cases = [("output", block.n_outputs, block.output(t, x, u))]
    if block.n_continuous:
        cases.append(("update", block.n_continuous, block.update(t, x, u)[:block.n_continuous]))
    if block.n_held:
        cases.append(("hold", block.n_held, block.hold(t, x, u)))
    for which, n, expected in cases:
        out = np.full(n, np.nan)
        kernel(kernel_function(block.type, which))(t, x, u, block.params, out)
        # same operations in the same order; libm's transcendental functions may
        # differ from numba's by an ulp or so
        np.testing.assert_allclose(out, expected, rtol=1e-14, atol=1e-300, err_msg=which)


def test_every_type_is_covered():
    """A new type without defaults for all its parameters must be added to NEEDED."""
    assert len(blocks()) == len(block_types())
    assert all(issubclass(kind, Primitive) for kind in block_types().values())


def test_derived_values_follow_the_parameters():
    block = make_block("sum", params={"signs": "-+-"})
    assert block.params.factors.tolist() == [-1.0, 1.0, -1.0]
    assert not block.params.factors.flags.writeable
    tf = make_block("transfer_function", params={"num": [2.0, 4.0], "den": [2.0, 1.0]})
    # (2 s + 4) / (2 s + 1) = 1 + 1.5 / (s + 0.5): a = [0.5], C = [1.5], D = 1
    assert tf.params.a.tolist() == [0.5] and tf.params.c.tolist() == [1.5]
    assert tf.params.d == 1.0
