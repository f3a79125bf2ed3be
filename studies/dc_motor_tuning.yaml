tune: dc_motor_tuning
description: >
  The PI speed loop of diagrams/examples/dc_motor.yaml (24 V amplifier) tuned for the
  fastest 2 % settling of the 1 rad/s speed step, with at most 5 % overshoot and a
  phase margin of at least 60 deg at the motor's speed (the loop broken there,
  linearized at rest where the amplifier is linear).
diagram: ../diagrams/examples/dc_motor.yaml
parameters:
  kp: {initial: 100, lower: 1, upper: 2000, scale: log}
  ki: {initial: 200, lower: 1, upper: 20000, scale: log}
objective:
  - {metric: settling_time, signal: speed, reference: 1}
constraints:
  - {step: speed, reference: 1, overshoot: 5}
  - {margin: phase_margin, break_at: motor.y, min: 60, set: {w_ref: 0}}   # at rest
optimizer: {method: nelder-mead, max_evaluations: 150, tolerance: 1e-4}
