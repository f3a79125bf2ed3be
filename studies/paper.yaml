study: paper
title: "Guidance and control of a planar two-link arm on a moving belt: the paper's study reproduced"
description: >
  A reproduction of "Guidance and Control of a Planar Robot Manipulator Used in an
  Assembly Line": a planar two-link arm, driven by computed-torque PI control of its
  joint speeds, is steered by the linear homing guidance law onto a slot of a moving
  belt, under a random joint torque disturbance and angle-sensor noise, simulated with
  fixed-step ODE5 at 1e-4 s. The paper's Table 2 (the five configurations) and its
  figures are lost; Table 2 is reconstructed from the text and Table 3, and every
  figure is drawn again from our runs. Every number in this report comes from the
  simulation named in the setup table; beltsync reproduce --json with the same seeds
  prints the same Table 3.
paper:
  scenarios: ../diagrams/scenarios.yaml
  seeds: 20
step:
  - name: joint-speed loop without feedforward (as the paper plots Figures 7-8)
    diagram: ../diagrams/joint_speed_loop.yaml
    set: {controller.feedforward: 0}
    figures: [7, 8]
    break: arm.theta_dot[0]       # the loop of joint 1 for the 'bode' section
  - name: joint-speed loop with the feedforward of Eq. 15 (as the engagement runs it)
    diagram: ../diagrams/joint_speed_loop.yaml
choices:
  - choice: catch (end of an engagement)
    param: catch_tolerance
    unit: m
    why: >
      The paper stops at the catch without saying when the tip has caught the slot. The
      run stops when the true tip-to-slot range falls below this tolerance, armed after
      the 0.1 s start-up ramp (the guidance itself only sees the measured range).
  - choice: derivative of the commanded joint speeds in Eq. 15
    param: controller.pi.derivative_time_constant
    why: >
      An exact derivative of commands computed from measured signals would close an
      algebraic loop through the plant (docs/paper.md, "Misprints and gaps", Eq. 15);
      a first-order filtered derivative s/(tau_f s + 1) with this time constant
      realises it.
  - choice: loop shown in Figures 7-8
    value: without the feedforward of Eq. 15
    why: >
      Only that loop has a time scale set by omega_c and zeta_c, as the paper's "caught
      within the assigned bandwidth" says (docs/reproduction.md); both are analysed.
  - choice: joint friction terms of Eqs. 11-13
    param: manipulator.arm.friction
    why: >
      The printed equations put joint 2's friction into joint 1's equation; the paper's
      form is followed ('physical' is the documented alternative; at b = 0.001 N*m*s/rad
      the difference is negligible).
  - choice: controller's model of the arm
    param: controller.pi.friction
    why: >
      The controller's M and H are computed with the arm's own parameters ("accurately
      calculated", Section 5), friction in the same form as the arm's.
  - choice: gain scheduling of K_p and K_i (Eqs. 19-20)
    param: controller.pi.gain_update_period
    unit: s
    why: >
      The paper says both "continuously updating the controller gains" (Section 1) and
      "updated at certain instants" (Section 5); 0 means they are recomputed from the
      measured joint state at every evaluation (a period of 1 ms changes no Table 3 cell
      by more than 0.01).
  - choice: sample period of the torque disturbance
    param: manipulator.disturbance_sample_time
    unit: s
    why: >
      The paper gives the disturbance's range (+-10 N*m), not how often it changes; a
      new uniform sample every millisecond, held in between.
  - choice: sample period of the angle-sensor noise
    param: manipulator.noise_sample_time
    unit: s
    why: >
      The paper gives the noise's range (+-1e-3 rad) only; one sample per solver step.
  - choice: joint speed measurement
    value: the true joint speeds, without noise
    why: >
      The paper gives sensor noise in rad only, i.e. on the joint angles.
  - choice: when Eq. 26 has no solution
    param: guidance.lhg.no_solution
    why: >
      The LHG law has no intercept when the slot outruns the tip. 'clip' clips the
      arcsine argument of Eq. 26 to [-1, 1], i.e. heads perpendicular to the line of
      sight ('pursuit', along the line of sight, is the alternative). Configuration 5
      starts in this case: its belt (2.5 m/s) is faster than its tip's start speed.
  - choice: start-up ramp
    param: guidance.startup.ramp_time
    unit: s
    why: >
      Section 9 ramps the joint speeds for 0.1 s up to the speeds that give the tip its
      initial engagement speed. The ramp is linear in time: the commands are t/0.1 s
      times the LHG law's commands for a tip speed v_Pe, so at 0.1 s the tip has the
      speed v_Pe along the LHG heading; then the law takes over with the measured tip
      speed (Eq. 23).
  - choice: joint speed limit
    param: guidance.limit.upper
    unit: rad/s
    why: >
      The motors' 20 rad/s (Section 9) is applied as a saturation of the commanded joint
      speeds; the actual speeds exceed it only through control error and noise, as
      Table 3's 20.1-21.2 rad/s do.
  - choice: start posture
    value: elbow up, theta2 in (-pi, 0), from inverse kinematics of the start point
    why: >
      Section 3's "elbow-up" configuration; it gives Table 3's theta1 minima
      (-61.430 deg and -90.000 deg) exactly.
  - choice: value of pi
    value: exact (math.pi), not 3.14
    why: >
      The paper writes pi = 3.14 beside Eq. 21; the exact value is used everywhere
      (the difference moves the belt's arcs by 0.05 %).
include: [diagram, composites, table1, table2, step, bode, table3, figures, choices]
