block: controller
description: >
  Computed-torque PI control of the joint speeds (Section 5, Eqs. 14-20), with gains
  K_p = M D - M_dot and K_i = M W scheduled on the measured joint state.
parameters:
  a1: 1.25
  d1: 0.625
  d2: 0.625
  m1: 10
  m2: 10
  Ic1: 1.302
  Ic2: 1.302
  b1: 0.001
  b2: 0.001
  friction: paper
  omega_c: 2*pi*10            # rad/s, both joints (Table 1: 62.832 rad/s = 10 Hz)
  zeta_c: 0.707               # both joints (Table 1)
  # s, filter of the feedforward derivative (not in the paper): chosen on seeds held out
  # from the choice of Table 2, docs/reproduction.md "The feedforward filter"
  derivative_time_constant: 3.0e-3
  feedforward: true
  gain_update_period: 0       # s, 0 = gains recomputed continuously
  theta0: [-1.0721547156089966, -2.5680795491666966]
inputs:
  theta: [pi.theta]
  theta_dot: [pi.theta_dot]
  theta_dot_cmd: [pi.theta_dot_cmd]
outputs:
  tau: pi.tau
  error: pi.error
blocks:
  pi:
    type: computed_torque_pi
    a1: a1
    d1: d1
    d2: d2
    m1: m1
    m2: m2
    Ic1: Ic1
    Ic2: Ic2
    b1: b1
    b2: b2
    friction: friction
    omega_c1: omega_c
    omega_c2: omega_c
    zeta_c1: zeta_c
    zeta_c2: zeta_c
    derivative_time_constant: derivative_time_constant
    feedforward: feedforward
    gain_update_period: gain_update_period
    theta0: theta0
