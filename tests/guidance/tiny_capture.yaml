study: tiny_capture
title: guidance laws on a tiny grid
guidance:
  laws: [lhg, soft]
  configurations: ../../diagrams/scenarios.yaml
  capture:
    grid: {x: [-2.5, 2.5], y: [-2.5, 2.5], points: 4}
    maps:
      - {laws: [lhg, soft], v_belt: [1.0], v_Pe: [3.0]}
    limits:
      law: lhg
      points: [[-0.5, -0.5]]
      v_Pe: [4.25]
      v_belt: {from: 0.5, to: 1.0, step: 0.5}
    seed: 1
    out: tiny_out
include: [laws, capture, claim]
