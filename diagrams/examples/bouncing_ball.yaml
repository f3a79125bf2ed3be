diagram: bouncing_ball
description: >
  A ball dropped from rest at height h0 bounces on the floor, losing speed at each
  impact (coefficient of restitution e): dv/dt = -g, dh/dt = v with h >= 0; at each
  impact v becomes -e v. Simulink's construction: the height's integrator is limited
  below at 0 and its saturation output (-1 on the floor) resets the velocity's
  integrator on a falling edge to -e times the velocity just before the impact (its
  state output). On a variable-step solver each impact is a located zero crossing; the
  bounces come ever faster (a Zeno model: infinitely many before
  t1 (1 + 2 e / (1 - e)), t1 = sqrt(2 h0 / g)), and the run ends there, as
  "chattering" (exit status 3), when the crossings come closer than 1e-10 s apart.
parameters:
  g: 9.81        # m/s^2, gravity
  e: 0.8         # -, coefficient of restitution
  h0: 10         # m, drop height
blocks:
  gravity: {type: constant, value: -g}                    # m/s^2
  velocity:
    type: integrator                                      # m/s
    reset: falling
    initial_source: external
    state_output: true
  restitution: {type: gain, K: -e}                        # m/s, the speed after impact
  height: {type: integrator, initial: h0, lower: 0}       # m
wires:
  - gravity.y -> velocity.u
  - height.saturated -> velocity.reset
  - velocity.state -> restitution.u
  - restitution.y -> velocity.x0
  - velocity.y -> height.u
outputs:
  height: height.y
solver: {method: RK45, step: 0.01, stop_time: 20, rtol: 1e-10, atol: 1e-12}
log:
  height: height.y
  velocity: velocity.y
