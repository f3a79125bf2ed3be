diagram: engagement
description: >
  The engagement of diagrams/engagement.yaml with the joint speed limit before the
  start-up ramp instead of after it (a variant of the sensitivity study,
  docs/reproduction.md): the LHG law's joint speed commands are clipped to
  +-max_joint_speed and then scaled by the ramp.
parameters:
  # configuration 1 (Figure 9): initial tip position and belt speed
  x_P0: -0.5                  # m
  y_P0: -0.5                  # m
  v_belt: 0.5                 # m/s
  v_Pe: 4.25                  # m/s, initial engagement speed (reconstructed: docs/reproduction.md)
  catch_tolerance: 0.01       # m, range that counts as a catch (reconstructed)
  ramp_time: 0.1              # s, start-up (Section 9)
  max_joint_speed: 20         # rad/s, DC motor limit (Section 9)
  # Table 1
  a1: 1.25
  a2: 1.25
  # elbow-up start posture from the tip position (inverse kinematics, theta2 < 0)
  theta2_0: -acos((x_P0**2 + y_P0**2 - a1**2 - a2**2) / (2*a1*a2))
  theta1_0: atan2(y_P0, x_P0) - atan2(a2*sin(theta2_0), a1 + a2*cos(theta2_0))
seed: 1
blocks:
  manipulator:
    type: manipulator
    a1: a1
    a2: a2
    theta0: [theta1_0, theta2_0]
    seed: seed
  belt: {type: moving_belt, speed: v_belt}
  controller: {type: controller, a1: a1, theta0: [theta1_0, theta2_0]}
  tip: {type: tip_kinematics, a1: a1, a2: a2}     # true tip state, for the figures
  catch: {type: engagement_geometry}               # true tip-to-slot geometry: the catch
  # the guidance composite (blocks/guidance.yaml), inlined to move its limit
  mtip: {type: tip_kinematics, a1: a1, a2: a2}     # tip state from the measured joints
  geometry: {type: engagement_geometry}
  startup: {type: startup_ramp, ramp_time: ramp_time, v_Pe: v_Pe}
  lhg: {type: lhg_guidance, a1: a1, a2: a2}
  limit: {type: saturation, lower: -max_joint_speed, upper: max_joint_speed, size: 2}
wires:
  - manipulator.theta_measured -> mtip.theta
  - manipulator.theta_measured -> lhg.theta
  - manipulator.theta_dot_measured -> mtip.theta_dot
  - mtip.position -> geometry.tip_position
  - mtip.velocity -> geometry.tip_velocity
  - belt.position -> geometry.slot_position
  - belt.velocity -> geometry.slot_velocity
  - belt.speed -> lhg.slot_speed
  - belt.heading -> lhg.slot_heading
  - geometry.los_angle -> lhg.los_angle
  - mtip.speed -> startup.tip_speed
  - lhg.theta_dot_cmd -> limit.u
  - limit.y -> startup.guidance_cmd
  - manipulator.theta_measured -> controller.theta
  - manipulator.theta_dot_measured -> controller.theta_dot
  - startup.theta_dot_cmd -> controller.theta_dot_cmd
  - controller.tau -> manipulator.tau
  - manipulator.theta -> tip.theta
  - manipulator.theta_dot -> tip.theta_dot
  - tip.position -> catch.tip_position
  - tip.velocity -> catch.tip_velocity
  - belt.position -> catch.slot_position
  - belt.velocity -> catch.slot_velocity
  - startup.law_speed -> lhg.tip_speed
solver: {method: ode5, step: 1.0e-4, stop_time: 2.0}
stop:
  signal: catch.range         # the true range: the guidance only sees the measured one
  below: catch_tolerance
  after: 0.1                  # s, armed after the start-up ramp
log:
  theta: manipulator.theta
  theta_dot: manipulator.theta_dot
  theta_ddot: manipulator.theta_ddot
  tip_position: tip.position
  tip_speed: tip.speed
  slot_position: belt.position
  range: catch.range
  measured_range: geometry.range
  theta_dot_cmd: startup.theta_dot_cmd
  tau: controller.tau
  tip_velocity: tip.velocity
  slot_velocity: belt.velocity
  no_solution: lhg.no_solution
