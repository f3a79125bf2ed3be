tune: state_feedback_tuning
description: >
  The static state feedback u = -K x of diagrams/examples/state_feedback.yaml (the
  double integrator) tuned for the least int (x'x + u^2) dt, averaged over the initial
  states (1, 0) and (0, 1). The sum over the unit initial states is trace(P(K)), so the
  optimum is the LQR gain for Q = I, R = 1: K = (1, sqrt 3) = (1, 1.7321)
  (control.lqr). A check of the tuner against a known optimum; the gradient method
  takes the n + 1 points of each forward-difference gradient as one batched run.
diagram: ../diagrams/examples/state_feedback.yaml
parameters:
  k1: {initial: 0.5, lower: 0.01, upper: 20, scale: log}
  k2: {initial: 0.5, lower: 0.01, upper: 20, scale: log}
objective:
  - {integral: ise, signal: x}
  - {integral: energy, signal: u}
robust:
  combine: mean
  scenarios:
    - {name: "x0 = (1, 0)", set: {x0: "[1.0, 0.0]"}}
    - {name: "x0 = (0, 1)", set: {x0: "[0.0, 1.0]"}}
optimizer: {method: gradient, max_evaluations: 200, tolerance: 1.0e-12, step: 0.05,
            stop_time: 14}
