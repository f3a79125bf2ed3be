study: capture_maps
title: "Where the guidance laws catch the slot: capture-region maps"
description: >
  The tip's start point swept over the arm's reachable workspace: a 40 x 40 grid of
  cell centres over the square of side 2 (a1 + a2) around the base; the 1264 points
  within reach are run, the others are rows marked unreachable. Belt speeds 0.5, 1.5 and
  2.5 m/s. Every law runs with configuration 2's v_Pe (capture_map.yaml); LHG, the
  paper's law, also with configurations 5's and 1's, Table 2's smallest and largest
  (capture_map_lhg.yaml); the v_Pe values are read from diagrams/scenarios.yaml, so they
  follow Table 2. The paper's engagement otherwise unchanged: noise seed 1, ODE5 at
  1e-4 s, catch within 0.01 m, 2 s to catch. The ladder of belt speeds
  (capture_limits.yaml) finds up to which speed LHG catches from the paper's two start
  points, for each v_Pe of Table 2. Each part is a sweep (beltsync sweep);
  docs/guidance.md explains the choice of belt speeds (the CPU budget). Run it with
  python -m beltsync_assembly_line.capture studies/capture.yaml; beltsync report studies/capture.yaml
  then draws the maps from the stored tables.
guidance:
  laws: [lhg, pursuit, pn, soft]
  configurations: ../diagrams/scenarios.yaml
  capture:
    maps: [capture_map.yaml, capture_map_lhg.yaml]
    limits: capture_limits.yaml
    out: ../reports/capture
include: [capture, claim]
