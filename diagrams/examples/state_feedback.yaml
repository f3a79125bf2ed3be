diagram: state_feedback
description: >
  Static state feedback u = -K x on the double integrator (x1' = x2, x2' = u), both
  states measured, from the initial state x0. With Q = I and R = 1 the gain that
  minimizes int (x'x + u^2) dt summed over the initial states (1, 0) and (0, 1) is the
  LQR gain K = (1, sqrt(3)) (control.lqr); studies/state_feedback_tuning.yaml finds it
  by simulation.
parameters:
  k1: 0.5          # feedback gain on x1 (1/s^2)
  k2: 0.5          # feedback gain on x2 (1/s)
  x0: [1.0, 0.0]   # initial state
blocks:
  plant:
    type: state_space
    A: [[0, 1], [0, 0]]
    B: [[0], [1]]
    C: [[1, 0], [0, 1]]
    D: 0
    initial: x0
  feedback: {type: gain, K: [[-k1, -k2]]}
wires:
  - plant.y -> feedback.u
  - feedback.y -> plant.u
solver: {method: ode5, step: 0.02, stop_time: 16}
log:
  x: plant.y
  u: feedback.y
