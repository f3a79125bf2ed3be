diagram: mass_spring_damper
description: >
  Mass-spring-damper under PID position control with a noisy position sensor:
  m x'' + c x' + k x = F, the PID (derivative filtered) acting on the measured error.
  Sensor noise is uniform in +-noise (m), held for sample_time (s), seeded.
parameters:
  m: 1           # kg
  c: 10          # N*s/m
  k: 20          # N/m
  kp: 350        # N/m
  ki: 300        # N/(m*s)
  kd: 50         # N*s/m
  tf: 0.01       # s, derivative filter
  x_ref: 1       # m, position step
  noise: 1.0e-3  # m, sensor noise half-width
  sample_time: 1.0e-3   # s
seed: 7
blocks:
  reference: {type: step, step_time: 0, final: x_ref}
  error: {type: sum, signs: "+-"}
  pid: {type: pid, kp: kp, ki: ki, kd: kd, tf: tf}
  plant: {type: transfer_function, num: [1], den: [m, c, k]}
  sensor_noise: {type: uniform_noise, low: -noise, high: noise, seed: seed, sample_time: sample_time}
  sensor: {type: sum, signs: "++"}
wires:
  - reference.y -> error.u1
  - sensor.y -> error.u2
  - error.y -> pid.u
  - pid.y -> plant.u
  - plant.y -> sensor.u1
  - sensor_noise.y -> sensor.u2
outputs:
  position: plant.y
solver: {method: ode5, step: 1.0e-4, stop_time: 2}
log:
  position: plant.y
  measured: sensor.y
  force: pid.y
