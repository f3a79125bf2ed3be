"""`beltsync bench` and its reference kernels.

- :mod:`beltsync.bench.run`: the measurements of ``beltsync bench`` (reference path,
  fast path, hand-fused kernel, Monte Carlo);
- :mod:`beltsync.bench.fused_engagement`: the paper's engagement written by hand as one
  fused numba function, the yardstick of the generic fast path;
- :mod:`beltsync.bench.fused_model`: its parameters, read from a model of the diagram.
"""

from beltsync.bench.run import engagement_path, monte_carlo, run_bench

__all__ = ["run_bench", "engagement_path", "monte_carlo"]
