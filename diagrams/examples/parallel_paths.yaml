diagram: parallel_paths
description: >
  A system built from transfer-function and state-space blocks: G1 = 2/(s + 2) in series
  with a lightly damped second-order state-space block G2, in parallel with
  G3 = (s + 1)/(s^2 + 2 s + 5); the two paths are summed. Equals python-control's
  parallel(series(G1, G2), G3).
parameters:
  wn: 3          # rad/s, G2's natural frequency
  zeta: 0.2      # G2's damping
blocks:
  input: {type: step, step_time: 0, final: 1}
  g1: {type: transfer_function, num: [2], den: [1, 2]}
  g2:
    type: state_space
    A: [[0, 1], [-wn**2, -2*zeta*wn]]
    B: [[0], [wn**2]]
    C: [[1, 0]]
    D: 0
  g3: {type: transfer_function, num: [1, 1], den: [1, 2, 5]}
  total: {type: sum, signs: "++"}
inputs: {}
wires:
  - input.y -> g1.u
  - g1.y -> g2.u
  - input.y -> g3.u
  - g2.y -> total.u1
  - g3.y -> total.u2
outputs:
  y: total.y
solver: {method: ode5, step: 1.0e-3, stop_time: 5}
log:
  y: total.y
  series_path: g2.y
  parallel_path: g3.y
