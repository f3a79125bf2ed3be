study: tiny_map
title: two laws on a 4 x 4 grid
sweep:
  diagram:
    lhg: ../../diagrams/engagement.yaml
    soft:
      file: ../../diagrams/engagement.yaml
      blocks: {guidance: {type: guidance_soft, catch_range: catch_tolerance}}
  grid:
    v_Pe: {scenarios: ../../diagrams/scenarios.yaml, conf: [2]}
    v_belt: [1.0]
    y_P0: {from: -1.875, to: 1.875, count: 4}
    x_P0: {from: -1.875, to: 1.875, count: 4}
  seeds: [1]
  chunk: 5
  metrics: [table3, engagement]
