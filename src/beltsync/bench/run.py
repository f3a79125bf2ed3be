"""`beltsync bench`: the reference and fast paths measured side by side, in one process.

The case is the paper's configuration 1 (``diagrams/engagement.yaml``: ODE5 at 1e-4 s,
torque disturbance and sensor noise on, stopping at the catch). Measured:

- the reference path (python-control's interconnection stepped by the same solver), once;
- the fast path's first run (including compilation, or loading it from numba's cache),
  then ``warm`` runs, of which the median counts (wall time; the median CPU time of
  this process is printed beside it, which is lower when the run waited for a core);
- the same engagement on the hand-fused kernel (:func:`fused_kernel`, the paper's
  application's :mod:`beltsync_assembly_line.bench.fused_engagement`:
  the same equations, noise and catch, no log), first run and ``warm`` runs, and the
  ratio of the medians, generic fast warm over fused warm (``generic_over_fused``;
  ``generic_over_fused_cpu`` is the same with the CPU times, steadier when the machine
  is shared);
- their ratio (reference over fast warm) and the largest difference between the two on
  every logged signal at every step;
- a Monte Carlo batch of engagements with different seeds, compiled, on every core
  (:func:`beltsync.sim.batch.simulate_batch`), with its wall and CPU time and runs per
  second (everything a warm caller pays; the batch's compile or load apart);
- the generic fast path against hand-fused kernels of two small examples
  (:mod:`beltsync.bench.fused_examples`: the DC motor and the mass-spring-damper),
  warm medians and their ratio.

Speeds are what this machine measured in this process; nothing is asserted.
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

import numpy as np

__all__ = ["run_bench", "engagement_path", "monte_carlo", "fused_kernel", "BENCH_GROUP"]


def engagement_path() -> Path:
    """``diagrams/engagement.yaml``: the paper's engagement."""
    from beltsync.resources import data_folder
    return data_folder("diagrams") / "engagement.yaml"


def _say(progress: bool, text: str) -> None:
    if progress:
        print(text, flush=True)


def monte_carlo(path: Path, runs: int, jobs: int = 0, progress: bool = True,
                first_seed: int = 1000, stop_time: float | None = None) -> dict:
    """`runs` engagements with seeds ``first_seed, first_seed + 1, ...``, each to
    `stop_time` (s) if given, as one batch (:func:`beltsync.sim.batch.simulate_batch`:
    compiled runs on `jobs` worker threads, 0: every core).

    ``seconds`` (wall) and ``cpu_s`` (this process's CPU time, every thread) are
    everything a warm caller pays, from the seeds to the per-run results: loading the
    first case from its file, deriving the others, the runs, their ends and the result
    arrays. The batch's compile (or its load from the cache, once per process) is done
    before, on two seeds, and reported apart as ``first_s``. Returns runs, jobs,
    seconds, cpu_s, runs_per_s, first_s, catches, engine and the engagement times'
    mean and deviation."""
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.batch import simulate_batch
    jobs = jobs or os.cpu_count() or 1
    model = load_model(path)
    start = time.perf_counter()
    simulate_batch(model, seeds=[first_seed, first_seed + 1], stop_time=stop_time,
                   engine="compiled", threads=jobs)
    first = time.perf_counter() - start
    start, start_cpu = time.perf_counter(), time.process_time()
    batch = simulate_batch(model, seeds=range(first_seed, first_seed + runs),
                           stop_time=stop_time, engine="compiled", threads=jobs)
    seconds = time.perf_counter() - start
    cpu = time.process_time() - start_cpu
    if progress:
        print(f"  monte carlo: batch compiled or loaded in {first:.2f} s (not in the "
              "time below)", flush=True)
    times = [t for reason, t in zip(batch.stop_reason, batch.stop_time)
             if reason == "condition"]
    return {"runs": runs, "jobs": jobs, "seconds": seconds, "cpu_s": cpu,
            "runs_per_s": runs / seconds, "first_s": first,
            "catches": len(times), "engine": batch.engine,
            "engagement_time_mean_s": float(np.mean(times)) if times else None,
            "engagement_time_std_s": float(np.std(times)) if times else None}


#: The extension point of hand-fused kernels (:mod:`beltsync.extensions`): an entry
#: point named for the bench's case (``engagement``) gives a callable
#: ``prepare(model, stop_time) -> run``, where ``run()`` integrates the case of `model`
#: once, to `stop_time` (s) if given, else to its end, as the fast path does. The
#: paper's application gives the engagement's (:mod:`beltsync_assembly_line.bench`).
BENCH_GROUP = "beltsync.bench"


def fused_kernel(model, stop_time: float | None = None, case: str = "engagement"):
    """``run()``: the hand-fused kernel of `case` prepared for `model` (extension point
    :data:`BENCH_GROUP`).

    Raises
    ------
    BeltsyncError
        If no installed distribution gives a kernel for `case`.
    """
    from beltsync.errors import BeltsyncError
    from beltsync.extensions import entries
    kernels = entries(BENCH_GROUP)
    if case not in kernels:
        raise BeltsyncError(f"beltsync bench: no hand-fused kernel for the case {case!r} "
                            f"(entry point group {BENCH_GROUP!r}; the paper's application, "
                            "beltsync_assembly_line, gives it)")
    return kernels[case](model, stop_time)


def _fused_timings(model, warm: int, stop_time: float | None) -> dict:
    """First and warm wall times (s) of the hand-fused kernel on `model`'s parameters."""
    run_fused = fused_kernel(model, stop_time)
    start = time.perf_counter()
    run_fused()
    first = time.perf_counter() - start
    timings, cpu = [], []
    for _ in range(max(warm, 1)):
        start, start_cpu = time.perf_counter(), time.process_time()
        run_fused()
        timings.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return {"first_s": first, "warm_s": statistics.median(timings), "all_s": timings,
            "cpu_s": statistics.median(cpu)}


def example_ratios(warm: int) -> dict:
    """Generic fast path (compiled, warm) over the hand-fused kernel
    (:mod:`beltsync.bench.fused_examples`) for the DC motor and the mass-spring-damper
    examples: median wall and CPU times of `warm` runs each, in this process."""
    from beltsync.bench.fused_examples import run_example
    from beltsync.diagram.resolve import load_model
    from beltsync.resources import data_folder
    from beltsync.sim.run import simulate
    out = {}
    for name in ("dc_motor", "mass_spring_damper"):
        model = load_model(data_folder("diagrams") / "examples" / f"{name}.yaml")
        simulate(model, engine="compiled")
        run_example(name, model)
        timings = {"generic": ([], []), "fused": ([], [])}
        for _ in range(max(warm, 1)):
            for which, run in (("generic", lambda: simulate(model, engine="compiled")),
                               ("fused", lambda: run_example(name, model))):
                start, start_cpu = time.perf_counter(), time.process_time()
                run()
                timings[which][0].append(time.perf_counter() - start)
                timings[which][1].append(time.process_time() - start_cpu)
        generic, fused = (statistics.median(timings[w][0]) for w in ("generic", "fused"))
        generic_cpu, fused_cpu = (statistics.median(timings[w][1])
                                  for w in ("generic", "fused"))
        out[name] = {"generic_warm_s": generic, "fused_warm_s": fused,
                     "generic_over_fused": generic / fused,
                     "generic_over_fused_cpu": generic_cpu / fused_cpu
                     if fused_cpu > 0 else None}
    return out


def run_bench(runs: int = 1000, warm: int = 5, progress: bool = True, jobs: int = 0,
              stop_time: float | None = None) -> dict:
    """Measure everything in the module docstring; print as it goes if `progress`.
    `stop_time` (s) ends every run there instead of at the catch: a quick check of
    the command, not the case the targets are for."""
    import warnings
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    warnings.simplefilter("ignore")
    path = engagement_path()
    model = load_model(path)
    case = "configuration 1" + (f" to t = {stop_time:g} s" if stop_time else "")
    _say(progress, f"beltsync bench: {path.name}, {case}, ODE5 at 1e-4 s, noise on")
    start = time.perf_counter()
    fast = simulate(model, engine="compiled", stop_time=stop_time)
    fast_first = time.perf_counter() - start
    _say(progress, f"  fast path, first run (compile or cache load): {fast_first:.3f} s")
    timings, cpu = [], []
    for _ in range(max(warm, 1)):
        start, start_cpu = time.perf_counter(), time.process_time()
        simulate(model, engine="compiled", stop_time=stop_time)
        timings.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    fast_warm = statistics.median(timings)
    fast_warm_cpu = statistics.median(cpu)
    _say(progress, f"  fast path, warm (median of {len(timings)}): {fast_warm * 1e3:.2f} ms "
                   f"(CPU time {fast_warm_cpu * 1e3:.2f} ms)")
    fused = _fused_timings(model, warm, stop_time)
    report_fused = {"fused_first_s": fused["first_s"], "fused_warm_s": fused["warm_s"],
                    "fused_warm_all_s": fused["all_s"], "fused_warm_cpu_s": fused["cpu_s"],
                    "generic_over_fused": fast_warm / fused["warm_s"],
                    "generic_over_fused_cpu": fast_warm_cpu / fused["cpu_s"]
                    if fused["cpu_s"] > 0 else None}
    _say(progress, f"  hand-fused kernel, warm (median of {len(fused['all_s'])}): "
                   f"{fused['warm_s'] * 1e3:.2f} ms (first run {fused['first_s']:.3f} s); "
                   f"generic / fused: {report_fused['generic_over_fused']:.2f} (CPU time "
                   f"{fused['cpu_s'] * 1e3:.2f} ms)")
    examples = example_ratios(warm)
    for name, entry in examples.items():
        _say(progress, f"  {name}: generic {entry['generic_warm_s'] * 1e3:.3f} ms, fused "
                       f"{entry['fused_warm_s'] * 1e3:.3f} ms (warm medians): generic / "
                       f"fused {entry['generic_over_fused']:.2f}")
    report_fused["examples"] = examples
    _say(progress, "  reference path (python-control), one run ...")
    start = time.perf_counter()
    reference = simulate(model, engine="reference", stop_time=stop_time)
    reference_s = time.perf_counter() - start
    _say(progress, f"  reference path: {reference_s:.2f} s")
    diffs, rel = [], []
    same_length = reference.time.size == fast.time.size
    for label in fast.signals:
        a, b = reference[label], fast[label]
        n = min(len(a), len(b))
        diffs.append(float(np.max(np.abs(a[:n] - b[:n]))))
        rel.append(float(np.max(np.abs(a[:n] - b[:n]) / np.maximum(np.abs(a[:n]), 1e-300))))
    max_abs = max(diffs) if diffs else 0.0
    ratio = reference_s / fast_warm
    _say(progress, f"  ratio reference / fast warm: {ratio:.0f}x; largest difference "
                   f"{max_abs:.3g} (same steps: {same_length})")
    report = {"case": case, "solver": "ode5", "step": 1e-4,
              "steps": int(fast.time.size), "stop_time": fast.stop_time,
              "reference_s": reference_s, "fast_first_s": fast_first,
              "fast_warm_s": fast_warm, "fast_warm_all_s": timings,
              "fast_warm_cpu_s": fast_warm_cpu, "ratio": ratio,
              "max_abs_diff": max_abs, **report_fused}
    if runs > 0:
        _say(progress, f"  monte carlo: {runs} engagements, different seeds")
        report["monte_carlo"] = monte_carlo(path, runs, jobs=jobs, progress=progress,
                                            stop_time=stop_time)
        mc = report["monte_carlo"]
        _say(progress, f"  monte carlo: {mc['runs']} runs in {mc['seconds']:.2f} s on "
                       f"{mc['jobs']} threads = {mc['runs_per_s']:.1f} runs/s (CPU time "
                       f"{mc['cpu_s']:.2f} s, {mc['cpu_s'] / mc['runs'] * 1e3:.2f} ms a "
                       f"run); {mc['catches']} catches")
    return report
