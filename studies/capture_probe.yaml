study: capture_probe
title: "A small capture map, to measure what a run of the maps costs"
description: >
  The capture map of studies/capture_map.yaml at a quarter of its resolution: LHG and
  the soft catch (the quickest and the slowest law to catch), a 20 x 20 grid of cell
  centres, the belt at 1.5 m/s, configuration 2's v_Pe: 800 runs (the 84 cells per law out of
  reach are rows that fail at load). docs/scaling.md scales its measured cost per run to
  a 10^6-run capture map. Run it with `beltsync sweep studies/capture_probe.yaml`
  (`--scheduler dask` for a LocalCluster).
sweep:
  diagram:
    lhg: ../diagrams/engagement.yaml
    soft:
      file: ../diagrams/engagement.yaml
      blocks: {guidance: {type: guidance_soft, catch_range: catch_tolerance}}
  grid:
    v_Pe: {scenarios: ../diagrams/scenarios.yaml, conf: [2]}   # m/s, Table 2
    v_belt: [1.5]                                               # m/s
    y_P0: {from: -2.375, to: 2.375, count: 20}                  # m, cell centres
    x_P0: {from: -2.375, to: 2.375, count: 20}                  # (cells of 0.25 m)
  seeds: [1]
  chunk: 16
  metrics: [table3, engagement]
