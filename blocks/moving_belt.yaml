block: moving_belt
description: >
  The moving belt of Section 6 (Eqs. 21, 22 and 24 as corrected in docs/paper.md,
  "The moving belt (Eqs. 21-24)"):
  the slot S runs round the loop at constant speed; its position, velocity, speed and
  heading are what the guidance measures.
parameters:
  L: 2            # m, belt end-to-end length (Table 1)
  rho: 0.5        # m, turn radius (Table 1)
  d: 1.5          # m, arm base to the left straight's centre line (Table 1)
  speed: 0.5      # m/s, belt speed v_S
  start: 0        # m, arc length from S0 at t = 0
outputs:
  position: belt.position
  velocity: belt.velocity
  speed: belt.speed
  heading: belt.heading
blocks:
  belt: {type: belt, L: L, rho: rho, d: d, speed: speed, start: start}
