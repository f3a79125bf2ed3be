"""`beltsync bench` and its reference kernels.

- :mod:`beltsync.bench.run`: the measurements of ``beltsync bench`` (reference path,
  fast path, hand-fused kernel, Monte Carlo);
- :mod:`beltsync.bench.fused_examples`: two small examples written by hand as fused
  numba functions (:mod:`beltsync.bench.fused_support`: what they share);
- the paper's engagement written by hand as one fused numba function, the yardstick of
  the generic fast path, is the application's
  (:mod:`beltsync_assembly_line.bench.fused_engagement`), found through the extension
  point ``beltsync.bench`` (:func:`beltsync.bench.run.fused_kernel`).
"""

from beltsync.bench.run import engagement_path, monte_carlo, run_bench

__all__ = ["run_bench", "engagement_path", "monte_carlo"]
