"""Enabled and triggered subsystems against hand-computed answers, on the fixed-step
engines (python, reference; the compiled engine runs them uncompiled) and on a
variable-step solver (the enable and trigger edges located); their linearization;
their errors."""

from __future__ import annotations

import textwrap
import warnings

import numpy as np
import pytest

from beltsync.analysis.linearize import linearize_model
from beltsync.diagram.resolve import load_model
from beltsync.errors import DiagramError
from beltsync.sim.run import simulate

TIMER = """
block: {name}
enable: {{states: {states}, outputs: {outputs}}}
blocks:
  one: {{type: constant, value: 1}}
  acc: {{type: integrator}}
wires: [one.y -> acc.u]
outputs: {{y: acc.y}}
"""

COUNTER = """
block: counter
trigger: {edge: rising}
blocks:
  delay: {type: unit_delay, sample_time: 0.1}
  plus: {type: sum, signs: "++"}
  one: {type: constant, value: 1}
wires: [delay.y -> plus.u1, one.y -> plus.u2, plus.y -> delay.u]
outputs: {count: plus.y}
"""

DIAGRAM = """
diagram: gates
blocks:
  rise: {type: step, step_time: 0.25}
  fall: {type: step, step_time: 0.65}
  again: {type: step, step_time: 1.05}
  window: {type: sum, signs: "+-+"}      # 1 on [0.25, 0.65) and from 1.05, else 0
  held: {type: timer}
  reset: {type: timer_reset}
  count: {type: counter}
wires: [rise.y -> window.u1, fall.y -> window.u2, again.y -> window.u3,
        window.y -> held.enable, window.y -> reset.enable, window.y -> count.trigger]
solver: {method: ode1, step: 0.1, stop_time: 1.5}
log: {held: held.y, reset: reset.y, count: count.count}
"""


def write(folder, name, text):
    path = folder / f"{name}.yaml"
    path.write_text(textwrap.dedent(text).lstrip())
    return path


@pytest.fixture()
def gates(tmp_path):
    write(tmp_path, "timer", TIMER.format(name="timer", states="held", outputs="held"))
    write(tmp_path, "timer_reset", TIMER.format(name="timer_reset", states="reset",
                                                outputs="reset"))
    write(tmp_path, "counter", COUNTER)
    return load_model(write(tmp_path, "gates", DIAGRAM))


@pytest.mark.parametrize("engine", ["python", "reference", "compiled"])
def test_fixed_step_hand_table(gates, engine):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # compiled: runs uncompiled
        result = simulate(gates, engine=engine)
    # major steps every 0.1 s see the window at their start: enabled at 0.3, 0.4, 0.5,
    # 0.6, disabled at 0.7 .. 1.0, enabled again from 1.1; the timer integrates 1
    # while enabled (ode1: +0.1 a step), so
    held = [0, 0, 0, 0, .1, .2, .3, .4, .4, .4, .4, .4, .5, .6, .7, .8]
    # outputs held at 0.4 while disabled; with states and outputs reset: 0 while
    # disabled, and from 0 again when re-enabled
    reset = [0, 0, 0, 0, .1, .2, .3, 0, 0, 0, 0, 0, .1, .2, .3, .4]
    # one count per rising edge of the trigger, seen by the steps at 0.3 and 1.1
    count = [0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2]
    # 1e-12: ode1's sums of 0.1
    np.testing.assert_allclose(result["held"], held, rtol=0, atol=1e-12)
    np.testing.assert_allclose(result["reset"], reset, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(result["count"], count)


def test_variable_step_edges_located(gates):
    result = simulate(gates, engine="python", solver="RK45")
    np.testing.assert_allclose(result.event_times, [0.25, 0.65, 1.05], rtol=0, atol=1e-11)
    t = result.time
    # enabled on [0.25, 0.65) and from 1.05 exactly: the timer is t - 0.25 there, 0.4
    # held between; reset: t - 1.05 after re-enabling, 0 while disabled (RK45 on
    # constants: round-off)
    held = np.clip(t - 0.25, 0, 0.4) + np.clip(t - 1.05, 0, None)
    reset = np.where((t >= 0.25) & (t < 0.65), t - 0.25, 0) + np.clip(t - 1.05, 0, None)
    np.testing.assert_allclose(result["held"], held, rtol=0, atol=1e-12)
    np.testing.assert_allclose(result["reset"], reset, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(result["count"], np.where(t < 0.25, 0,
                                                            np.where(t < 1.05, 1, 2)))


AMPLIFIER = """
block: amplifier
enable: {}
blocks:
  k: {type: gain, K: 2}
inputs: {u: [k.u]}
outputs: {y: k.y}
"""

LINEAR = """
diagram: lin
inputs: {r: [amp.u]}
outputs: {y: amp.y}
blocks:
  switch_on: {type: constant, value: LEVEL}
  amp: {type: amplifier}
wires: [switch_on.y -> amp.enable]
"""


@pytest.mark.parametrize("level, gain", [(1.0, 2.0), (0.0, 0.0)])
def test_linearization_of_an_enabled_and_a_disabled_subsystem(tmp_path, level, gain):
    write(tmp_path, "amplifier", AMPLIFIER)
    model = load_model(write(tmp_path, "lin", LINEAR.replace("LEVEL", str(level))))
    linear = linearize_model(model)
    # enabled: the gain 2; disabled: its held output, a constant (zero derivative);
    # forward differences of a linear function: exact to ~1e-10
    assert linear.D[0, 0] == pytest.approx(gain, abs=1e-9)


@pytest.mark.parametrize("text, where", [
    (COUNTER.replace("edge: rising", "edge: upward"),
     "counter.yaml:2: trigger.edge: expected rising or falling or either, got 'upward'"),
    (TIMER.format(name="counter", states="kept", outputs="held"),
     "counter.yaml:2: enable.states: expected held or reset, got 'kept'"),
    (COUNTER.replace("delay: {type: unit_delay, sample_time: 0.1}",
                     "delay: {type: integrator}"),
     "counter.yaml:4: blocks.delay: block 'delay' (integrator) has continuous states"),
])
def test_bad_subsystems_are_one_line(tmp_path, text, where):
    write(tmp_path, "counter", text)
    diagram = ("diagram: d\nblocks:\n  c: {type: constant, value: 1}\n"
               "  n: {type: counter}\nwires: [c.y -> n.trigger]\n")
    with pytest.raises(DiagramError) as error:
        load_model(write(tmp_path, "d", diagram))
    assert where in str(error.value) and "\n" not in str(error.value)


def test_a_trigger_on_a_vector_signal_is_refused(tmp_path):
    write(tmp_path, "counter", COUNTER)
    diagram = ("diagram: d\nblocks:\n  c: {type: constant, value: [1, 2]}\n"
               "  n: {type: counter}\nwires: [c.y -> n.trigger]\n")
    with pytest.raises(DiagramError, match=r"d.yaml:5: wires\[0\]: c.y -> n.trigger: "
                                           r"sizes differ \(2 elements to 1\)"):
        load_model(write(tmp_path, "d", diagram))
