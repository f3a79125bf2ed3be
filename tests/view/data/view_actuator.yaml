block: view_actuator
description: A gain and a saturation.
inputs:
  u: [amplify.u]
outputs:
  y: limit.y
blocks:
  amplify: {type: gain, K: 1.5}
  limit: {type: saturation, lower: -3, upper: 3}
wires:
  - amplify.y -> limit.u
