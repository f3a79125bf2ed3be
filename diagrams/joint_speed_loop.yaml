diagram: joint_speed_loop
description: >
  The joint-speed loop behind Figures 7 and 8: the computed-torque PI controller on the
  arm, with the commanded joint speeds as inputs and the joint speeds as outputs; no
  disturbance, no sensor noise. Linearized at configuration 1's start posture at rest.
parameters:
  x_P0: -0.5
  y_P0: -0.5
  a1: 1.25
  a2: 1.25
  theta2_0: -acos((x_P0**2 + y_P0**2 - a1**2 - a2**2) / (2*a1*a2))
  theta1_0: atan2(y_P0, x_P0) - atan2(a2*sin(theta2_0), a1 + a2*cos(theta2_0))
inputs:
  theta_dot_cmd: [controller.theta_dot_cmd]
outputs:
  theta_dot: arm.theta_dot
  tau: controller.tau
blocks:
  arm: {type: two_link_arm, a1: a1, a2: a2, theta0: [theta1_0, theta2_0]}
  no_disturbance: {type: constant, value: [0, 0]}
  controller: {type: controller, a1: a1, theta0: [theta1_0, theta2_0]}
wires:
  - arm.theta -> controller.theta
  - arm.theta_dot -> controller.theta_dot
  - controller.tau -> arm.tau
  - no_disturbance.y -> arm.tau_dist
solver: {method: ode5, step: 1.0e-4, stop_time: 0.2}
log:
  theta_dot: arm.theta_dot
  speed_error: controller.error
