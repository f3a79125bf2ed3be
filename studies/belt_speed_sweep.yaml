study: belt_speed_sweep
title: "Configuration 1's catch over belt speed and noise realisation"
description: >
  The engagement of configuration 1 (tip from (-0.5, -0.5) m, v_Pe 4.25 m/s) with the
  belt from 0.5 to 2.5 m/s and five noise realisations each: does LHG still catch, how
  long does it take, how fast does the tip arrive. Run it with
  `beltsync sweep studies/belt_speed_sweep.yaml` (docs/scaling.md).
sweep:
  diagram: ../diagrams/engagement.yaml
  grid:
    v_belt: [0.5, 1.0, 1.5, 2.0, 2.5]   # m/s, the paper's range of belt speeds
  seeds: {first: 1, count: 5}           # noise realisations (the diagram's seed)
  chunk: 5
  metrics:                              # what each row measures (docs/scaling.md)
    - table3                            #   Table 3's columns
    - tau1_max_N_m: max(tau[0])         #   the largest commanded joint torques (N m)
    - tau2_max_N_m: max(tau[1])
