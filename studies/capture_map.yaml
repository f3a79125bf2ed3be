study: capture_map
title: "Capture map: every guidance law over the workspace at configuration 2's v_Pe"
description: >
  The paper's engagement (diagrams/engagement.yaml: noise seed 1, ODE5 at 1e-4 s, catch
  within 0.01 m, 2 s to catch) under each guidance law, from every cell centre of a
  40 x 40 grid over the square of side 2 (a1 + a2) around the arm's base, belt at 0.5,
  1.5 and 2.5 m/s, v_Pe as Table 2 gives it for configuration 2 (3.0 m/s). The 336
  cells out of the arm's reach are rows whose run the diagram refuses (stop reason
  error). 19,200 runs; a map group of studies/capture.yaml. Run it alone with
  `beltsync sweep studies/capture_map.yaml --out reports/capture/capture_map` (on
  Dask: `--scheduler dask [--address ADDR]`, docs/scaling.md).
sweep:
  diagram:                     # the law: the engagement with its guidance block's type
    lhg: ../diagrams/engagement.yaml                  # (beltsync_assembly_line.capture.laws.LAWS)
    pursuit:
      file: ../diagrams/engagement.yaml
      blocks: {guidance: {type: guidance_pursuit}}
    pn:
      file: ../diagrams/engagement.yaml
      blocks: {guidance: {type: guidance_pn}}
    soft:
      file: ../diagrams/engagement.yaml
      blocks: {guidance: {type: guidance_soft, catch_range: catch_tolerance}}
  grid:
    v_Pe: {scenarios: ../diagrams/scenarios.yaml, conf: [2]}   # m/s, Table 2
    v_belt: [0.5, 1.5, 2.5]                                     # m/s
    y_P0: {from: -2.4375, to: 2.4375, count: 40}                # m, cell centres
    x_P0: {from: -2.4375, to: 2.4375, count: 40}                # (cells of 0.125 m)
  seeds: [1]
  chunk: 16
  metrics: [table3, engagement]
