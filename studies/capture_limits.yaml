study: capture_limits
title: "Up to which belt speed LHG catches from the paper's start points"
description: >
  The paper's law (LHG) from its two start points ((-0.5, -0.5) m: configurations 1-3;
  (-1.0, -0.5) m: configurations 4-5), at every v_Pe of Table 2 (read from
  diagrams/scenarios.yaml), on a ladder of belt speeds from 0.25 to 8 m/s in steps of
  0.25 m/s: 64 runs per distinct v_Pe (192 with the three of today's Table 2), the
  limits part of studies/capture.yaml.
sweep:
  diagram:
    lhg: ../diagrams/engagement.yaml
  grid:
    x_P0: [-0.5, -1.0]                                  # m, with y_P0: the two start points
    y_P0: [-0.5]
    v_Pe: {scenarios: ../diagrams/scenarios.yaml}       # m/s, all of Table 2
    v_belt: {from: 0.25, to: 8.0, step: 0.25}           # m/s
  seeds: [1]
  chunk: 16
  metrics: [table3, engagement]
