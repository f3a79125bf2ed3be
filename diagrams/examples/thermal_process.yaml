diagram: thermal_process
description: >
  A heated thermal mass losing heat to the ambient air, C dT/dt = P(t) - G(T, f) (T -
  T_amb): the heater power P and the fan speed f follow a schedule (from data, held;
  the fan switches on at 600 s), and the loss conductance G comes from a 2-D lookup
  table over the temperature (natural convection grows with T) and the fan speed
  (forced convection).
parameters:
  C: 4000        # J/K, heat capacity of the mass
  T_amb: 20      # degC, ambient temperature (and the start)
  h: 0.5         # s, solver step
blocks:
  schedule:
    type: from_data                         # heater power (W) and fan speed (0..1)
    timepts: [0, 300, 600, 900, 1500]       # s, each row held until the next
    values: [[900, 0], [1500, 0], [1500, 1], [600, 1], [0, 1]]
    interpolation: hold
  # the schedule jumps: sampled at every step, so that all stages of a step see the
  # value at its start (a jump seen by a step's last stages is a first-order error)
  sampled: {type: zero_order_hold, sample_time: h, size: 2}
  split: {type: demux, sizes: [1, 1]}       # y1 power, y2 fan
  ambient: {type: constant, value: T_amb}
  rise: {type: sum, signs: "+-"}              # T - T_amb
  conductance:
    type: lookup_2d                         # W/K
    row_breakpoints: [0, 40, 80, 120, 160]  # degC
    column_breakpoints: [0, 0.5, 1]         # fan speed, fraction of full
    table:
      - [5.0, 9.0, 12.0]
      - [6.0, 10.5, 14.0]
      - [7.5, 12.0, 16.0]
      - [8.5, 13.0, 17.5]
      - [9.0, 13.5, 18.0]
  loss: {type: product, ops: "**"}          # W
  net: {type: sum, signs: "+-"}             # W
  capacity: {type: gain, K: 1/C}            # K/s
  temperature: {type: integrator, initial: T_amb}
wires:
  - temperature.y -> rise.u1
  - ambient.y -> rise.u2
  - temperature.y -> conductance.u1
  - split.y2 -> conductance.u2
  - conductance.y -> loss.u1
  - rise.y -> loss.u2
  - schedule.y -> sampled.u
  - sampled.y -> split.u
  - split.y1 -> net.u1
  - loss.y -> net.u2
  - net.y -> capacity.u
  - capacity.y -> temperature.u
outputs:
  temperature: temperature.y
solver: {method: ode5, step: h, stop_time: 2000}
log:
  temperature: temperature.y
  power: split.y1
  fan: split.y2
  conductance: conductance.y
