tune: joint_speed_loop_tuning
description: >
  The paper's joint-speed loops (Table 1: omega_c = 62.832 rad/s, zeta_c = 0.707, the
  same for both joints) retuned for a lower peak joint torque over the five
  engagement configurations (the reconstructed Table 2) and ten noise seeds each, at
  the same catch accuracy: every one of the 50 engagements must catch (the closest
  approach within the 1 cm catch tolerance). The objective is the worst peak |tau|
  over the 50 runs; the search starts from Table 1's values.
diagram: ../diagrams/engagement.yaml
parameters:
  controller.omega_c: {initial: 62.83185307179586, lower: 15, upper: 250, scale: log}
  controller.zeta_c: {initial: 0.707, lower: 0.3, upper: 3.0, scale: log}
objective:
  - {peak: tau}
constraints:
  - {name: catch, engagement: caught, lower: 1}
robust:
  combine: worst
  scenarios:
    - {name: conf 1, set: {x_P0: -0.5, y_P0: -0.5, v_belt: 0.5, v_Pe: 4.25}}
    - {name: conf 2, set: {x_P0: -0.5, y_P0: -0.5, v_belt: 1.0, v_Pe: 3.0}}
    - {name: conf 3, set: {x_P0: -0.5, y_P0: -0.5, v_belt: 1.0, v_Pe: 4.25}}
    - {name: conf 4, set: {x_P0: -1.0, y_P0: -0.5, v_belt: 0.75, v_Pe: 3.0}}
    - {name: conf 5, set: {x_P0: -1.0, y_P0: -0.5, v_belt: 2.5, v_Pe: 1.25}}
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
optimizer: {method: nelder-mead, max_evaluations: 80, tolerance: 1.0e-3}
