scenarios: table2
description: >
  The paper's five engagement configurations (its lost Table 2), reconstructed. The text
  fixes the start points and two belt speeds; everything else marked "reconstructed"
  was chosen on the mean over 20 noise seeds (2-21) of the Table 3 cells within
  tolerance (beltsync reproduce --study select; its output is in docs/reproduction.md),
  with one set of modelling choices for all five (those of diagrams/engagement.yaml,
  among them the feedforward filter tau_f = 3 ms, chosen with this Table 2 on seeds
  that played no part in the choice: beltsync reproduce --study feedforward).
diagram: engagement.yaml
seed: 1
configurations:
  - conf: 1
    parameters: {x_P0: -0.5, y_P0: -0.5, v_belt: 0.5, v_Pe: 4.25}
    reconstructed: [v_Pe]
    evidence: >
      Start point and belt speed: Figure 9's caption. theta1 minimum of Table 3 = the
      elbow-up posture of (-0.5, -0.5) m (docs/paper.md, "Facts that follow from the
      text"). v_Pe (reconstructed): best seed mean, 9.00 of 10 cells on every seed.
    figures: [9, 10, 11, 12, 13]
  - conf: 2
    parameters: {x_P0: -0.5, y_P0: -0.5, v_belt: 1.0, v_Pe: 3.0}
    reconstructed: [v_Pe]
    evidence: >
      Start point: Table 3's theta1 minimum. Belt speed 1.0 m/s: Figure 14's caption
      names this start point at 1.0 m/s, and the seed-mean study puts configuration 2
      there. v_Pe (reconstructed): best seed mean, 9.00 of 10 on every seed.
    figures: [14]
  - conf: 3
    parameters: {x_P0: -0.5, y_P0: -0.5, v_belt: 1.0, v_Pe: 4.25}
    reconstructed: [v_belt, v_Pe]
    evidence: >
      Start point: Table 3's theta1 minimum. Belt speed and v_Pe (reconstructed): best
      seed mean, 9.00 of 10 on every seed (0.75 m/s at v_Pe 3.5 ties; 1.0 m/s has the
      smaller deviation).
  - conf: 4
    parameters: {x_P0: -1.0, y_P0: -0.5, v_belt: 0.75, v_Pe: 3.0}
    reconstructed: [v_belt, v_Pe]
    evidence: >
      Start point: Table 3's theta1 minimum (-90 deg). Belt speed and v_Pe
      (reconstructed): best seed mean, 8.10 of 10 (8 to 9).
  - conf: 5
    parameters: {x_P0: -1.0, y_P0: -0.5, v_belt: 2.5, v_Pe: 1.25}
    reconstructed: [v_Pe]
    evidence: >
      Start point: Table 3's theta1 start of -90 deg. Belt speed 2.5 m/s: Figure 15's
      caption (the only start point and speed left for configuration 5, and its long
      clockwise swing of joint 1 needs a belt faster than the tip's start speed, so that
      Eq. 26 first has no solution). v_Pe (reconstructed): best seed mean, 7.05 of 10
      (4 to 9); the most noise-sensitive configuration.
    figures: [15]
