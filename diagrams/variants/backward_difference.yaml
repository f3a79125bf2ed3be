diagram: engagement
description: >
  The engagement of diagrams/engagement.yaml with the feedforward derivative
  theta_ddot_d of Eq. 15 realised as Simulink's Derivative block (a variant of the
  sensitivity study, docs/reproduction.md): the backward difference of the commanded
  joint speeds over the last solver step, (u(t_n) - u(t_(n-1))) / h, held through the
  step, instead of the filtered derivative s/(tau_f s + 1). The controller composite
  (blocks/controller.yaml) is inlined to take theta_ddot_d as an input.
parameters:
  # configuration 1 (Figure 9): initial tip position and belt speed
  x_P0: -0.5                  # m
  y_P0: -0.5                  # m
  v_belt: 0.5                 # m/s
  v_Pe: 4.25                  # m/s, initial engagement speed (reconstructed: docs/reproduction.md)
  catch_tolerance: 0.01       # m, range that counts as a catch (reconstructed)
  derivative_step: 1.0e-4     # s, sample time of the backward difference: the solver's step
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
  guidance: {type: guidance, a1: a1, a2: a2, v_Pe: v_Pe}
  # the controller composite (blocks/controller.yaml; its values are the primitive's
  # defaults), inlined so that theta_ddot_d is an input
  controller:
    type: computed_torque_pi
    a1: a1
    theta0: [theta1_0, theta2_0]
    derivative: input
  command_derivative:
    type: backward_difference
    size: 2
    sample_time: derivative_step
  tip: {type: tip_kinematics, a1: a1, a2: a2}     # true tip state, for the figures
  catch: {type: engagement_geometry}               # true tip-to-slot geometry: the catch
wires:
  - manipulator.theta_measured -> guidance.theta
  - manipulator.theta_dot_measured -> guidance.theta_dot
  - belt.position -> guidance.slot_position
  - belt.velocity -> guidance.slot_velocity
  - belt.speed -> guidance.slot_speed
  - belt.heading -> guidance.slot_heading
  - manipulator.theta_measured -> controller.theta
  - manipulator.theta_dot_measured -> controller.theta_dot
  - guidance.theta_dot_cmd -> controller.theta_dot_cmd
  - guidance.theta_dot_cmd -> command_derivative.u
  - command_derivative.y -> controller.theta_ddot_d
  - controller.tau -> manipulator.tau
  - manipulator.theta -> tip.theta
  - manipulator.theta_dot -> tip.theta_dot
  - tip.position -> catch.tip_position
  - tip.velocity -> catch.tip_velocity
  - belt.position -> catch.slot_position
  - belt.velocity -> catch.slot_velocity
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
  measured_range: guidance.range
  theta_dot_cmd: guidance.theta_dot_cmd
  tau: controller.tau
  tip_velocity: tip.velocity
  slot_velocity: belt.velocity
  no_solution: guidance.no_solution
