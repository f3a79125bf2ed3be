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
  and against bdsim's run of it where bdsim is installed (it is not a dependency).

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

__all__ = ["startup_bench", "STEP_BASELINE", "DC_MOTOR_CONTROL", "DC_MOTOR_BDSIM"]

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
    out = sim.run(bd, 10, dt=1e-3)
    print(out.t[-1])
""")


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


def _has(module: str) -> bool:
    import importlib.util
    return importlib.util.find_spec(module) is not None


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
    with tempfile.TemporaryDirectory(prefix="beltsync-bench-") as scratch:
        loop = load_model(find_diagram("joint_speed_loop"))
        linear = linearize_model(loop)
        matrices = Path(scratch) / "joint_speed_loop.npz"
        np.savez(matrices, A=linear.A, B=linear.B, C=linear.C, D=linear.D,
                 T=loop.solver.stop_time)
        scripts = {}
        for name, text in (("step", STEP_BASELINE), ("dc_control", DC_MOTOR_CONTROL),
                           ("dc_bdsim", DC_MOTOR_BDSIM)):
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
             ("bdsim, same loop", [python, str(scripts["dc_bdsim"])]
              if _has("bdsim") else None)),
        ]
        if progress:
            print(f"beltsync bench --startup: fresh processes, median of {repeats} "
                  "(wall s; CPU s in brackets)", flush=True)
        figures, measured = [], {}
        for name, argv, (baseline, baseline_argv) in cases:
            key = tuple(argv)
            if key not in measured:
                measured[key] = _timed(argv, repeats, env)
            ours = measured[key]
            entry = {"name": name, "command": _shown(argv), **ours, "baseline": baseline}
            if baseline_argv is None:
                entry.update(baseline_command=None, baseline_seconds=None,
                             baseline_cpu_s=None, ratio=None, cpu_ratio=None,
                             note="not installed here (not a dependency of beltsync)")
            else:
                theirs = measured.setdefault(tuple(baseline_argv),
                                             _timed(baseline_argv, repeats, env))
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
