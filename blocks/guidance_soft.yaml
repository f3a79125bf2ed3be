block: guidance_soft
description: >
  The guidance of blocks/guidance.yaml with the soft catch in place of LHG: LHG's
  collision course at the speed v_Pe far from the slot, a braking profile near it, the
  slot's velocity at the catch (docs/guidance.md). Same ports and start-up ramp, joint speed limit of
  +-max_joint_speed rad/s.
parameters:
  a1: 1.25                # m
  a2: 1.25                # m
  v_Pe: 1.0               # m/s, initial engagement speed
  ramp_time: 0.1          # s, start-up ramp (Section 9)
  max_joint_speed: 20     # rad/s, DC motor limit (Section 9)
  terminal_speed: 0.02    # m/s, closing speed at catch_range
  terminal_gain: 20       # 1/s, slope of the braking profile near the slot
  deceleration: 10        # m/s^2, braking deceleration further out
  catch_range: 0.01       # m, the engagement's catch tolerance
  min_closing_speed: 1.0  # m/s, closing speed kept at least (where the profile allows)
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
  no_solution: law.no_solution    # 1 when Eq. 26 has no solution at v_Pe
  tip_position: tip.position      # m, from the measured joints
  tip_speed: tip.speed            # m/s, from the measured joints
blocks:
  tip: {type: tip_kinematics, a1: a1, a2: a2}
  geometry: {type: engagement_geometry}
  startup: {type: startup_ramp, ramp_time: ramp_time, v_Pe: v_Pe}
  law:
    type: soft_catch_guidance
    a1: a1
    a2: a2
    cruise_speed: v_Pe
    terminal_speed: terminal_speed
    terminal_gain: terminal_gain
    deceleration: deceleration
    catch_range: catch_range
    min_closing_speed: min_closing_speed
  limit: {type: saturation, lower: -max_joint_speed, upper: max_joint_speed, size: 2}
wires:
  - tip.position -> geometry.tip_position
  - tip.velocity -> geometry.tip_velocity
  - tip.speed -> startup.tip_speed
  - geometry.los_angle -> law.los_angle
  - geometry.range -> law.range
  - law.theta_dot_cmd -> startup.guidance_cmd
  - startup.theta_dot_cmd -> limit.u
