study: tiny_guidance
title: guidance laws on a tiny grid
guidance:
  laws: [lhg, soft]
  configurations: ../../diagrams/scenarios.yaml
  capture: tiny_capture.yaml
include: [laws, capture, claim]
