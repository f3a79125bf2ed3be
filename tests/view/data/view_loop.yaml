diagram: view_loop
description: >
  A small loop for the view's tests: a PI controller drives a plant (a composite with
  an actuator composite inside), whose output is fed back. Not every wire is logged.
parameters:
  kp: 2
  ki: 1
  target: 1
blocks:
  reference: {type: step, step_time: 0, final: target}
  error: {type: sum, signs: "+-"}
  pi: {type: pid, kp: kp, ki: ki, kd: 0}
  plant: {type: view_plant, tau: 0.5}
  sampler: {type: zero_order_hold, sample_time: 0.05}
wires:
  - reference.y -> error.u1
  - plant.y -> error.u2
  - error.y -> pi.u
  - pi.y -> plant.u
  - plant.y -> sampler.u
outputs:
  held: sampler.y
solver: {method: ode4, step: 1.0e-2, stop_time: 2}
log:
  output: plant.y
  command: pi.y
  held: sampler.y
