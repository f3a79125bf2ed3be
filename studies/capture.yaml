capture: capture_maps
description: >
  Where each guidance law catches the slot: the start point of the tip swept over the
  arm's reachable workspace (a 40 x 40 grid of cell centres over the square of side
  2 (a1 + a2); the 1256 points within reach are run, the others are rows marked
  unreachable), for the belt speeds 0.5, 1.5 and 2.5 m/s. Every law runs with v_Pe =
  3.0 m/s (configuration 2's); LHG, the paper's law, also with the other extremes of
  Table 2's v_Pe, 1.0 and 4.25 m/s. The paper's engagement otherwise unchanged: noise
  seed 1, ODE5 at 1e-4 s, catch within 0.01 m, 2 s to catch. The limits ladder finds
  up to which belt speed LHG catches from the paper's two start points, for each v_Pe
  of Table 2. docs/guidance.md explains the choice of belt speeds (CPU budget).
grid: {x: [-2.5, 2.5], y: [-2.5, 2.5], points: 40}
maps:
  - {laws: [lhg, pursuit, pn, soft], v_belt: [0.5, 1.5, 2.5], v_Pe: [3.0]}
  - {laws: [lhg], v_belt: [0.5, 1.5, 2.5], v_Pe: [1.0, 4.25]}
limits:
  law: lhg
  points: [[-0.5, -0.5], [-1.0, -0.5]]
  v_Pe: [1.0, 3.0, 3.75, 4.25]
  v_belt: {from: 0.25, to: 4.0, step: 0.25}
seed: 1
out: ../reports/capture
