study: tiny_limits
title: a two-rung ladder
sweep:
  diagram:
    lhg: ../../diagrams/engagement.yaml
  grid:
    x_P0: [-0.5]
    y_P0: [-0.5]
    v_Pe: {scenarios: ../../diagrams/scenarios.yaml, conf: [1]}
    v_belt: {from: 0.5, to: 1.0, step: 0.5}
  seeds: [1]
  chunk: 2
  metrics: [table3, engagement]
