study: dc_motor_study
title: "DC motor speed loop: what the 24 V amplifier limit costs"
description: >
  The PI speed loop of diagrams/examples/dc_motor.yaml, run twice: with its 24 V
  amplifier (which saturates during the first part of the 1 rad/s speed step) and with
  the limit raised out of reach (1e6 V), so that the loop is linear. The difference is
  the cost of the saturation: a slower rise and an overshoot from the integrator that
  winds up while the amplifier is at its limit.
runs:
  - name: nominal
    diagram: ../diagrams/examples/dc_motor.yaml
    set: {v_max: 24}
    description: the amplifier as built (24 V)
  - name: unsaturated
    diagram: ../diagrams/examples/dc_motor.yaml
    set: {v_max: 1e6}
    description: the same loop with the amplifier limit out of reach
units:
  speed: rad/s
  voltage: V
  command: V
include: [diagram, parameters, signals, metrics]
