block: guidance
description: >
  Linear homing guidance (Sections 7-9): the tip state from the measured joints
  (Eqs. 2-4, 23), the engagement geometry with the slot (Eq. 25), the start-up ramp to
  the initial engagement speed v_Pe, the LHG law (Eqs. 26-28), and the motors' joint
  speed limit of +-max_joint_speed rad/s.
parameters:
  a1: 1.25                # m
  a2: 1.25                # m
  v_Pe: 1.0               # m/s, initial engagement speed (not given by the paper)
  ramp_time: 0.1          # s, start-up ramp (Section 9)
  max_joint_speed: 20     # rad/s, DC motor limit (Section 9)
  no_solution: clip       # what Eq. 26 does without a solution: clip or pursuit
inputs:
  theta: [tip.theta, lhg.theta]
  theta_dot: [tip.theta_dot]
  slot_position: [geometry.slot_position]
  slot_velocity: [geometry.slot_velocity]
  slot_speed: [lhg.slot_speed]
  slot_heading: [lhg.slot_heading]
outputs:
  theta_dot_cmd: limit.y          # rad/s, commanded joint speeds
  range: geometry.range           # m, tip to slot
  los_angle: geometry.los_angle   # rad
  range_rate: geometry.range_rate # m/s
  heading_cmd: lhg.heading_cmd    # rad
  no_solution: lhg.no_solution    # 1 when Eq. 26 had no solution
  tip_position: tip.position      # m, from the measured joints
  tip_speed: tip.speed            # m/s, from the measured joints
blocks:
  tip: {type: tip_kinematics, a1: a1, a2: a2}
  geometry: {type: engagement_geometry}
  startup: {type: startup_ramp, ramp_time: ramp_time, v_Pe: v_Pe}
  lhg: {type: lhg_guidance, a1: a1, a2: a2, no_solution: no_solution}
  limit: {type: saturation, lower: -max_joint_speed, upper: max_joint_speed, size: 2}
wires:
  - tip.position -> geometry.tip_position
  - tip.velocity -> geometry.tip_velocity
  - tip.speed -> startup.tip_speed
  - startup.law_speed -> lhg.tip_speed
  - geometry.los_angle -> lhg.los_angle
  - lhg.theta_dot_cmd -> startup.guidance_cmd
  - startup.theta_dot_cmd -> limit.u
