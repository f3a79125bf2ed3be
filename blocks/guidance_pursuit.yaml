block: guidance_pursuit
description: >
  The guidance of blocks/guidance.yaml with pure pursuit in place of LHG: the tip's
  velocity along the line of sight, at the speed fed to the law (docs/guidance.md). Same
  ports and start-up ramp, joint speed limit of +-max_joint_speed rad/s.
parameters:
  a1: 1.25                # m
  a2: 1.25                # m
  v_Pe: 1.0               # m/s, initial engagement speed
  ramp_time: 0.1          # s, start-up ramp (Section 9)
  max_joint_speed: 20     # rad/s, DC motor limit (Section 9)
inputs:
  theta: [tip.theta, law.theta]
  theta_dot: [tip.theta_dot]
  slot_position: [geometry.slot_position]
  slot_velocity: [geometry.slot_velocity]
  slot_speed: [law.slot_speed]
  slot_heading: [law.slot_heading]
outputs:
  theta_dot_cmd: limit.y          # rad/s, commanded joint speeds
  range: geometry.range           # m, tip to slot
  los_angle: geometry.los_angle   # rad
  range_rate: geometry.range_rate # m/s
  heading_cmd: law.heading_cmd    # rad
  no_solution: law.no_solution    # 1 when the command does not close the range
  tip_position: tip.position      # m, from the measured joints
  tip_speed: tip.speed            # m/s, from the measured joints
blocks:
  tip: {type: tip_kinematics, a1: a1, a2: a2}
  geometry: {type: engagement_geometry}
  startup: {type: startup_ramp, ramp_time: ramp_time, v_Pe: v_Pe}
  law: {type: pursuit_guidance, a1: a1, a2: a2}
  limit: {type: saturation, lower: -max_joint_speed, upper: max_joint_speed, size: 2}
wires:
  - tip.position -> geometry.tip_position
  - tip.velocity -> geometry.tip_velocity
  - tip.speed -> startup.tip_speed
  - startup.law_speed -> law.tip_speed
  - geometry.los_angle -> law.los_angle
  - law.theta_dot_cmd -> startup.guidance_cmd
  - startup.theta_dot_cmd -> limit.u
