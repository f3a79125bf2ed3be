"""The examples of the discrete, nonlinear and table blocks against answers computed
here independently: the digital speed loop by a hand-written loop of its difference
equations with the motor integrated exactly (matrix exponentials), the thermal process
by scipy's solve_ivp with scipy's bilinear interpolator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import RegularGridInterpolator
from scipy.linalg import expm

from beltsync.diagram.resolve import load_model
from beltsync.sim.run import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "diagrams" / "examples"

# -- digital speed loop --------------------------------------------------------------------
# The textbook motor and the design of the diagram, written out again here.
J, b, K, R, L = 0.01, 0.1, 0.01, 1.0, 0.5
H, TS = 1e-3, 5e-3
Q = 0.01
KP, KI, KD, TF = 100.0, 200.0, 1.0, 0.02
V_MAX, SLEW, W_REF = 24.0, 200.0, 1.0
A = np.array([[-b / J, K / J], [-K / L, -R / L]])
B = np.array([0.0, 1.0 / L])


def ramp_flow(duration: float) -> np.ndarray:
    """exp(M duration) of the motor driven by v(tau) = v0 + s tau: state [w, i, v, s]."""
    M = np.zeros((4, 4))
    M[:2, :2], M[:2, 2], M[2, 3] = A, B, 1.0
    return expm(M * duration)


def digital_loop(n_steps: int):
    """Speed at every step and the controller's command at every step (held), from the
    difference equations: encoder y = Q round(w / Q) (halves away from zero); backward
    Euler PID with clamping at each 5 ms hit; the actuator (Simulink's rate limiter,
    its memory refreshed every step) at each step start takes the command of this
    step, as the sorted order of the hits gives it (docs/diagrams.md, the one rule):
    ``v_n = clip(command_n, v_(n-1) - SLEW H, v_(n-1) + SLEW H)``, ``v_0 = 0``, then
    ramps at SLEW V/s from v_n toward the command within the step; the motor
    integrated exactly over each piece of the piecewise-linear voltage."""
    full = ramp_flow(H)
    x = np.zeros(2)
    integral = filtered = e_prev = 0.0
    command = 0.0            # the PID's output before its first hit
    v_start = 0.0            # the actuator's output at the step start
    v_hit = 0.0              # its output at the previous step start (its memory)
    speed, commands = [], []
    for n in range(n_steps + 1):
        if n % round(TS / H) == 0:
            w = x[0]
            measured = Q * np.sign(w) * np.floor(abs(w) / Q + 0.5)
            e = W_REF - measured
            increment = KI * TS * e
            filtered = (TF * filtered + KD * (e - e_prev)) / (TF + TS)
            v = KP * e + integral + increment + filtered
            if not ((v > V_MAX and increment > 0) or (v < -V_MAX and increment < 0)):
                integral += increment
            v = KP * e + integral + filtered
            command = min(max(v, -V_MAX), V_MAX)
            e_prev = e
        if n > 0:
            v_start = min(max(command, v_hit - SLEW * H), v_hit + SLEW * H)
        v_hit = v_start
        speed.append(x[0])
        commands.append(command)
        if n == n_steps:
            break
        gap = command - v_start
        slope = SLEW * np.sign(gap)
        reach = abs(gap) / SLEW                 # time to reach the command
        if reach >= H:
            x = (full @ np.r_[x, v_start, slope])[:2]
            v_start += slope * H
        else:                                   # ramp, then hold the command
            x = (ramp_flow(reach) @ np.r_[x, v_start, slope])[:2]
            x = (ramp_flow(H - reach) @ np.r_[x, command, 0.0])[:2]
            v_start = command
    return np.array(speed), np.array(commands)


@pytest.fixture(scope="module")
def digital_run():
    model = load_model(EXAMPLES / "digital_speed_loop.yaml")
    return simulate(model, engine="compiled")


def test_digital_speed_loop_values_are_the_papers_of_the_test():
    model = load_model(EXAMPLES / "digital_speed_loop.yaml")
    p = model.params
    assert (p["J"], p["b"], p["K"], p["R"], p["L"]) == (J, b, K, R, L)
    assert (p["h"], p["Ts"], p["resolution"], p["slew"], p["v_max"]) == (H, TS, Q, SLEW,
                                                                         V_MAX)
    assert (p["kp"], p["ki"], p["kd"], p["tf"]) == (KP, KI, KD, TF)


def test_digital_speed_loop_equals_its_difference_equations(digital_run):
    result = digital_run
    n_steps = result.time.size - 1
    speed, commands = digital_loop(n_steps)
    # the same quantized measurements give the same command sequence; a measurement
    # within ~1e-9 of a half quantum could round the other way (not the case here)
    np.testing.assert_allclose(result["command"], commands, rtol=0, atol=1e-8)
    # ODE5 is exact to ~1e-12 on the smooth pieces; a step where the actuator's ramp
    # ends inside it has a corner in the voltage, where ODE5 is first-order. Measured:
    # 7.9e-7 rad/s at h = 1 ms, 1.2e-7 at 0.5 ms, 9.9e-8 at 0.25 ms, 3.0e-8 at
    # 0.125 ms (the next test)
    np.testing.assert_allclose(result["speed"], speed, rtol=0, atol=2e-6)
    # the loop does something: saturates, then settles within a quantum of 1 rad/s
    assert np.max(commands) == V_MAX
    assert abs(speed[-1] - W_REF) < 2 * Q


def test_digital_speed_loop_difference_shrinks_with_the_step(digital_run):
    """The difference from the exact answer is the solver's error at the corners: an
    eighth of the step makes it more than ten times smaller (h^2 per corner gives 64;
    where each ramp ends inside its step varies with h, so the decrease is not
    regular: measured 7.9e-7, 1.2e-7, 9.9e-8, 3.0e-8 rad/s at h = 1, 1/2, 1/4, 1/8 ms)."""
    global H
    coarse = np.max(np.abs(digital_run["speed"] - digital_loop(digital_run.time.size - 1)[0]))
    model = load_model(EXAMPLES / "digital_speed_loop.yaml", {"h": str(H / 8)})
    fine_run = simulate(model, engine="compiled")
    saved, H = H, H / 8
    try:
        fine = np.max(np.abs(fine_run["speed"] - digital_loop(fine_run.time.size - 1)[0]))
    finally:
        H = saved
    assert fine < coarse / 10


def test_digital_speed_loop_commands_change_only_at_hits(digital_run):
    command = digital_run["command"]
    changes = np.flatnonzero(np.diff(command) != 0) + 1
    assert changes.size > 10 and np.all(changes % round(TS / H) == 0)
    # the actuator never moves faster than its slew rate (plus round-off)
    assert np.max(np.abs(np.diff(digital_run["voltage"]))) <= SLEW * H * (1 + 1e-12)


# -- thermal process ------------------------------------------------------------------------
C_HEAT, T_AMB = 4000.0, 20.0
SCHEDULE = [(0.0, 900.0, 0.0), (300.0, 1500.0, 0.0), (600.0, 1500.0, 1.0),
            (900.0, 600.0, 1.0), (1500.0, 0.0, 1.0)]     # time (s), power (W), fan
G = RegularGridInterpolator(
    ([0.0, 40.0, 80.0, 120.0, 160.0], [0.0, 0.5, 1.0]),
    np.array([[5.0, 9.0, 12.0], [6.0, 10.5, 14.0], [7.5, 12.0, 16.0], [8.5, 13.0, 17.5],
              [9.0, 13.5, 18.0]]))


def thermal_reference(times: np.ndarray) -> np.ndarray:
    """C dT/dt = P - G(T, f) (T - T_amb), integrated piece by piece between the
    schedule's and the fan's switching times (DOP853, rtol 1e-12)."""
    edges = [t for t, _, _ in SCHEDULE if t < times[-1]] + [float(times[-1])]
    out = np.empty_like(times)
    T = T_AMB
    for start, stop in zip(edges[:-1], edges[1:]):
        power, fan = [(p, f) for t, p, f in SCHEDULE if t <= start][-1]

        def rhs(t, y):
            return [(power - G([[y[0], fan]])[0] * (y[0] - T_AMB)) / C_HEAT]
        inside = (times >= start) & (times <= stop)
        # solved far tighter (1e-10 K) than the 1e-6 K the comparison allows
        sol = solve_ivp(rhs, (start, stop), [T], method="DOP853", rtol=1e-12, atol=1e-10,
                        t_eval=times[inside], dense_output=True)
        out[inside] = sol.y[0]
        T = float(sol.sol(stop)[0])
    return out


def test_thermal_process_equals_an_independent_integration():
    model = load_model(EXAMPLES / "thermal_process.yaml")
    result = simulate(model, engine="compiled")
    reference = thermal_reference(result.time)
    # ODE5 with 0.5 s steps on a 270-500 s time constant: ~1e-10 K on the smooth parts;
    # the steps where T crosses a breakpoint of the table (40, 80, 120 degC) have a
    # corner in G, first-order there: measured 2.1e-7 K in all (3.4e-8 at h = 0.25 s)
    np.testing.assert_allclose(result["temperature"], reference, rtol=0, atol=1e-6)
    # the table is used across its rows: T passes 40, 80 and 120 degC
    assert result["temperature"].max() > 120 and result["temperature"][-1] < 40
