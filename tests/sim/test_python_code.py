"""Tests of beltsync.sim.python_code: the python engine's fixed-step runs on the
generated code run as Python are those on the block objects, bit for bit.

The independent side is :class:`beltsync.sim.engines.PythonEngine`'s own evaluation
(a plan of block objects walked at every call), bound into the same step loop; both
call the same block functions on the same numbers in the same order, so every logged
value, the last state, the stages and the loop memory must be equal, not close.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.numerics import get_solver
from beltsync.primitives.base import Primitive, Signal, register
from beltsync.sim import python_code, steploop
from beltsync.sim.engines import PythonEngine, quiet
from beltsync.sim.layout import make_layout
from beltsync.sim.run import _generated_run, simulate
from beltsync.sim.semantics import Rules, step_count

ROOT = Path(__file__).resolve().parents[2]
DIAGRAMS = sorted((ROOT / "diagrams" / "examples").glob("*.yaml")) + [
    ROOT / "diagrams" / name for name in ("engagement.yaml", "joint_speed_loop.yaml")
] + sorted((ROOT / "diagrams" / "variants").glob("*.yaml"))


def same_bits(a, b) -> bool:
    """Whether `a` and `b` hold the same numbers bit for bit (signed zeros told apart),
    NaN where the other has NaN: which NaN an operation on two NaNs gives (its sign
    and payload) depends on the order the C compiler put the operands in, and means
    nothing."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind != "f":
        return a.tobytes() == b.tobytes()
    nan = np.isnan(a)
    return (np.array_equal(nan, np.isnan(b))
            and np.where(nan, 0.0, a).tobytes() == np.where(nan, 0.0, b).tobytes())


def both_runs(model, steps: int):
    """The step loop's outcome over the first `steps` steps of `model` on the block
    objects and on the generated code, and each engine's loop memory after; the
    diagram inputs, if any, held at 1 (a step at t = 0)."""
    step = model.solver.step
    stop_time = min(model.solver.stop_time, steps * step)
    layout = make_layout(model, step)
    _, tableau = get_solver(model.solver.method)
    rules = Rules(model, layout)
    n_last, final_hit = step_count(stop_time, step)
    arguments = (np.ones(layout.n_inputs), n_last, n_last + 1 if final_hit else n_last,
                 step, stop_time)
    objects, generated = PythonEngine(layout), PythonEngine(layout)
    # the block objects' run with the stage sums as the compiled loop writes them
    # (element loops run as Python), the generated code's with those in Python floats
    loop = steploop.bind(objects.loop_functions(), tableau, layout.n_signals,
                         python_sums=False)
    with quiet():
        by_objects = loop(layout.initial_state(), *arguments, (), *rules.loop_arguments())
        by_code = _generated_run(rules, layout, generated, tableau, arguments)
    return by_objects, by_code, objects.loop_memory, generated.loop_memory


@pytest.mark.parametrize("path", DIAGRAMS, ids=[p.stem for p in DIAGRAMS])
def test_every_shipped_diagram_runs_bit_for_bit_as_on_the_block_objects(path):
    model = load_model(path)
    if not model.solver.method.startswith("ode"):
        pytest.skip("variable-step: the generated code serves fixed-step runs only")
    by_objects, by_code, memory_objects, memory_code = both_runs(model, 300)
    assert by_code is not None
    status, rows = by_objects[0], by_objects[1]
    assert (by_code[0], by_code[1]) == (status, rows)
    assert rows > 1
    for a, b in zip(by_objects[2:], by_code[2:]):     # times, table, x, x_new, k, t, hh
        a, b = np.asarray(a), np.asarray(b)
        if a.ndim and a.shape[0] > rows and a.shape[0] == by_objects[2].shape[0]:
            a, b = a[:rows], b[:rows]                 # the logged rows only
        np.testing.assert_array_equal(a, b)
        assert same_bits(a, b)
    table = by_objects[3][:rows]
    assert np.ptp(table, axis=0).max() > 1e-6          # something moves
    if memory_objects is not None:
        np.testing.assert_array_equal(memory_objects, memory_code)


def test_the_local_vectors_are_made_once_per_run_and_not_shared_between_runs():
    model = load_model(ROOT / "diagrams" / "examples" / "dc_motor.yaml")
    layout = make_layout(model, model.solver.step)
    first, n_work = python_code.loop_functions(layout)
    second, _ = python_code.loop_functions(layout)
    assert n_work == sum(leaf.block.n_inputs for leaf in layout.flat.leaves)
    assert first["signals_into"].__globals__ is not second["signals_into"].__globals__
    assert first["signals_into"].__code__ is second["signals_into"].__code__  # compiled once
    text = python_code._hoisted("def f():\n    y_0 = local_vector(3)\n    w_0 = local_vector(0)\n")
    assert text == ("_NONE = np.zeros(0)\n_LV0 = _vector(3)\n_LV1 = _vector(0)\n"
                    "def f():\n    y_0 = _LV0\n    w_0 = _LV1\n")
    call = python_code._hoisted("    OUT_1(t, x[3:3], w_1, P[1], y_1)\n    F(x[2:4], dx[4:4])\n")
    assert call.splitlines()[1:] == ["    OUT_1(t, _NONE, w_1, P[1], y_1)",
                                     "    F(x[2:4], _NONE)"]
    assert python_code._vector(0).shape == (1,)        # as compiled: at least one element


class ReciprocalOfInput(Primitive):
    """y = 1 / u in Python floats: ZeroDivisionError at u = 0 (numpy would give inf)."""

    type_name = "test_reciprocal_of_input"
    inputs = (Signal("u"),)
    outputs = (Signal("y", feedthrough=("u",)),)

    @staticmethod
    def output(t, x, u, p, y):
        y[0] = 1.0 / float(u[0])


RECIPROCAL = """\
diagram: reciprocal
blocks:
  clock: {type: ramp, slope: -1, start_time: 0, initial: 0.0105}
  flip: {type: test_reciprocal_of_input}
  total: {type: integrator}
wires:
  - clock.y -> flip.u
  - flip.y -> total.u
solver: {method: ode4, step: 1.0e-3, stop_time: 0.02}
log: [flip.y, total.y]
"""


@pytest.fixture
def reciprocal_block():
    """The block type registered for one test only (the registry is global)."""
    from beltsync.primitives.registry import unregister
    register(ReciprocalOfInput)
    yield ReciprocalOfInput
    unregister(ReciprocalOfInput.type_name)


def test_a_block_failing_on_arithmetic_runs_again_on_the_block_objects(tmp_path,
                                                                        reciprocal_block):
    """The ramp 0.0105 - t is 0 at t = 0.0105 s: the stage at t + h/2 of the step from
    0.010 s divides by zero. The generated code raises (the outcome is None: no NaN is
    made up there), and simulate's result is the block objects' (NaN there: the state
    goes non-finite, the run ends as nonfinite at the next step start, 0.011 s)."""
    path = tmp_path / "reciprocal.yaml"
    path.write_text(RECIPROCAL)
    model = load_model(path)
    by_objects, by_code, _, _ = both_runs(model, 20)
    assert by_code is None
    assert by_objects[0] == steploop.NONFINITE
    result = simulate(model, engine="python")
    assert result.stop_reason == "nonfinite"
    assert math.isclose(result.stop_time, 0.011, rel_tol=0, abs_tol=1e-15)
    assert result.time.size == by_objects[1]
    np.testing.assert_array_equal(result["flip.y"], by_objects[3][:by_objects[1], 0])


@pytest.mark.parametrize("method", ["ode1", "ode2", "ode3", "ode4", "ode5"])
def test_the_stage_sums_in_python_floats_are_the_element_loops_bit_for_bit(method):
    """The stage and step states of bind's Python sums against the compiled loop's
    element loops (run as Python) on stages that hold signed zeros, infinities, NaN,
    huge, tiny and random numbers: the same bits."""
    _, tableau = get_solver(method)
    unused = {"derivative_into": None}
    python = steploop.bind(unused, tableau, 1, name="run_into")
    loops = steploop.bind(unused, tableau, 1, name="run_into", python_sums=False)
    A, B, _, _ = steploop.tableau_arguments(tableau)
    rng = np.random.default_rng(5)
    special = [0.0, -0.0, np.inf, -np.inf, np.nan, 1e308, -1e308, 5e-324, 1.0, -1.0]
    for n in (0, 1, 4, 17):
        for trial in range(20):
            k = rng.standard_normal((tableau.n_stages, n)) * 10.0 ** rng.integers(-5, 5)
            if trial % 2:
                k.flat[rng.integers(0, max(k.size, 1), size=k.size // 3)] = \
                    rng.choice(special, size=k.size // 3)
            x = rng.standard_normal(n) * (0.0 if trial % 3 == 0 else 1.0)
            hh = float(rng.choice([1e-4, 1e-3, 0.1, 1.0]))
            for s in range(1, tableau.n_stages):
                a, b = np.full(n, 7.0), np.full(n, 7.0)
                with np.errstate(all="ignore"):         # inf - inf, as it comes
                    python.__globals__["stage_state"](a, x, hh, k, s, A)
                    loops.__globals__["stage_state"](b, x, hh, k, s, A)
                assert same_bits(a, b)
            a, b = np.full(n, 7.0), np.full(n, 7.0)
            with np.errstate(all="ignore"):
                python.__globals__["step_state"](a, x, hh, k, B)
                loops.__globals__["step_state"](b, x, hh, k, B)
            assert same_bits(a, b)


def kernels_with_python_floats():
    """Every registered block type that gives functions in Python floats."""
    from beltsync.primitives.registry import block_types, get_type
    return sorted(name for name in block_types() if "python_kernels" in vars(get_type(name)))


# each type's parameter sets: sizes, broadcasts, matrices, feedthrough
PYTHON_FLOAT_CASES = {
    "state_space": [dict(A=[[-1.0, 2.0], [-3.0, -4.0]], B=[[0.0], [1.5]], C=[[1.0, 0.5]],
                         D=0.0),
                    dict(A=[[-1.0, 0.3, 0.0], [0.1, -2.0, 1.0], [0.0, 0.0, -0.5]],
                         B=[[1.0, 0.0], [0.0, 2.0], [1.0, -1.0]],
                         C=[[1.0, 0.0, 1.0], [0.0, 3.0, 0.0]], D=[[0.1, 0.0], [0.0, -2.0]]),
                    dict(A=[[0.0]], B=[[1.0]], C=[[1.0]], D=[[0.7]])],
    "transfer_function": [dict(num=[1.0], den=[1.0, 2.0, 5.0]),
                          dict(num=[2.0, 3.0, 1.0], den=[1.0, 4.0, 3.0]),
                          dict(num=[0.0, 1.0, 7.0], den=[2.0, 1.0, 0.3, 0.01])],
    "pid": [dict(kp=100.0, ki=200.0, kd=0.0), dict(kp=[1.0, 2.0], ki=0.5, kd=[0.1, 0.3],
                                                   tf=[0.01, 0.02]),
            dict(kp=3.0, ki=1.0, kd=0.2, tf=0.05, size=3)],
    "saturation": [dict(lower=-24.0, upper=24.0), dict(lower=[-1.0, 0.0], upper=[1.0, 0.0]),
                   dict(lower=-0.5, upper=0.5, size=3)],
    "gain": [dict(K=2.5), dict(K=-1.0, size=3), dict(K=[[1.0, 2.0, 3.0], [-1.0, 0.5, 0.0]]),
             dict(K=[[0.3]]), dict(K=[2.0, -0.5, 3.0], multiply="element"),
             dict(K=[2.0, -3.0], multiply="element"),
             dict(K=[[1.0, 2.0, 3.0], [-1.0, 0.5, 0.0]], multiply="row"),
             dict(K=[[1.0, 2.0], [3.0, 4.0]], multiply="element")],
    "sum": [dict(signs="+-"), dict(signs="++-", size=2), dict(signs="-")],
    "two_link_arm": [dict(), dict(friction="physical", b1=0.3, b2=0.2)],
    "computed_torque_pi": [dict(), dict(feedforward=False), dict(derivative="input"),
                           dict(gain_update_period=0.01, friction="physical")],
    "tip_kinematics": [dict(), dict(a1=1.0, a2=0.5)],
    "engagement_geometry": [dict()],
    "lhg_guidance": [dict()],
    "startup_ramp": [dict(), dict(ramp_time=0.5)],
    "step": [dict(step_time=0.5, initial=0.0, final=1.0),
             dict(step_time=0.0, initial=[1.0, -2.0], final=[3.0, 4.0])],
}


def test_every_type_with_python_floats_has_cases_here():
    assert kernels_with_python_floats() == sorted(PYTHON_FLOAT_CASES)


@pytest.mark.parametrize("type_name", sorted(PYTHON_FLOAT_CASES))
def test_the_functions_in_python_floats_are_the_blocks_own_bit_for_bit(type_name):
    """Each function of ``python_kernels`` against the block's own on random states,
    inputs and times, special values among them: the same bits written."""
    from beltsync.primitives.base import make_block
    rng = np.random.default_rng(11)
    special = [0.0, -0.0, np.inf, -np.inf, np.nan, 1e300, 1e-310]
    for params in PYTHON_FLOAT_CASES[type_name]:
        block = make_block(type_name, params=params)
        kernels = python_code.python_floats(block)
        assert kernels
        n_states, n_inputs, n_outputs = (block.n_states, block.n_inputs,
                                         block.n_outputs)
        for trial in range(40):
            x = rng.standard_normal(n_states) * 10.0 ** rng.integers(-3, 3)
            u = rng.standard_normal(n_inputs) * 10.0 ** rng.integers(-3, 3)
            if trial % 2:
                for v in (x, u):
                    if v.size:
                        v[rng.integers(0, v.size)] = rng.choice(special)
            t = float(rng.choice([0.0, 0.25, 0.5, 0.75, 1.0]))
            for which, function in kernels.items():
                size = n_states if which == "update" else n_outputs
                ours = written(function, t, x, u, block.params, size)
                theirs = written(getattr(block.type, which), t, x, u, block.params, size)
                if isinstance(theirs, type):            # math.cos(inf): both fail alike
                    assert ours is theirs, (which, params, x, u)
                else:
                    assert same_bits(ours, theirs), (which, params, x, u)


def written(function, t, x, u, p, size):
    """What `function` writes into a vector of `size` elements, or the type of the
    arithmetic error it raises (the generated code's run then goes again on the
    block objects, :func:`test_a_block_failing_on_arithmetic_runs_again_on_the_block_objects`)."""
    out = np.full(size, 7.0)
    try:
        with np.errstate(all="ignore"):
            function(t, x, u, p, out)
    except (ArithmeticError, ValueError) as error:
        return type(error)
    return out


@pytest.mark.parametrize("size", [0, 1, 5, 64, 65, 300])
def test_the_python_finite_check_is_numpys(size):
    """A NaN or an infinity anywhere, or none, in vectors on both sides of the size at
    which the check changes from Python floats to one numpy call."""
    rng = np.random.default_rng(size)
    for trial in range(30):
        a = rng.standard_normal(size) * 10.0 ** rng.integers(-300, 300)
        if size and trial % 3:
            a[rng.integers(0, size)] = rng.choice([np.nan, np.inf, -np.inf, 1e308])
        assert steploop._all_finite(a) is bool(np.isfinite(a).all())
