"""``beltsync bench --startup``: what a new user waits for, each command a fresh process,
beside a baseline measured in the same run.

Figures (wall time of a whole process, the median of ``repeats`` runs; the CPU time of
the same runs beside it, children included):

- ``beltsync --help``, ``beltsync blocks`` and ``beltsync check engagement``, against
  ``python -c "import numpy"`` (the least any numpy program pays);
- ``beltsync step joint_speed_loop`` against python-control alone on the same loop: a
  fresh process that imports python-control and runs ``control.step_response`` of the
  loop's linearization (its matrices computed once by this process and handed over in
  a file);
- ``beltsync simulate dc_motor --stop-time 10 --engine python --json`` (the DC motor
  PI loop of ``diagrams/examples/dc_motor.yaml``, 10 s at 1 ms, the engine a structure
  that is not compiled yet runs on) against python-control's
  ``input_output_response`` of the same loop written with python-control's own blocks,
  and against bdsim's run of it where bdsim is installed (it is not a dependency);
- the first run of that never-seen structure alone, in a fresh process (the python
  engine's ``simulate`` call, timed inside the process, model loaded before) against
  bdsim's ``run`` of the same loop timed the same way, where bdsim is installed;
- the same two figures (whole process, run alone) for a 20-block diagram, a cascade of
  four such loops (:mod:`beltsync.bench.first_run`), against bdsim's run of it;
- the DC motor run alone also against bdsim's run with its steps held to at most 1 ms
  (``max_step=1e-3``): the same work as beltsync's ODE5 at 1 ms (10,000 steps, six
  derivative evaluations each). Left to itself bdsim's solver (scipy's RK45, relative
  tolerance 1e-3, ``max_step`` a hundredth of the stop time) takes far fewer, longer
  steps on these smooth loops (for the DC motor loop 680 derivative evaluations
  against 60,000): the first comparison is of two jobs, this one of two
  implementations of one.

bdsim is looked for in this interpreter, or in the one named by the environment
variable ``BELTSYNC_BENCH_BDSIM_PYTHON`` (a Python with bdsim installed, such as a
virtual environment made for it: ``python -m venv /tmp/bdsim && /tmp/bdsim/bin/pip
install bdsim``).

Each ratio is the beltsync figure over its baseline's, both from this run. Nothing is
asserted; the figures are this machine's, now.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

from beltsync.bench.first_run import FIRST_RUN, cascade_bdsim, cascade_first_run, cascade_yaml

__all__ = ["startup_bench", "STEP_BASELINE", "DC_MOTOR_CONTROL", "DC_MOTOR_BDSIM",
           "DC_MOTOR_BDSIM_SAME_STEPS", "bdsim_python"]

#: python-control's step response of a state-space system whose matrices are in the
#: ``.npz`` file named by ``sys.argv[1]`` (A, B, C, D and the stop time T).
STEP_BASELINE = textwrap.dedent("""
    import sys
    import numpy as np
    import control as ct
    data = np.load(sys.argv[1])
    system = ct.ss(data["A"], data["B"], data["C"], data["D"])
    response = ct.step_response(system, float(data["T"]))
    print(response.outputs.shape)
""")

#: The DC motor PI loop of ``diagrams/examples/dc_motor.yaml`` in python-control's own
#: blocks, run for 10 s with output every 1 ms by ``input_output_response``.
DC_MOTOR_CONTROL = textwrap.dedent("""
    import numpy as np
    import control as ct
    J, b, K, R, L, kp, ki, v_max = 0.01, 0.1, 0.01, 1.0, 0.5, 100.0, 200.0, 24.0
    motor = ct.ss([[-b / J, K / J], [-K / L, -R / L]], [[0], [1 / L]], [[1, 0]], 0,
                  inputs="v", outputs="w", name="motor")
    pi = ct.ss(0, 1, ki, kp, inputs="e", outputs="u", name="pi")
    amplifier = ct.nlsys(None, lambda t, x, u, p: np.clip(u, -v_max, v_max),
                         inputs="u", outputs="v", name="amplifier")
    error = ct.summing_junction(["r", "-w"], "e", name="error")
    loop = ct.interconnect([motor, pi, amplifier, error], inputs="r", outputs="w")
    timepts = np.linspace(0, 10, 10001)
    response = ct.input_output_response(loop, timepts, np.ones_like(timepts))
    print(response.outputs[-1])
""")

#: The same loop in bdsim (run only where bdsim is installed).
DC_MOTOR_BDSIM = textwrap.dedent("""
    import time
    import numpy as np
    import bdsim
    J, b, K, R, L, kp, ki, v_max = 0.01, 0.1, 0.01, 1.0, 0.5, 100.0, 200.0, 24.0
    sim = bdsim.BDSim(animation=False, graphics=False, progress=False)
    bd = sim.blockdiagram()
    reference = bd.STEP(T=0, off=0, on=1)
    error = bd.SUM("+-")
    pi = bd.LTI_SISO(num=[kp, ki], den=[1, 0])
    amplifier = bd.CLIP(min=-v_max, max=v_max)
    motor = bd.LTI_SS(A=np.array([[-b / J, K / J], [-K / L, -R / L]]),
                      B=np.array([[0.0], [1 / L]]), C=np.array([[1.0, 0.0]]),
                      D=np.array([[0.0]]))
    bd.connect(reference, error[0])
    bd.connect(motor, error[1])
    bd.connect(error, pi)
    bd.connect(pi, amplifier)
    bd.connect(amplifier, motor)
    bd.compile(report=False)
    wall, cpu = time.perf_counter(), time.process_time()
    out = sim.run(bd, 10, dt=1e-3)
    print(out.t[-1])
    print(time.perf_counter() - wall, time.process_time() - cpu)
""")


#: The same, bdsim's steps held to at most 1 ms (the work of beltsync's fixed 1 ms).
DC_MOTOR_BDSIM_SAME_STEPS = DC_MOTOR_BDSIM.replace("dt=1e-3)", "dt=1e-3, max_step=1e-3)")


def _timed(argv: list[str], repeats: int, env: dict) -> dict:
    """Median wall time (s) of `repeats` runs of `argv` (after one not counted), its
    median CPU time (user + system, the process and its children) and the status."""
    walls, cpus = [], []
    for k in range(repeats + 1):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              env=env, text=True)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if done.returncode:
            return {"seconds": None, "cpu_s": None, "status": done.returncode,
                    "error": done.stderr.strip().splitlines()[-1:]}
        if k:                        # the first run warms the disk caches
            walls.append(wall)
            cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return {"seconds": statistics.median(walls), "cpu_s": statistics.median(cpus),
            "status": 0}


def _timed_inside(argv: list[str], repeats: int, env: dict) -> dict:
    """:func:`_timed` for a script that times its own run and prints ``wall cpu``
    (seconds) as its last line: the medians of what it printed."""
    walls, cpus = [], []
    for k in range(repeats + 1):
        done = subprocess.run(argv, capture_output=True, env=env, text=True)
        lines = done.stdout.strip().splitlines()
        if done.returncode or not lines:
            return {"seconds": None, "cpu_s": None, "status": done.returncode or 1,
                    "error": done.stderr.strip().splitlines()[-1:]}
        if k:                        # the first run warms the disk caches
            wall, cpu = (float(v) for v in lines[-1].split())
            walls.append(wall)
            cpus.append(cpu)
    return {"seconds": statistics.median(walls), "cpu_s": statistics.median(cpus),
            "status": 0}


def bdsim_python() -> str | None:
    """The interpreter that runs bdsim: ``BELTSYNC_BENCH_BDSIM_PYTHON`` if set, else this
    one if bdsim is installed here, else None."""
    named = os.environ.get("BELTSYNC_BENCH_BDSIM_PYTHON")
    if named:
        return named
    import importlib.util
    return sys.executable if importlib.util.find_spec("bdsim") is not None else None


def startup_bench(repeats: int = 3, progress: bool = True) -> dict:
    """Measure the figures of the module docstring; print them as they come if
    `progress`.

    Returns
    -------
    dict
        ``repeats`` and ``figures``: per figure its ``name``, ``command``, ``seconds``
        (median wall time), ``cpu_s``, ``baseline`` (name), ``baseline_command``,
        ``baseline_seconds``, ``baseline_cpu_s``, ``ratio`` (seconds over
        baseline_seconds) and ``cpu_ratio`` (cpu_s over baseline_cpu_s, steadier on a
        shared machine); a baseline that cannot run here (bdsim not installed) has
        None and a ``note``.
    """
    from beltsync.analysis.linearize import linearize_model
    from beltsync.diagram.resolve import load_model
    from beltsync.resources import find_diagram
    python = sys.executable
    env = {**os.environ, "MPLBACKEND": "Agg"}
    command = [python, "-m", "beltsync.cli"]
    bdsim = bdsim_python()
    with tempfile.TemporaryDirectory(prefix="beltsync-bench-") as scratch:
        loop = load_model(find_diagram("joint_speed_loop"))
        linear = linearize_model(loop)
        matrices = Path(scratch) / "joint_speed_loop.npz"
        np.savez(matrices, A=linear.A, B=linear.B, C=linear.C, D=linear.D,
                 T=loop.solver.stop_time)
        scripts = {}
        cascade = Path(scratch) / "motor_cascade.yaml"
        cascade.write_text(cascade_yaml())
        for name, text in (("step", STEP_BASELINE), ("dc_control", DC_MOTOR_CONTROL),
                           ("dc_bdsim", DC_MOTOR_BDSIM), ("first_run", FIRST_RUN),
                           ("cascade_run", cascade_first_run(str(cascade))),
                           ("cascade_bdsim", cascade_bdsim()),
                           ("dc_bdsim_steps", DC_MOTOR_BDSIM_SAME_STEPS)):
            scripts[name] = Path(scratch) / f"{name}.py"
            scripts[name].write_text(text)
        numpy_baseline = ("python -c 'import numpy'", [python, "-c", "import numpy"])
        cases = [
            ("beltsync --help", [*command, "--help"], numpy_baseline),
            ("beltsync blocks", [*command, "blocks"], numpy_baseline),
            ("beltsync check engagement", [*command, "check", "engagement"],
             numpy_baseline),
            ("beltsync step joint_speed_loop", [*command, "step", "joint_speed_loop"],
             ("python-control step_response, same loop",
              [python, str(scripts["step"]), str(matrices)])),
            ("beltsync simulate dc_motor (10 s, python engine)",
             [*command, "simulate", "dc_motor", "--stop-time", "10", "--engine", "python",
              "--json"],
             ("python-control input_output_response, same loop",
              [python, str(scripts["dc_control"])])),
            ("beltsync simulate dc_motor (10 s, python engine)",
             [*command, "simulate", "dc_motor", "--stop-time", "10", "--engine", "python",
              "--json"],
             ("bdsim, same loop", [bdsim, str(scripts["dc_bdsim"])] if bdsim else None)),
            ("first run of dc_motor alone (10 s, python engine, in-process)",
             [python, str(scripts["first_run"])],
             ("bdsim run alone, same loop",
              [bdsim, str(scripts["dc_bdsim"])] if bdsim else None)),
            ("beltsync simulate motor_cascade (20 blocks, 10 s, python engine)",
             [*command, "simulate", str(cascade), "--engine", "python", "--json"],
             ("bdsim, same 20 blocks", [bdsim, str(scripts["cascade_bdsim"])]
              if bdsim else None)),
            ("first run of motor_cascade alone (20 blocks, python engine, in-process)",
             [python, str(scripts["cascade_run"])],
             ("bdsim run alone, same 20 blocks",
              [bdsim, str(scripts["cascade_bdsim"])] if bdsim else None)),
            ("first run of dc_motor alone (10 s, python engine, in-process)",
             [python, str(scripts["first_run"])],
             ("bdsim run alone, same loop, steps of at most 1 ms",
              [bdsim, str(scripts["dc_bdsim_steps"])] if bdsim else None)),
        ]
        inside = {"first run of dc_motor alone (10 s, python engine, in-process)",
                  "first run of motor_cascade alone (20 blocks, python engine, in-process)"}
        if progress:
            print(f"beltsync bench --startup: fresh processes, median of {repeats} "
                  "(wall s; CPU s in brackets)", flush=True)
        figures, measured = [], {}
        for name, argv, (baseline, baseline_argv) in cases:
            timer = _timed_inside if name in inside else _timed
            key = (timer.__name__, *argv)
            if key not in measured:
                measured[key] = timer(argv, repeats, env)
            ours = measured[key]
            entry = {"name": name, "command": _shown(argv), **ours, "baseline": baseline}
            if baseline_argv is None:
                entry.update(baseline_command=None, baseline_seconds=None,
                             baseline_cpu_s=None, ratio=None, cpu_ratio=None,
                             note="not installed here (not a dependency of beltsync)")
            else:
                key = (timer.__name__, *baseline_argv)
                if key not in measured:
                    measured[key] = timer(baseline_argv, repeats, env)
                theirs = measured[key]
                entry.update(baseline_command=_shown(baseline_argv),
                             baseline_seconds=theirs["seconds"],
                             baseline_cpu_s=theirs["cpu_s"],
                             ratio=(ours["seconds"] / theirs["seconds"]
                                    if ours["seconds"] and theirs["seconds"] else None),
                             cpu_ratio=(ours["cpu_s"] / theirs["cpu_s"]
                                        if ours["cpu_s"] and theirs["cpu_s"] else None))
            figures.append(entry)
            if progress:
                print("  " + _line(entry), flush=True)
    return {"repeats": repeats, "figures": figures}


def _shown(argv: list[str]) -> str:
    """`argv` as a reader would type it (the interpreter as ``python``, the scripts by
    their file name)."""
    words = ["python" if a == sys.executable else a for a in argv]
    if words[:3] == ["python", "-m", "beltsync.cli"]:
        words = ["beltsync", *words[3:]]
    return " ".join(Path(w).name if os.sep in w else w for w in words)


def _line(entry: dict) -> str:
    def figure(seconds, cpu):
        return "failed" if seconds is None else f"{seconds:.2f} s [{cpu:.2f}]"
    ours = figure(entry["seconds"], entry["cpu_s"])
    if entry["baseline_seconds"] is None:
        theirs = entry.get("note") or "failed"
        return f"{entry['name']}: {ours}; {entry['baseline']}: {theirs}"
    theirs = figure(entry["baseline_seconds"], entry["baseline_cpu_s"])
    ratio = f"{entry['ratio']:.2f}x" if entry["ratio"] is not None else "-"
    cpu = f"{entry['cpu_ratio']:.2f}x" if entry["cpu_ratio"] is not None else "-"
    return (f"{entry['name']}: {ours}; {entry['baseline']}: {theirs}; ratio {ratio} "
            f"[CPU {cpu}]")
