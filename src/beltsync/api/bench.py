"""``beltsync bench`` from Python: the measurements, printed as they go and returned
(``run_bench``: the engagement; ``startup_bench``: the commands' start-up)."""

from __future__ import annotations

from beltsync.api.errors import user_errors

__all__ = ["run_bench", "startup_bench"]


@user_errors
def run_bench(runs: int = 1000, warm: int = 5, progress: bool = True, jobs: int = 0,
              stop_time: float | None = None) -> dict:
    """Measure the reference path, the fast path, the hand-fused kernel and a Monte
    Carlo batch of the paper's engagement in this process (``beltsync bench``;
    :mod:`beltsync.bench.run` says what each figure is).

    Parameters
    ----------
    runs : int
        Monte Carlo runs (0: none).
    warm : int
        Warm fast-path runs, of which the median counts.
    progress : bool
        Print each figure as it is measured.
    jobs : int
        Worker threads of the Monte Carlo batch (0: one per core).
    stop_time : float, optional
        End every run here (s) instead of at the catch: a quick check of the command.

    Returns
    -------
    dict
        What ``beltsync bench --json`` prints.
    """
    from beltsync.bench import run_bench as measure
    return measure(runs=runs, warm=warm, progress=progress, jobs=jobs, stop_time=stop_time)


def startup_bench(repeats: int = 3, progress: bool = True) -> dict:
    """Time the commands a new user starts with, each a fresh process, beside baselines
    measured in the same run (``beltsync bench --startup``;
    :mod:`beltsync.bench.startup` says what each figure and baseline is).

    Parameters
    ----------
    repeats : int
        Counted runs of each command (after one not counted); the median counts.
    progress : bool
        Print each figure as it is measured.

    Returns
    -------
    dict
        What ``beltsync bench --startup --json`` prints: ``repeats`` and ``figures``.
    """
    from beltsync.bench.startup import startup_bench as measure
    return measure(repeats=repeats, progress=progress)
