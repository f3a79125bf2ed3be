"""Tests of the rules of a step (beltsync.sim.semantics, beltsync.sim.steploop).

- The loop alone, bound to hand-written model functions for y' = -y (no diagram):
  evaluations of the derivative per step (the first stage reused for FSAL tableaus),
  and the status it ends with.
- Whole runs of CHAIN on the python and the compiled engine, the real path of both:
  a constant through six integrators gives x_k = t^k / k!, which a method of order p
  integrates exactly for k <= p and not for k = p + 1 (the stability polynomial of an
  explicit method of order p agrees with exp up to degree p only; the chain is
  nilpotent, so no higher degree enters); the decay loop y' = -y from 1 converges with
  the method's order to exp(-1).
- Variable-step solvers that give up end as ``failed`` with one line naming the time
  and the block, and without warnings.
"""

import math
import warnings

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.numerics import TABLEAUS
from beltsync.sim import semantics, steploop
from beltsync.sim.run import simulate

ORDERS = {name: tableau.order for name, tableau in TABLEAUS.items()}


def decay_functions(counter, derivative=lambda x: -x):
    """The loop's model functions for y' = derivative(y), y the one signal."""
    def signals_into(t, x, u, P, y, w):
        y[0] = x[0]

    def updates_into(t, x, u, P, y, w, dx):
        counter.append(t)
        dx[0] = derivative(x[0])

    return {"hold_into": lambda n, t, x, u, P, y, w, xh: False,
            "signals_into": signals_into, "stage_signals_into": signals_into,
            "updates_into": updates_into, "stop_signal_into": signals_into}


def run_loop(name, functions, n_last=100, h=0.01, stop_index=-1, threshold=0.0,
             flags=()):
    loop = steploop.bind(functions, TABLEAUS[name], n_signals=2)
    return loop(np.array([1.0]), np.zeros(0), n_last, n_last + 1, h, n_last * h, (),
                np.array([0], dtype=np.int64), stop_index, 1.0, threshold, 0.0,
                np.array(flags, dtype=np.int64))


@pytest.mark.parametrize("name, per_step, first", [
    ("ode1", 1, 0), ("ode2", 2, 0), ("ode3", 3, 1), ("ode4", 4, 0), ("ode5", 6, 1),
])
def test_derivative_evaluations_per_step(name, per_step, first):
    # FSAL tableaus (ode3, ode5) evaluate the first stage once, then reuse the last
    calls = []
    status, rows, times, table, *_ = run_loop(name, decay_functions(calls))
    assert (status, rows) == (steploop.STOP_TIME, 101)
    assert len(calls) == first + per_step * 100
    assert times.tolist() == [n * 0.01 for n in range(101)]     # n * h, never summed
    # ode1 .. ode5 on y' = -y at h = 0.01: global error ~ h^p / (p + 1)!, 5e-3 at most
    assert abs(table[-1, 0] - math.exp(-1)) < 5e-3


def test_the_loop_reports_a_crossing_inside_the_step_where_it_is():
    status, rows, times, table, x, x_new, k, t, hh = run_loop(
        "ode5", decay_functions([]), stop_index=0, threshold=0.5)
    assert status == steploop.CONDITION_IN_STEP
    assert t < math.log(2) <= t + hh and hh == 0.01       # the step holding ln 2
    assert x[0] > 0.5 >= x_new[0] and times[rows - 1] == t


def test_the_loop_ends_on_a_nonfinite_state_and_on_a_flag():
    # y' = y / 0 is inf at once: the first stage makes the state inf; the next step
    # start sees it
    with np.errstate(all="ignore"):        # as run_engine calls it (engines.quiet)
        status, rows, *_ = run_loop("ode4", decay_functions([], lambda x: x / 0.0))
    assert (status, rows) == (steploop.NONFINITE, 2)
    status, rows, *_ = run_loop("ode4", decay_functions([]), flags=[0])   # y = 1 > 0.5
    assert (status, rows) == (steploop.FLAG, 1)


def test_one_vocabulary_of_stop_reasons():
    assert list(semantics.STOP_REASONS) == ["stop_time", "condition", "flag", "nonfinite",
                                            "failed", "chattering"]
    assert semantics.TROUBLE_REASONS == {"flag", "nonfinite", "failed", "chattering"}


CHAIN = """\
diagram: chain
blocks:
  one: {type: constant, value: 1}
  i1: {type: integrator}
  i2: {type: integrator}
  i3: {type: integrator}
  i4: {type: integrator}
  i5: {type: integrator}
  i6: {type: integrator}
  decay: {type: integrator, initial: 1}
  minus: {type: gain, K: -1}
wires:
  - one.y -> i1.u
  - i1.y -> i2.u
  - i2.y -> i3.u
  - i3.y -> i4.u
  - i4.y -> i5.u
  - i5.y -> i6.u
  - decay.y -> minus.u
  - minus.y -> decay.u
solver: {method: ode5, step: 0.25, stop_time: 1}
log: [i1.y, i2.y, i3.y, i4.y, i5.y, i6.y, decay.y]
"""


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    path = tmp_path_factory.mktemp("chain") / "chain.yaml"
    path.write_text(CHAIN)
    return load_model(path)


@pytest.mark.parametrize("engine", ["python", "compiled"])
@pytest.mark.parametrize("solver", list(ORDERS))
def test_polynomials_up_to_the_order_are_exact_and_beyond_are_not(chain, engine, solver):
    result = simulate(chain, engine=engine, solver=solver, step=0.25)
    assert result.engine == engine
    order = ORDERS[solver]
    for k in range(1, 7):
        error = abs(result[f"i{k}.y"][-1] - 1 / math.factorial(k))
        if k <= order:
            # 4 steps of sums of at most 7 stage terms below 1: round-off < 1e-14
            assert error < 1e-14, (k, error)
        elif k == order + 1:
            # the missing Taylor term: ~ h^p / (p + 1)! over the run, >= 1e-7 here
            assert error > 1e-9, (k, error)


@pytest.mark.parametrize("engine", ["python", "compiled"])
@pytest.mark.parametrize("solver", list(ORDERS))
def test_the_decay_converges_with_the_order(chain, engine, solver):
    steps = [1 / 4, 1 / 8, 1 / 16, 1 / 32]
    errors = [abs(simulate(chain, engine=engine, solver=solver, step=h)["decay.y"][-1]
                  - math.exp(-1)) for h in steps]
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    # the smallest error (ode5, h = 1/32: ~3e-12) is far above round-off (~1e-15), so
    # the log-log slope is the order up to the asymptotic regime's drift: within 0.2.
    assert abs(slope - ORDERS[solver]) <= 0.2


BLOW = """\
diagram: blow
blocks:
  blow: {type: integrator, initial: 10}
  square: {type: product, ops: "**"}
wires:
  - blow.y -> square.u1
  - blow.y -> square.u2
  - square.y -> blow.u
solver: {method: RK45, step: 1.0e-3, stop_time: 0.5}
log: [blow.y]
"""


@pytest.fixture(scope="module")
def blow(tmp_path_factory):
    path = tmp_path_factory.mktemp("blow") / "blow.yaml"
    path.write_text(BLOW)
    return load_model(path)


@pytest.mark.parametrize("solver", ["RK45", "DOP853", "LSODA"])
def test_a_variable_step_solver_that_gives_up_ends_in_one_line(blow, solver):
    """y' = y^2 from 10 is 10 / (1 - 10 t), infinite at t = 0.1: RK45 and DOP853 stop
    when their step underflows, LSODA when it has spent MAX_EVALUATIONS_PER_STEP
    evaluations within one step; all just before 0.1 s."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")                  # no RuntimeWarning shown
        result = simulate(blow, engine="python", solver=solver)
    assert result.stop_reason == "failed"
    # the solvers track the solution to within rtol until its last 1e-4 s
    assert 0.0999 < result.stop_time <= 0.1 + 1e-6
    assert f"t = {result.stop_time:.10g} s" in result.message
    assert solver in result.message and "block 'blow'" in result.message
    assert "\n" not in result.message
    assert np.isfinite(result["blow.y"]).all()          # rows up to the last logged step


def test_the_evaluation_budget_applies_per_step(blow, monkeypatch):
    """With a budget of 5 evaluations per step RK45 gives up long before the blow-up
    (choosing its first step size alone takes more)."""
    monkeypatch.setattr(semantics, "MAX_EVALUATIONS_PER_STEP", 5)
    result = simulate(blow, engine="python", solver="RK45")
    assert result.stop_reason == "failed" and "more than 5 evaluations" in result.message
    assert result.stop_time < 0.05


def test_the_wall_clock_guard_ends_a_run(blow, monkeypatch):
    """With no seconds allowed the first check (after 1000 evaluations) ends the run."""
    monkeypatch.setattr(semantics, "MAX_SECONDS", 0.0)
    result = simulate(blow, engine="python", solver="LSODA")
    assert result.stop_reason == "failed" and "s of computing" in result.message
    assert f"t = {result.stop_time:.10g} s" in result.message
