study: capture_map_lhg
title: "Capture map: the paper's LHG at Table 2's smallest and largest v_Pe"
description: >
  The capture map of studies/capture_map.yaml for the paper's law (LHG) alone, at the
  v_Pe that Table 2 gives configurations 5 and 1 (1.25 and 4.25 m/s): the extremes of
  the reconstructed table, read from diagrams/scenarios.yaml. 9,600 runs; a map group of
  studies/capture.yaml.
sweep:
  diagram:
    lhg: ../diagrams/engagement.yaml
  grid:
    v_Pe: {scenarios: ../diagrams/scenarios.yaml, conf: [5, 1]}   # m/s, Table 2
    v_belt: [0.5, 1.5, 2.5]                                        # m/s
    y_P0: {from: -2.4375, to: 2.4375, count: 40}                   # m, cell centres
    x_P0: {from: -2.4375, to: 2.4375, count: 40}
  seeds: [1]
  chunk: 16
  metrics: [table3, engagement]
