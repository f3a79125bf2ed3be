study: tiny_capture
title: guidance laws on a tiny grid
guidance:
  laws: [lhg, soft]
  configurations: ../../diagrams/scenarios.yaml
  capture:
    maps: [tiny_map.yaml]
    limits: tiny_limits.yaml
    out: tiny_out
include: [laws, capture, claim]
