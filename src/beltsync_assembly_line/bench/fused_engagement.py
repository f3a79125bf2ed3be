"""The paper's engagement written by hand as one fused numba function: the yardstick of
the generic fast path.

:func:`fused_run` integrates the closed loop of ``diagrams/engagement.yaml`` (Figure 6)
with the same equations and modelling choices as the diagram, in scalar code that
allocates nothing: no block calls, no signal vector, no log. It keeps only what Table 3
needs (the catch time and the extremes of the logged signals, updated as it goes).

What it computes, step by step, is what the diagram's blocks compute (the same formulas
in the same order, so the same round-off where the compiler keeps it):

- the arm, Eqs. 9-13 with the paper's or the physical friction form
  (:mod:`beltsync_assembly_line.blocks.arm`), driven by the control torque plus the disturbance;
- the belt, Eqs. 21, 22, 24 (:mod:`beltsync_assembly_line.blocks.belt`);
- the guidance from the *measured* joints (angles plus sensor noise, true speeds): tip
  kinematics (Eqs. 2-4, 23), the line of sight (Eq. 25), the start-up ramp to v_Pe over
  ``ramp_time`` (Section 9), the LHG law (Eqs. 26-28) with its ``clip`` or ``pursuit``
  answer to a missing solution, the damped inverse of J_P, and the +-20 rad/s limit;
- the computed-torque PI controller (Eqs. 14-20) with gains recomputed continuously
  from the measured state and the filtered feedforward derivative;
- the two uniform sample-and-hold streams of :mod:`beltsync.primitives.sources` (the
  same counter-based numbers: sample ``k`` of element ``i`` of stream ``seed``), torque
  disturbance and angle-sensor noise, updated at their sample hits at step starts;
- ODE5 (Dormand-Prince, FSAL) at the fixed step, the stop condition ``range <=
  tolerance`` (the true range, armed after ``after`` s) checked at every step start and
  step end, and a catch inside a step located on the step's continuous extension
  (Shampine's, as the simulator's ``dense_output``) to 1e-14 s.

The root inside the step is found by bisection, not by scipy's ``brentq`` as the
simulator does: both stop within 1e-14 s of the same root of the same interpolant, so
the catch times agree to about 1e-14 s.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numba import njit

from beltsync_assembly_line.bench.fused_model import FusedParameters, parameters_from_model
from beltsync.bench.fused_support import GOLDEN, S11, UNIT, mix, sample_index
from beltsync.numerics.tableaus import DormandPrince
from beltsync.sim.numba_support import OWN_KERNELS, heal_cache

__all__ = ["fused_run", "run_fused", "bench_kernel",
           "STATUS"]

#: fused_run's status codes, as the simulator's stop reasons.
STATUS = {0: "stop_time", 1: "condition", 2: "condition", 3: "nonfinite"}

# Dormand-Prince 5(4) (FSAL) and its continuous extension, as plain tuples
_A = tuple(tuple(float(v) for v in row) for row in DormandPrince.A)
_B = tuple(float(v) for v in DormandPrince.B)
_C = tuple(float(v) for v in DormandPrince.C)
_P = tuple(tuple(float(v) for v in row) for row in DormandPrince.P)
(_A1, _A2, _A3, _A4, _A5, _A6) = _A[1:]
_C1, _C2, _C3, _C4, _C5, _C6 = _C[1:]

_TWO_PI = 2.0 * math.pi
_EVENT_XTOL = 1e-14                  # s, as the simulator's event location


@njit(cache=True)
def _uniform_pair(seed, k, low, high):
    """Sample `k` of elements 0 and 1 of the uniform stream `seed`, in [low, high)."""
    first = mix(np.uint64(seed) + GOLDEN)
    step = np.uint64(k + 1) * GOLDEN
    h0 = mix(mix(first + np.uint64(1) * GOLDEN) + step)
    h1 = mix(mix(first + np.uint64(2) * GOLDEN) + step)
    v0 = np.float64(h0 >> S11) * UNIT
    v1 = np.float64(h1 >> S11) * UNIT
    return low + (high - low) * v0, low + (high - low) * v1


@njit(cache=True)
def _wrap(angle):
    """Angle wrapped to (-pi, pi] (beltsync_assembly_line.blocks.belt.wrap_angle)."""
    if -math.pi < angle <= math.pi:
        return angle
    wrapped = angle - _TWO_PI * math.floor((angle + math.pi) / _TWO_PI)
    if wrapped <= -math.pi:
        wrapped += _TWO_PI
    elif wrapped > math.pi:
        wrapped -= _TWO_PI
    return wrapped


@njit(cache=True)
def _slot(t, p):
    """Slot position, velocity and heading at time t (Eqs. 21, 22, 24)."""
    L, rho, d = p.L, p.rho, p.d
    s = p.s0 + p.v_S * t
    straight = L - 2.0 * rho
    arc = math.pi * rho
    y_low = rho - 0.5 * L
    y_high = 0.5 * L - rho
    s = s % (2.0 * (L - 2.0 * rho) + _TWO_PI * rho)
    if s < straight:
        psi = math.pi
        x_S, y_S, tx, ty = d, y_low + s, 0.0, 1.0
    elif s < straight + arc:
        psi = math.pi - (s - straight) / rho                       # Eq. 22
        x_S = d + rho * (math.cos(psi) + 1.0)                      # Eq. 21
        y_S = y_high + rho * math.sin(psi)
        tx, ty = math.sin(psi), -math.cos(psi)
    elif s < 2.0 * straight + arc:
        psi = 0.0
        x_S, y_S, tx, ty = d + 2.0 * rho, y_high - (s - straight - arc), 0.0, -1.0
    else:
        psi = _TWO_PI - (s - 2.0 * straight - arc) / rho
        x_S = d + 2.0 * rho + rho * (math.cos(psi) - 1.0)
        y_S = y_low + rho * math.sin(psi)
        tx, ty = math.sin(psi), -math.cos(psi)
    return x_S, y_S, p.v_S * tx, p.v_S * ty, _wrap(psi - 0.5 * math.pi)  # Eq. 24


@njit(cache=True)
def _range(t, theta1, theta2, p):
    """True tip-to-slot range (m): the stop signal (tip kinematics, Eq. 25)."""
    x_S, y_S, _, _, _ = _slot(t, p)
    theta12 = theta1 + theta2
    x_P = p.tip_a1 * math.cos(theta1) + p.tip_a2 * math.cos(theta12)   # Eq. 2
    y_P = p.tip_a1 * math.sin(theta1) + p.tip_a2 * math.sin(theta12)   # Eq. 3
    return math.hypot(x_S - x_P + 0.0, y_S - y_P + 0.0)


@njit(cache=True)
def _tip_speed(theta1, theta2, w1, w2, a1, a2):
    """|J_P theta_dot| (Eqs. 4-5, 23)."""
    theta12 = theta1 + theta2
    s1, c1 = math.sin(theta1), math.cos(theta1)
    s12, c12 = math.sin(theta12), math.cos(theta12)
    v_x = (-a1 * s1 - a2 * s12) * w1 + (-a2 * s12) * w2
    v_y = (a1 * c1 + a2 * c12) * w1 + (a2 * c12) * w2
    return math.hypot(v_x, v_y)


@njit(cache=True)
def _derivatives(t, x, held, p):
    """d/dt of x = (theta1, theta2, w1, w2, int e1, int e2, z1, z2) at time t, with the
    held values held = (disturbance 1, 2, sensor noise 1, 2)."""
    theta1, theta2, w1, w2 = x[0], x[1], x[2], x[3]
    i1, i2, z1, z2 = x[4], x[5], x[6], x[7]
    x_S, y_S, vx_S, vy_S, heading_S = _slot(t, p)
    # measured angles (angle_sensor: 0 + theta + noise), measured speeds = true ones
    m1 = 0.0 + 1.0 * theta1 + 1.0 * held[2]
    m2 = 0.0 + 1.0 * theta2 + 1.0 * held[3]
    # guidance: tip from the measured joints (Eqs. 2-5, 23)
    a1, a2 = p.g_a1, p.g_a2
    m12 = m1 + m2
    s1, c1, s12, c12 = math.sin(m1), math.cos(m1), math.sin(m12), math.cos(m12)
    x_P = a1 * c1 + a2 * c12
    y_P = a1 * s1 + a2 * s12
    j00, j01 = -a1 * s1 - a2 * s12, -a2 * s12
    j10, j11 = a1 * c1 + a2 * c12, a2 * c12
    tip_speed = math.hypot(j00 * w1 + j01 * w2, j10 * w1 + j11 * w2)
    los = math.atan2(y_S - y_P + 0.0, x_S - x_P + 0.0)              # Eq. 25
    # start-up ramp (Section 9) and LHG (Eq. 26)
    law_speed = tip_speed if t >= p.ramp_time else p.v_Pe
    cross = p.v_S * math.sin(heading_S - los)
    if law_speed > 0.0 and abs(cross) <= law_speed:
        heading = _wrap(los + math.asin(cross / law_speed))
    elif p.pursuit > 0.5:
        heading = _wrap(los)
    else:
        side = math.copysign(1.0, cross) if cross != 0.0 else 0.0
        heading = _wrap(los + side * 0.5 * math.pi)
    speed = law_speed if law_speed > 0.0 else 0.0
    v_x, v_y = speed * math.cos(heading), speed * math.sin(heading)   # Eq. 27
    # Eq. 28 by the damped least-squares inverse
    det = a1 * a2 * math.sin(m2)
    mu2 = p.mu * p.mu
    frobenius2 = j00 ** 2 + j01 ** 2 + j10 ** 2 + j11 ** 2
    num_1 = det * (j11 * v_x - j01 * v_y) + mu2 * (j00 * v_x + j10 * v_y)
    num_2 = det * (-j10 * v_x + j00 * v_y) + mu2 * (j01 * v_x + j11 * v_y)
    denominator = det * det + mu2 * frobenius2 + mu2 * mu2
    r1, r2 = num_1 / denominator, num_2 / denominator
    if t < p.ramp_time:
        fraction = t / p.ramp_time if t > 0.0 else 0.0
        r1, r2 = fraction * r1, fraction * r2
    cmd1 = p.lower if r1 < p.lower else (p.upper if r1 > p.upper else r1)
    cmd2 = p.lower if r2 < p.lower else (p.upper if r2 > p.upper else r2)
    # computed-torque PI (Eqs. 14-20), on the measured state
    e1, e2 = cmd1 - w1, cmd2 - w2                                     # Eq. 14
    if p.feedforward > 0.5:
        dd1, dd2 = (cmd1 - z1) / p.tau_f, (cmd2 - z2) / p.tau_f
    else:
        dd1, dd2 = 0.0, 0.0
    cc2 = math.cos(m2)
    cm22 = p.c_m2 * p.c_d2 ** 2 + p.c_Ic2
    cm12 = p.c_m2 * p.c_d2 * (p.c_d2 + p.c_a1 * cc2) + p.c_Ic2
    cm11 = (p.c_m1 * p.c_d1 ** 2 + p.c_m2 * (p.c_a1 ** 2 + p.c_d2 ** 2
                                            + 2.0 * p.c_a1 * p.c_d2 * cc2)
            + p.c_Ic1 + p.c_Ic2)                                      # Eq. 10
    D1, D2 = 2.0 * p.zeta_c1 * p.omega_c1, 2.0 * p.zeta_c2 * p.omega_c2  # Eq. 18
    W1, W2 = p.omega_c1 ** 2, p.omega_c2 ** 2
    rate = -p.c_m2 * p.c_a1 * p.c_d2 * w2 * math.sin(m2)              # M_dot
    kp11, kp12 = cm11 * D1 - 2.0 * rate, cm12 * D2 - rate             # Eq. 19
    kp21, kp22 = cm12 * D1 - rate, cm22 * D2 - 0.0
    ki11, ki12, ki21, ki22 = cm11 * W1, cm12 * W2, cm12 * W1, cm22 * W2   # Eq. 20
    ck = p.c_m2 * p.c_a1 * p.c_d2 * math.sin(m2)
    ch11, ch12 = p.c_b1 - 2.0 * ck * w2, p.c_b12 - ck * w2            # Eq. 11
    ch21, ch22 = ck * w1, p.c_b2
    computed1 = (cm11 * dd1 + cm12 * dd2) + (ch11 * w1 + ch12 * w2)   # Eq. 15
    computed2 = (cm12 * dd1 + cm22 * dd2) + (ch21 * w1 + ch22 * w2)
    tau1 = computed1 + (kp11 * e1 + kp12 * e2) + (ki11 * i1 + ki12 * i2)
    tau2 = computed2 + (kp21 * e1 + kp22 * e2) + (ki21 * i1 + ki22 * i2)
    # arm (Eq. 9 solved), true state, control torque plus disturbance
    c2 = math.cos(theta2)
    am22 = p.m2 * p.d2 ** 2 + p.Ic2
    am12 = p.m2 * p.d2 * (p.d2 + p.a1 * c2) + p.Ic2
    am11 = (p.m1 * p.d1 ** 2 + p.m2 * (p.a1 ** 2 + p.d2 ** 2 + 2.0 * p.a1 * p.d2 * c2)
            + p.Ic1 + p.Ic2)
    k = p.m2 * p.a1 * p.d2 * math.sin(theta2)
    rhs1 = (tau1 + held[0]) - ((p.b1 - 2.0 * k * w2) * w1 + (p.b12 - k * w2) * w2)
    rhs2 = (tau2 + held[1]) - ((k * w1) * w1 + p.b2 * w2)
    adet = am11 * am22 - am12 * am12
    acc1 = (am22 * rhs1 - am12 * rhs2) / adet
    acc2 = (am11 * rhs2 - am12 * rhs1) / adet
    return (w1, w2, acc1, acc2, cmd1 - w1, cmd2 - w2,
            (cmd1 - z1) / p.tau_f, (cmd2 - z2) / p.tau_f)


@njit(cache=True)
def _term(m, s, a, k0, k1, k2, k3, k4, k5):
    """sum_{j < s} a[j] k_j[m], accumulated from 0.0 in j order (as the simulator)."""
    acc = 0.0 + a[0] * k0[m]
    if s > 1:
        acc += a[1] * k1[m]
    if s > 2:
        acc += a[2] * k2[m]
    if s > 3:
        acc += a[3] * k3[m]
    if s > 4:
        acc += a[4] * k4[m]
    if s > 5:
        acc += a[5] * k5[m]
    return acc


@njit(cache=True)
def _stage(x, h, s, a, k0, k1, k2, k3, k4, k5):
    """x + h * sum_{j < s} a[j] k_j, an 8-tuple."""
    return (x[0] + h * _term(0, s, a, k0, k1, k2, k3, k4, k5),
            x[1] + h * _term(1, s, a, k0, k1, k2, k3, k4, k5),
            x[2] + h * _term(2, s, a, k0, k1, k2, k3, k4, k5),
            x[3] + h * _term(3, s, a, k0, k1, k2, k3, k4, k5),
            x[4] + h * _term(4, s, a, k0, k1, k2, k3, k4, k5),
            x[5] + h * _term(5, s, a, k0, k1, k2, k3, k4, k5),
            x[6] + h * _term(6, s, a, k0, k1, k2, k3, k4, k5),
            x[7] + h * _term(7, s, a, k0, k1, k2, k3, k4, k5))


@njit(cache=True)
def _dense(m, x, h, fraction, k0, k2, k3, k4, k5, k6):
    """State element m at t + fraction * h on Shampine's continuous extension (the
    stage k1 has zero weights in P)."""
    q = 0.0
    power = 1.0
    for col in range(4):
        power *= fraction
        weight = (k0[m] * _P[0][col] + k2[m] * _P[2][col] + k3[m] * _P[3][col]
                  + k4[m] * _P[4][col] + k5[m] * _P[5][col] + k6[m] * _P[6][col])
        q += weight * power
    return x[m] + h * q


@njit(cache=True)
def fused_run(p):
    """Run the engagement with parameters `p` (:data:`FusedParameters`).

    Returns
    -------
    tuple of 13 numbers
        ``(status, stop_time, rows, vP_max, miss_distance, theta1_min, theta1_max,
        theta2_min, theta2_max, theta1_dot_min, theta1_dot_max, theta2_dot_min,
        theta2_dot_max)``: status as in :data:`STATUS`, times in s, speeds in m/s,
        angles in rad, joint speeds in rad/s, over the rows the simulator would log (the
        step starts and the located catch); ``rows`` is their count.
    """
    h = p.h
    t_stop = p.stop_time
    ratio = t_stop / h
    n_last = int(math.ceil(ratio - 1e-9))
    if n_last < 1:
        n_last = 1
    n_hold = n_last + 1 if abs(ratio - n_last) <= 1e-9 else n_last
    x = (p.theta1_0, p.theta2_0, p.theta1_dot0, p.theta2_dot0, 0.0, 0.0, p.z1_0, p.z2_0)
    dist1, dist2 = _uniform_pair(p.dist_seed, 0, p.dist_low, p.dist_high)
    noise1, noise2 = _uniform_pair(p.noise_seed, 0, p.noise_low, p.noise_high)
    big = 1e300
    vmax, miss = -big, big
    th1lo, th1hi, th2lo, th2hi = big, -big, big, -big
    w1lo, w1hi, w2lo, w2hi = big, -big, big, -big
    status, rows, t = 0, 0, 0.0
    k0 = x
    have_k0 = False
    dist_steps, noise_steps = int(p.dist_steps), int(p.noise_steps)
    for n in range(n_last + 1):
        t = min(n * h, t_stop)
        if n < n_hold:
            if n % dist_steps == 0:
                dist1, dist2 = _uniform_pair(p.dist_seed, sample_index(t, p.dist_period),
                                             p.dist_low, p.dist_high)
                have_k0 = False
            if n % noise_steps == 0:
                noise1, noise2 = _uniform_pair(p.noise_seed,
                                               sample_index(t, p.noise_period),
                                               p.noise_low, p.noise_high)
                have_k0 = False
        held = (dist1, dist2, noise1, noise2)
        # the row at t: extremes of the logged signals
        rng = _range(t, x[0], x[1], p)
        vmax = max(vmax, _tip_speed(x[0], x[1], x[2], x[3], p.tip_a1, p.tip_a2))
        miss = min(miss, rng)
        th1lo, th1hi = min(th1lo, x[0]), max(th1hi, x[0])
        th2lo, th2hi = min(th2lo, x[1]), max(th2hi, x[1])
        w1lo, w1hi = min(w1lo, x[2]), max(w1hi, x[2])
        w2lo, w2hi = min(w2lo, x[3]), max(w2hi, x[3])
        rows += 1
        finite = np.isfinite(rng)
        for m in range(8):
            finite = finite and np.isfinite(x[m])
        if not finite:
            status = 3
            break
        if t >= p.after and rng - p.tolerance <= 0.0:
            status = 1
            break
        if n == n_last:
            break
        hh = h if n + 1 < n_last else min(h, t_stop - t)
        if not have_k0:
            k0 = _derivatives(t, x, held, p)
        xs = _stage(x, hh, 1, _A1, k0, k0, k0, k0, k0, k0)
        k1 = _derivatives(t + _C1 * hh, xs, held, p)
        xs = _stage(x, hh, 2, _A2, k0, k1, k0, k0, k0, k0)
        k2 = _derivatives(t + _C2 * hh, xs, held, p)
        xs = _stage(x, hh, 3, _A3, k0, k1, k2, k0, k0, k0)
        k3 = _derivatives(t + _C3 * hh, xs, held, p)
        xs = _stage(x, hh, 4, _A4, k0, k1, k2, k3, k0, k0)
        k4 = _derivatives(t + _C4 * hh, xs, held, p)
        xs = _stage(x, hh, 5, _A5, k0, k1, k2, k3, k4, k0)
        k5 = _derivatives(t + _C5 * hh, xs, held, p)
        x_new = _stage(x, hh, 6, _A6, k0, k1, k2, k3, k4, k5)   # FSAL: the 5th-order step
        k6 = _derivatives(t + _C6 * hh, x_new, held, p)
        if t + hh >= p.after:
            end = _range(t + hh, x_new[0], x_new[1], p) - p.tolerance
            if np.isfinite(end) and end <= 0.0:
                # the catch is inside this step: locate it on the dense output
                lo = max(t, p.after)
                hi = t + hh
                f_lo = lo - t
                g_lo = _range(lo, _dense(0, x, hh, f_lo / hh, k0, k2, k3, k4, k5, k6),
                              _dense(1, x, hh, f_lo / hh, k0, k2, k3, k4, k5, k6),
                              p) - p.tolerance
                if lo >= hi or g_lo <= 0.0:
                    t_hit = lo if lo < hi else hi
                else:
                    while hi - lo > _EVENT_XTOL:
                        mid = 0.5 * (lo + hi)
                        if mid <= lo or mid >= hi:
                            break
                        f = (mid - t) / hh
                        g = _range(mid, _dense(0, x, hh, f, k0, k2, k3, k4, k5, k6),
                                   _dense(1, x, hh, f, k0, k2, k3, k4, k5, k6),
                                   p) - p.tolerance
                        if g <= 0.0:
                            hi = mid
                        else:
                            lo = mid
                    t_hit = hi
                if t_hit == t + hh:
                    e = x_new
                else:
                    f = (t_hit - t) / hh
                    e = (_dense(0, x, hh, f, k0, k2, k3, k4, k5, k6),
                         _dense(1, x, hh, f, k0, k2, k3, k4, k5, k6),
                         _dense(2, x, hh, f, k0, k2, k3, k4, k5, k6),
                         _dense(3, x, hh, f, k0, k2, k3, k4, k5, k6),
                         0.0, 0.0, 0.0, 0.0)
                vmax = max(vmax, _tip_speed(e[0], e[1], e[2], e[3], p.tip_a1, p.tip_a2))
                miss = min(miss, _range(t_hit, e[0], e[1], p))
                th1lo, th1hi = min(th1lo, e[0]), max(th1hi, e[0])
                th2lo, th2hi = min(th2lo, e[1]), max(th2hi, e[1])
                w1lo, w1hi = min(w1lo, e[2]), max(w1hi, e[2])
                w2lo, w2hi = min(w2lo, e[3]), max(w2hi, e[3])
                rows += 1
                t = t_hit
                status = 2
                break
        k0 = k6
        have_k0 = True
        x = x_new
    return (status, t, rows, vmax, miss, th1lo, th1hi, th2lo, th2hi,
            w1lo, w1hi, w2lo, w2hi)


def _as_floats(p: FusedParameters) -> FusedParameters:
    return FusedParameters(*(float(v) for v in p))


def run_fused(p: FusedParameters) -> dict:
    """:func:`fused_run` with its answer named as
    :func:`beltsync.analysis.engagement.engagement_metrics` names it.

    Returns
    -------
    dict
        ``stop_reason``, ``stop_time`` (s), ``rows``, ``caught``, ``engagement_time_s``
        (or None), ``miss_distance_m``, ``vP_max_m_s`` and the eight joint extremes of
        Table 3 (angles in degrees, unwrapped; speeds in rad/s).
    """
    out = fused_run(_as_floats(p))
    status = int(out[0])
    caught = status in (1, 2)
    names = ("theta1_min_deg", "theta1_max_deg", "theta2_min_deg", "theta2_max_deg")
    result = {"stop_reason": STATUS[status], "stop_time": float(out[1]),
              "rows": int(out[2]), "caught": caught,
              "engagement_time_s": float(out[1]) if caught else None,
              "miss_distance_m": float(out[4]), "vP_max_m_s": float(out[3])}
    for name, value in zip(names, out[5:9]):
        result[name] = math.degrees(value)
    for name, value in zip(("dtheta1_min_rad_s", "dtheta1_max_rad_s", "dtheta2_min_rad_s",
                            "dtheta2_max_rad_s"), out[9:13]):
        result[name] = float(value)
    return result


def bench_kernel(model, stop_time: float | None = None):
    """``run()``: :func:`run_fused` on `model`'s parameters (to `stop_time`, s, if
    given): the engagement's kernel of ``beltsync bench``, given to the toolbox
    through the extension point ``beltsync.bench``
    (:func:`beltsync.bench.run.fused_kernel`)."""
    params = parameters_from_model(model, stop_time=stop_time)
    return lambda: run_fused(params)


heal_cache(sys.modules[__name__], OWN_KERNELS)   # a stale cache entry is compiled again
