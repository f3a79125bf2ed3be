diagram: algebraic_loop
description: >
  A first-order lag whose error feeds back on itself through a gain, an algebraic loop
  solved by Newton's method: e = r - x - a e, dx/dt = e. Solved, e = (r - x) / (1 + a),
  so x(t) = r (1 - exp(-t / (1 + a))) and e(t) = r exp(-t / (1 + a)) / (1 + a); with
  a = 3 the time constant is 4 s.
parameters:
  a: 3           # -, gain of the algebraic feedback
  r: 1           # -, reference step
blocks:
  reference: {type: step, step_time: 0, final: r}
  error: {type: sum, signs: "+--"}       # e = r - x - a e
  feedback: {type: gain, K: a}
  plant: {type: integrator}
wires:
  - reference.y -> error.u1
  - plant.y -> error.u2
  - feedback.y -> error.u3
  - error.y -> feedback.u
  - error.y -> plant.u
algebraic_loops:
  - signal: error.y         # torn here: feedback reads the guess, error gives F(guess)
    tolerance: 1e-12        # the default: |F(z) - z| <= 1e-12 (1 + |z|)
    max_iterations: 50      # the default
solver: {method: ode5, step: 1e-3, stop_time: 8}
log: [plant.y, error.y, feedback.y]
