block: manipulator
description: >
  The two-link arm of Eqs. 9-13 with the disturbances of Section 9: a uniform random
  torque in +-torque_disturbance N*m is added to each joint's control torque, and the
  joint-angle sensors read the true angles plus uniform noise in +-sensor_noise rad.
  The joint speeds are measured without noise (the paper gives sensor noise in rad only).
parameters:
  # Table 1
  a1: 1.25          # m, link 1 length
  a2: 1.25          # m, link 2 length
  d1: 0.625         # m, joint O to centre of mass of link 1
  d2: 0.625         # m, joint A to centre of mass of link 2
  m1: 10            # kg
  m2: 10            # kg
  Ic1: 1.302        # kg*m^2
  Ic2: 1.302        # kg*m^2
  b1: 0.001         # N*m*s/rad
  b2: 0.001         # N*m*s/rad
  friction: paper   # 'paper' (Eqs. 11-13 as printed) or 'physical' (docs/paper.md, "Friction in Eqs. 11-13")
  theta0: [-1.0721547156089966, -2.5680795491666966]   # rad, tip at (-0.5, -0.5) m, elbow up
  theta_dot0: [0, 0]                                   # rad/s
  # Section 9
  torque_disturbance: 10        # N*m, half-width of the uniform torque disturbance
  sensor_noise: 1.0e-3          # rad, half-width of the uniform angle-sensor noise
  disturbance_sample_time: 1.0e-3   # s, period of the torque samples (not in the paper)
  noise_sample_time: 1.0e-4         # s, period of the sensor samples (not in the paper)
  seed: 0                           # noise realisation; the two sources use 2 seed and 2 seed + 1
inputs:
  tau: [arm.tau]
outputs:
  theta_measured: angle_sensor.y       # rad, measured joint angles
  theta_dot_measured: arm.theta_dot    # rad/s, measured joint speeds
  theta: arm.theta                     # rad, true joint angles
  theta_dot: arm.theta_dot             # rad/s, true joint speeds
  theta_ddot: arm.theta_ddot           # rad/s^2, true joint accelerations
  tau_disturbance: disturbance.y       # N*m, the disturbance torque
blocks:
  arm:
    type: two_link_arm
    a1: a1
    a2: a2
    d1: d1
    d2: d2
    m1: m1
    m2: m2
    Ic1: Ic1
    Ic2: Ic2
    b1: b1
    b2: b2
    friction: friction
    theta0: theta0
    theta_dot0: theta_dot0
  disturbance:
    type: uniform_noise
    low: -torque_disturbance
    high: torque_disturbance
    size: 2
    seed: 2*seed + 1
    sample_time: disturbance_sample_time
  noise:
    type: uniform_noise
    low: -sensor_noise
    high: sensor_noise
    size: 2
    seed: 2*seed
    sample_time: noise_sample_time
  angle_sensor: {type: sum, signs: "++", size: 2}
wires:
  - disturbance.y -> arm.tau_dist
  - arm.theta -> angle_sensor.u1
  - noise.y -> angle_sensor.u2
