diagram: dc_motor
description: >
  DC motor speed loop: a PI controller drives a saturating amplifier feeding an
  armature-controlled DC motor (J w' = K i - b w, L i' = V - R i - K w). Values of the
  classic textbook motor (J = 0.01 kg*m^2, b = 0.1 N*m*s, K = 0.01 N*m/A, R = 1 Ohm,
  L = 0.5 H); with a 24 V amplifier the 1 rad/s speed step saturates it at first.
parameters:
  J: 0.01        # kg*m^2, rotor inertia
  b: 0.1         # N*m*s, viscous friction
  K: 0.01        # N*m/A = V*s/rad, torque and back-emf constant
  R: 1           # Ohm
  L: 0.5         # H
  kp: 100        # V/(rad/s)
  ki: 200        # V/rad
  v_max: 24      # V, amplifier limit
  w_ref: 1       # rad/s, speed step
blocks:
  reference: {type: step, step_time: 0, final: w_ref}
  error: {type: sum, signs: "+-"}
  pi: {type: pid, kp: kp, ki: ki, kd: 0}
  amplifier: {type: saturation, lower: -v_max, upper: v_max}
  motor:
    type: state_space           # states: speed w (rad/s), current i (A)
    A: [[-b/J, K/J], [-K/L, -R/L]]
    B: [[0], [1/L]]
    C: [[1, 0]]
    D: 0
wires:
  - reference.y -> error.u1
  - motor.y -> error.u2
  - error.y -> pi.u
  - pi.y -> amplifier.u
  - amplifier.y -> motor.u
outputs:
  speed: motor.y
solver: {method: ode5, step: 1.0e-3, stop_time: 3}
log:
  speed: motor.y
  voltage: amplifier.y
  command: pi.y
