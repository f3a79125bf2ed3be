"""Two small examples written by hand as fused numba functions: yardsticks of the
generic fast path on diagrams other than the engagement.

- :func:`fused_dc_motor`: ``diagrams/examples/dc_motor.yaml`` (step reference, PI
  controller, saturating amplifier, state-space motor);
- :func:`fused_mass_spring_damper`: ``diagrams/examples/mass_spring_damper.yaml`` (step
  reference, PID with filtered derivative on the measured error, the plant
  1/(m s^2 + c s + k) in controllable canonical form, seeded sample-and-hold sensor
  noise).

Each integrates the closed loop with ODE5 at the diagram's fixed step, with the blocks'
formulas (:mod:`beltsync.primitives.linear`, ``math``, ``sources``) in scalar code:
no signal vector, no block calls, nothing allocated per step. Each returns the final
state and, of every logged signal, the final, smallest and largest value over the
step starts (what the generic path's log holds), so the two can be compared (tests
check 1e-9).
"""

from __future__ import annotations

import sys

import numpy as np
from numba import njit

from beltsync.bench.fused_support import GOLDEN, S11, UNIT, mix, sample_index
from beltsync.numerics.tableaus import DormandPrince
from beltsync.sim.numba_support import OWN_KERNELS, heal_cache

__all__ = ["fused_dc_motor", "fused_mass_spring_damper", "dc_motor_parameters",
           "mass_spring_damper_parameters", "run_example"]

_A = np.array(DormandPrince.A, dtype=float)
_B = np.array(DormandPrince.B, dtype=float)
_C = np.array(DormandPrince.C, dtype=float)


def _leaves(model) -> dict:
    from beltsync.diagram.flatten import flatten
    return {leaf.path: leaf.block for leaf in flatten(model).leaves}


def _steps(stop_time: float, h: float) -> tuple:
    from beltsync.sim.semantics import step_count
    n_last, final_hit = step_count(stop_time, h)
    return n_last, n_last + 1 if final_hit else n_last


def dc_motor_parameters(model) -> tuple:
    """The floats :func:`fused_dc_motor` takes, from a model of the DC motor example."""
    b = _leaves(model)
    ref, pi, amp, motor = b["reference"].params, b["pi"].params, b["amplifier"].params, \
        b["motor"].params
    A, B, C = (np.asarray(m, dtype=float) for m in (motor.A, motor.B, motor.C))
    h, stop = float(model.solver.step), float(model.solver.stop_time)
    n_last, n_hold = _steps(stop, h)
    x0 = b["pi"].initial_state().tolist() + b["motor"].initial_state().tolist()
    return (float(ref.step_time), float(np.ravel(ref.initial)[0]),
            float(np.ravel(ref.final)[0]), float(np.ravel(pi.kp)[0]),
            float(np.ravel(pi.ki)[0]), float(np.ravel(pi.kd)[0]), float(np.ravel(pi.tf)[0]),
            float(np.ravel(amp.lower)[0]), float(np.ravel(amp.upper)[0]),
            A[0, 0], A[0, 1], A[1, 0], A[1, 1], B[0, 0], B[1, 0], C[0, 0], C[0, 1],
            h, stop, n_last, *x0)


@njit(cache=True)
def _dc_signals(t, x, p):
    """(speed, voltage, command) at (t, x): motor.y, amplifier.y, pi.y."""
    ref = p[2] if t >= p[0] else p[1]
    speed = p[15] * x[2] + p[16] * x[3]                         # motor y = C x (D = 0)
    e = ref - speed
    command = p[3] * e + p[4] * x[0] + p[5] * (e - x[1]) / p[6]   # PID
    voltage = p[7] if command < p[7] else (p[8] if command > p[8] else command)
    return speed, voltage, command, e


@njit(cache=True)
def _dc_derivative(t, x, p, dx):
    _, voltage, _, e = _dc_signals(t, x, p)
    dx[0] = e
    dx[1] = (e - x[1]) / p[6]
    dx[2] = p[9] * x[2] + p[10] * x[3] + p[13] * voltage      # A x + B u
    dx[3] = p[11] * x[2] + p[12] * x[3] + p[14] * voltage


@njit(cache=True)
def fused_dc_motor(p):
    """Run the DC motor example with parameters `p` (:func:`dc_motor_parameters`).

    Returns ``(x_final, summary)``: the state at the stop time (pi integral and filter,
    motor speed and current) and a (3, 3) array, rows final/min/max, columns speed,
    voltage, command."""
    h, stop, n_last = p[17], p[18], int(p[19])
    x = np.array([p[20], p[21], p[22], p[23]])
    k = np.zeros((7, 4))
    xs = np.zeros(4)
    summary = np.zeros((3, 3))
    summary[1, :] = np.inf
    summary[2, :] = -np.inf
    have_k0 = False
    for n in range(n_last + 1):
        t = min(n * h, stop)
        row = _dc_signals(t, x, p)
        for j in range(3):
            summary[0, j] = row[j]
            summary[1, j] = min(summary[1, j], row[j])
            summary[2, j] = max(summary[2, j], row[j])
        if n == n_last:
            break
        hh = h if n + 1 < n_last else min(h, stop - t)
        if not have_k0:
            _dc_derivative(t, x, p, k[0])
        for s in range(1, 7):
            for m in range(4):
                acc = 0.0
                for j in range(s):
                    acc += _A[s, j] * k[j, m]
                xs[m] = x[m] + hh * acc
            _dc_derivative(t + _C[s] * hh, xs, p, k[s])
        x[:] = xs                                                  # FSAL
        k[0] = k[6]
        have_k0 = True
    return x, summary


def mass_spring_damper_parameters(model) -> tuple:
    """The floats :func:`fused_mass_spring_damper` takes, from a model of the example."""
    b = _leaves(model)
    ref, pid, plant, noise = (b["reference"].params, b["pid"].params, b["plant"].params,
                              b["sensor_noise"].params)
    h, stop = float(model.solver.step), float(model.solver.stop_time)
    n_last, n_hold = _steps(stop, h)
    period = float(noise.sample_time)
    steps = int(round(period / h))
    a, c = np.asarray(plant.a, dtype=float), np.asarray(plant.c, dtype=float)
    x0 = (b["pid"].initial_state().tolist() + b["plant"].initial_state().tolist()
          + b["sensor_noise"].initial_state().tolist())
    return (float(ref.step_time), float(np.ravel(ref.initial)[0]),
            float(np.ravel(ref.final)[0]), float(np.ravel(pid.kp)[0]),
            float(np.ravel(pid.ki)[0]), float(np.ravel(pid.kd)[0]),
            float(np.ravel(pid.tf)[0]), a[0], a[1], c[0], c[1], float(plant.d),
            float(np.ravel(noise.low)[0]), float(np.ravel(noise.high)[0]),
            float(noise.seed), float(steps), period, h, stop, n_last, n_hold, *x0)


@njit(cache=True)
def _uniform(seed, k, low, high):
    """Sample `k` of element 0 of the uniform stream `seed`, in [low, high)."""
    first = mix(np.uint64(seed) + GOLDEN)
    value = mix(mix(first + np.uint64(1) * GOLDEN) + np.uint64(k + 1) * GOLDEN)
    return low + (high - low) * (np.float64(value >> S11) * UNIT)


@njit(cache=True)
def _msd_signals(t, x, p):
    """(position, measured, force, error) at (t, x): plant.y, sensor.y, pid.y."""
    ref = p[2] if t >= p[0] else p[1]
    position = p[9] * x[2] + p[10] * x[3]                      # plant y (d u with d = 0)
    measured = position + x[4]                                 # sensor: plant + noise
    e = ref - measured
    force = p[3] * e + p[4] * x[0] + p[5] * (e - x[1]) / p[6]  # PID
    return position, measured, force, e


@njit(cache=True)
def _msd_derivative(t, x, p, dx):
    _, _, force, e = _msd_signals(t, x, p)
    dx[0] = e
    dx[1] = (e - x[1]) / p[6]
    dx[3] = x[2]                                               # controllable canonical
    dx[2] = force - (p[7] * x[2] + p[8] * x[3])
    dx[4] = 0.0                                                # held


@njit(cache=True)
def fused_mass_spring_damper(p):
    """Run the mass-spring-damper example with parameters `p`
    (:func:`mass_spring_damper_parameters`).

    Returns ``(x_final, summary)``: the state at the stop time (PID integral and
    filter, plant states, held noise) and a (3, 3) array, rows final/min/max, columns
    position, measured, force."""
    seed, steps, period = int(p[14]), int(p[15]), p[16]
    h, stop, n_last, n_hold = p[17], p[18], int(p[19]), int(p[20])
    x = np.array([p[21], p[22], p[23], p[24], p[25]])
    k = np.zeros((7, 5))
    xs = np.zeros(5)
    summary = np.zeros((3, 3))
    summary[1, :] = np.inf
    summary[2, :] = -np.inf
    have_k0 = False
    for n in range(n_last + 1):
        t = min(n * h, stop)
        if n < n_hold and n % steps == 0:
            x[4] = _uniform(seed, sample_index(t, period), p[12], p[13])
            have_k0 = False
        row = _msd_signals(t, x, p)
        for j in range(3):
            summary[0, j] = row[j]
            summary[1, j] = min(summary[1, j], row[j])
            summary[2, j] = max(summary[2, j], row[j])
        if n == n_last:
            break
        hh = h if n + 1 < n_last else min(h, stop - t)
        if not have_k0:
            _msd_derivative(t, x, p, k[0])
        for s in range(1, 7):
            for m in range(5):
                acc = 0.0
                for j in range(s):
                    acc += _A[s, j] * k[j, m]
                xs[m] = x[m] + hh * acc
            _msd_derivative(t + _C[s] * hh, xs, p, k[s])
        x[:] = xs                                                  # FSAL
        k[0] = k[6]
        have_k0 = True
    return x, summary


def run_example(name: str, model):
    """``(x_final, summary)`` of the fused kernel of example `name` (``dc_motor`` or
    ``mass_spring_damper``) on `model`'s parameters."""
    if name == "dc_motor":
        return fused_dc_motor(dc_motor_parameters(model))
    if name == "mass_spring_damper":
        return fused_mass_spring_damper(mass_spring_damper_parameters(model))
    raise ValueError(f"no fused kernel for {name!r}")


heal_cache(sys.modules[__name__], OWN_KERNELS)   # a stale cache entry is compiled again
