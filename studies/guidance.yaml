study: guidance
title: "Beyond the paper: guidance laws side by side, where they catch, and a soft catch"
description: >
  The paper's engagement (diagrams/engagement.yaml: the planar two-link arm under
  computed-torque PI control, torque disturbance and sensor noise, ODE5 at 1e-4 s, catch
  within 0.01 m) flown under four guidance laws: the paper's linear homing guidance
  (LHG), pure pursuit, proportional navigation and a soft catch that meets the slot with
  the slot's velocity. The report compares them on the paper's five configurations (the
  reconstructed Table 2) and on capture-region maps over the arm's workspace, and
  checks the paper's claim of catches on belts up to 2.5 m/s. Every number comes from
  the runs named here; docs/guidance.md gives the laws' equations and the commands.
guidance:
  laws: [lhg, pursuit, pn, soft]
  configurations: ../diagrams/scenarios.yaml
  capture: capture.yaml
include: [laws, capture, claim]
