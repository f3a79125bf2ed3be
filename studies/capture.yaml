study: capture_maps
title: "Where the guidance laws catch the slot: capture-region maps"
description: >
  The tip's start point swept over the arm's reachable workspace: a 40 x 40 grid of
  cell centres over the square of side 2 (a1 + a2) around the base; the 1264 points
  within reach are run, the others are rows marked unreachable. Belt speeds 0.5, 1.5 and
  2.5 m/s. Every law runs with v_Pe = 3.0 m/s (configuration 2's); LHG, the paper's law,
  also with v_Pe 1.0 and 4.25 m/s (Table 2's extremes when the maps were run; it now has
  1.25 m/s for configuration 5). The paper's engagement
  otherwise unchanged: noise seed 1, ODE5 at 1e-4 s, catch within 0.01 m, 2 s to catch.
  The ladder of belt speeds finds up to which speed LHG catches from the paper's two
  start points, for each v_Pe of Table 2. docs/guidance.md explains the choice of belt
  speeds (the CPU budget). Run it with python -m beltsync.capture studies/capture.yaml;
  beltsync report studies/capture.yaml then draws the maps from the stored rows.
guidance:
  laws: [lhg, pursuit, pn, soft]
  configurations: ../diagrams/scenarios.yaml
  capture:
    grid: {x: [-2.5, 2.5], y: [-2.5, 2.5], points: 40}
    maps:
      - {laws: [lhg, pursuit, pn, soft], v_belt: [0.5, 1.5, 2.5], v_Pe: [3.0]}
      - {laws: [lhg], v_belt: [0.5, 1.5, 2.5], v_Pe: [1.0, 4.25]}
    limits:
      law: lhg
      points: [[-0.5, -0.5], [-1.0, -0.5]]
      v_Pe: [1.25, 3.0, 3.75, 4.0, 4.25]
      v_belt: {from: 0.25, to: 8.0, step: 0.25}
    seed: 1
    out: ../reports/capture
include: [capture, claim]
