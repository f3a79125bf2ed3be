block: view_plant
description: An actuator (a composite) driving a first-order lag.
parameters:
  tau: 1.0
inputs:
  u: [actuator.u]
outputs:
  y: lag.y
blocks:
  actuator: {type: view_actuator}
  lag: {type: transfer_function, num: [1], den: [tau, 1]}
wires:
  - actuator.y -> lag.u
