diagram: digital_speed_loop
description: >
  Digital PID speed loop of the textbook DC motor (as dc_motor.yaml: J w' = K i - b w,
  L i' = V - R i - K w): the speed is read by a quantized encoder, a discrete PID
  (backward Euler, 5 ms) with a 24 V output limit and clamping anti-windup computes the
  voltage command, and a rate-limited actuator (200 V/s) applies it.
parameters:
  J: 0.01        # kg*m^2, rotor inertia
  b: 0.1         # N*m*s, viscous friction
  K: 0.01        # N*m/A = V*s/rad, torque and back-emf constant
  R: 1           # Ohm
  L: 0.5         # H
  h: 1.0e-3      # s, solver step (the actuator's memory is refreshed every step)
  Ts: 5.0e-3     # s, controller sample time (5 steps)
  resolution: 0.01   # rad/s, encoder speed quantum
  kp: 100        # V/(rad/s)
  ki: 200        # V/rad
  kd: 1          # V*s^2/rad
  tf: 0.02       # s, derivative filter
  v_max: 24      # V, controller output limit
  slew: 200      # V/s, actuator rate limit
  w_ref: 1       # rad/s, speed step
blocks:
  reference: {type: step, step_time: 0, final: w_ref}
  encoder: {type: quantizer, interval: resolution}
  error: {type: sum, signs: "+-"}
  pid:
    type: discrete_pid
    kp: kp
    ki: ki
    kd: kd
    tf: tf
    method: backward_euler
    limit_output: true
    lower: -v_max
    upper: v_max
    anti_windup: clamping
    sample_time: Ts
  actuator: {type: rate_limiter, rising: slew, falling: -slew, sample_time: h}
  motor:
    type: state_space           # states: speed w (rad/s), current i (A)
    A: [[-b/J, K/J], [-K/L, -R/L]]
    B: [[0], [1/L]]
    C: [[1, 0]]
    D: 0
wires:
  - reference.y -> error.u1
  - motor.y -> encoder.u
  - encoder.y -> error.u2
  - error.y -> pid.u
  - pid.y -> actuator.u
  - actuator.y -> motor.u
outputs:
  speed: motor.y
solver: {method: ode5, step: h, stop_time: 2}
log:
  speed: motor.y
  measured: encoder.y
  command: pid.y
  voltage: actuator.y
