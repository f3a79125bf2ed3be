"""The parameters of the hand-fused engagement kernel, read from a model of
``diagrams/engagement.yaml`` (:mod:`beltsync_assembly_line.bench.fused_engagement`).

The fused kernel takes every value as one flat tuple of floats; this module fills it
from the resolved blocks of the diagram (any configuration, seed or override), and
refuses models whose structure or modelling choices the kernel does not implement.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

__all__ = ["FusedParameters", "parameters_from_model"]

#: The run's parameters, every one a float (numba then passes them as one tuple).
FusedParameters = namedtuple("FusedParameters", (
    # arm (two_link_arm): Table 1, friction coupling h12's b2 term (b2 or 0), start state
    "a1 a2 d1 d2 m1 m2 Ic1 Ic2 b1 b2 b12 theta1_0 theta2_0 theta1_dot0 theta2_dot0 "
    # true tip kinematics (the catch) and the guidance's tip kinematics and LHG
    "tip_a1 tip_a2 g_a1 g_a2 "
    # controller (computed_torque_pi): its model copy, bandwidths, filter, start state
    "c_a1 c_d1 c_d2 c_m1 c_m2 c_Ic1 c_Ic2 c_b1 c_b2 c_b12 omega_c1 omega_c2 zeta_c1 "
    "zeta_c2 tau_f feedforward z1_0 z2_0 "
    # belt, start-up ramp, LHG, joint speed limit
    "L rho d v_S s0 v_Pe ramp_time mu pursuit lower upper "
    # noise streams: half-open range, seed, period in steps, period in s
    "dist_low dist_high dist_seed dist_steps dist_period "
    "noise_low noise_high noise_seed noise_steps noise_period "
    # run: step, stop time, catch tolerance, arming time, zero range of the catch
    "h stop_time tolerance after"))

def _leaf_params(model):
    from beltsync.diagram.flatten import flatten
    return {leaf.path: (leaf.block.type.type_name, leaf.block.params, leaf.block)
            for leaf in flatten(model).leaves}


def _scalar(value) -> float:
    array = np.asarray(value, dtype=float)
    if array.size != 1:
        raise ValueError(f"expected one number, got {array.tolist()!r}")
    return float(array.reshape(-1)[0])


def parameters_from_model(model, step: float | None = None,
                          stop_time: float | None = None) -> FusedParameters:
    """The :data:`FusedParameters` of a model of ``diagrams/engagement.yaml`` (any
    parameter values: another configuration, seed, belt speed).

    Raises
    ------
    ValueError
        If the model is not that diagram's structure or uses a choice the fused kernel
        does not implement (sampled gain updates, a stop condition on another signal).
    """
    leaves = _leaf_params(model)
    expected = {"manipulator.arm": "two_link_arm", "manipulator.disturbance": "uniform_noise",
                "manipulator.noise": "uniform_noise", "manipulator.angle_sensor": "sum",
                "belt.belt": "belt", "guidance.tip": "tip_kinematics",
                "guidance.geometry": "engagement_geometry",
                "guidance.startup": "startup_ramp", "guidance.lhg": "lhg_guidance",
                "guidance.limit": "saturation", "controller.pi": "computed_torque_pi",
                "tip": "tip_kinematics", "catch": "engagement_geometry"}
    found = {path: kind for path, (kind, _, _) in leaves.items()}
    if found != expected:
        raise ValueError("the fused kernel implements diagrams/engagement.yaml only; "
                         f"this model's blocks are {sorted(found)}")
    arm = leaves["manipulator.arm"][1]
    pi = leaves["controller.pi"][1]
    lhg = leaves["guidance.lhg"][1]
    gtip = leaves["guidance.tip"][1]
    tip = leaves["tip"][1]
    belt = leaves["belt.belt"][1]
    ramp = leaves["guidance.startup"][1]
    limit = leaves["guidance.limit"][1]
    dist = leaves["manipulator.disturbance"][1]
    noise = leaves["manipulator.noise"][1]
    if pi.gain_update_period != 0:
        raise ValueError("the fused kernel recomputes the gains continuously "
                         "(gain_update_period 0)")
    if (lhg.a1, lhg.a2) != (gtip.a1, gtip.a2):
        raise ValueError("the fused kernel shares the guidance's tip and LHG link lengths")
    if list(leaves["manipulator.angle_sensor"][1].factors) != [1.0, 1.0]:
        raise ValueError("the fused kernel's angle sensor is theta + noise")
    stop = model.stop
    if stop is None or stop.signal.text != "catch.range" or stop.direction != "below":
        raise ValueError("the fused kernel stops on catch.range below a tolerance")
    h = float(step if step is not None else model.solver.step)
    t_stop = float(stop_time if stop_time is not None else model.solver.stop_time)
    if model.solver.method != "ode5":
        raise ValueError("the fused kernel integrates with ode5")
    steps = {}
    for name, source in (("dist", dist), ("noise", noise)):
        whole = int(round(source.sample_time / h))
        if whole < 1 or not math.isclose(source.sample_time / h, whole, rel_tol=1e-9):
            raise ValueError(f"{name} sample time is not a whole number of steps")
        steps[name] = whole

    def b12(p):
        return p.b2 if p.friction == "paper" else 0.0

    return FusedParameters(
        a1=arm.a1, a2=arm.a2, d1=arm.d1, d2=arm.d2, m1=arm.m1, m2=arm.m2, Ic1=arm.Ic1,
        Ic2=arm.Ic2, b1=arm.b1, b2=arm.b2, b12=b12(arm),
        theta1_0=float(arm.theta0[0]), theta2_0=float(arm.theta0[1]),
        theta1_dot0=float(arm.theta_dot0[0]), theta2_dot0=float(arm.theta_dot0[1]),
        tip_a1=tip.a1, tip_a2=tip.a2, g_a1=gtip.a1, g_a2=gtip.a2,
        c_a1=pi.a1, c_d1=pi.d1, c_d2=pi.d2, c_m1=pi.m1, c_m2=pi.m2, c_Ic1=pi.Ic1,
        c_Ic2=pi.Ic2, c_b1=pi.b1, c_b2=pi.b2, c_b12=b12(pi), omega_c1=pi.omega_c1,
        omega_c2=pi.omega_c2, zeta_c1=pi.zeta_c1, zeta_c2=pi.zeta_c2,
        tau_f=pi.derivative_time_constant, feedforward=1.0 if pi.feedforward else 0.0,
        z1_0=float(pi.command_filter0[0]), z2_0=float(pi.command_filter0[1]),
        L=belt.L, rho=belt.rho, d=belt.d, v_S=belt.speed, s0=belt.start,
        v_Pe=ramp.v_Pe, ramp_time=ramp.ramp_time, mu=lhg.singular_tolerance,
        pursuit=1.0 if lhg.no_solution == "pursuit" else 0.0,
        lower=_scalar(limit.lower), upper=_scalar(limit.upper),
        dist_low=_scalar(dist.low), dist_high=_scalar(dist.high), dist_seed=dist.seed,
        dist_steps=steps["dist"], dist_period=dist.sample_time,
        noise_low=_scalar(noise.low), noise_high=_scalar(noise.high),
        noise_seed=noise.seed, noise_steps=steps["noise"],
        noise_period=noise.sample_time,
        h=h, stop_time=t_stop, tolerance=stop.threshold, after=stop.after,
    )


