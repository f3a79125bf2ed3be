"""A new diagram's first run, for ``beltsync bench --startup``: scripts that time the
run alone inside a fresh process, and a 20-block diagram written for the bench.

The 20-block diagram is a cascade of four DC motor speed loops (those of
``diagrams/examples/dc_motor.yaml``: PI controller, saturating amplifier,
armature-controlled motor), each loop's speed reference the speed of the loop before
it through a gain block; the first loop follows a unit speed step. Its structure is
one no shipped diagram has, so no compiled code exists for it; it is written both as
a beltsync diagram (:func:`cascade_yaml`) and in bdsim's blocks (:func:`cascade_bdsim`),
each run for 10 s at 1 ms. Every script prints, as its last line, the wall and CPU
seconds (``time.perf_counter``, ``time.process_time``) of the run alone.
"""

from __future__ import annotations

import textwrap

__all__ = ["FIRST_RUN", "LOOPS", "cascade_yaml", "cascade_bdsim", "cascade_first_run"]

#: Speed loops in the cascade (5 blocks each, the first a step, the others a gain:
#: 4 loops, 20 blocks).
LOOPS = 4

#: The motor's and controller's values (those of dc_motor.yaml).
_VALUES = dict(J=0.01, b=0.1, K=0.01, R=1.0, L=0.5, kp=100.0, ki=200.0, v_max=24.0)

#: The python engine's first run of the DC motor loop in a fresh process, timed inside
#: it (the model loaded before).
FIRST_RUN = textwrap.dedent("""
    import time
    from beltsync.diagram.resolve import load_model
    from beltsync.resources import find_diagram
    from beltsync.sim.run import simulate
    model = load_model(find_diagram("dc_motor"))
    wall, cpu = time.perf_counter(), time.process_time()
    result = simulate(model, engine="python", stop_time=10)
    print(result.time[-1])
    print(time.perf_counter() - wall, time.process_time() - cpu)
""")


def cascade_yaml(loops: int = LOOPS) -> str:
    """The cascade of the module docstring as a beltsync diagram (``5 * loops``
    blocks), ODE5 at 1 ms for 10 s, every loop's speed logged."""
    lines = ["diagram: motor_cascade",
             "description: a cascade of DC motor speed loops, for the first-run bench",
             "parameters:"]
    lines += [f"  {name}: {value!r}" for name, value in _VALUES.items()]
    lines += ["blocks:", "  reference: {type: step, step_time: 0, final: 1}"]
    wires, log = [], []
    for k in range(1, loops + 1):
        if k > 1:
            lines.append(f"  link{k}: {{type: gain, K: 1}}")
        lines += [f"  error{k}: {{type: sum, signs: \"+-\"}}",
                  f"  pi{k}: {{type: pid, kp: kp, ki: ki, kd: 0}}",
                  f"  amplifier{k}: {{type: saturation, lower: -v_max, upper: v_max}}",
                  f"  motor{k}:",
                  "    type: state_space",
                  "    A: [[-b/J, K/J], [-K/L, -R/L]]",
                  "    B: [[0], [1/L]]",
                  "    C: [[1, 0]]",
                  "    D: 0"]
        source = "reference.y" if k == 1 else f"link{k}.y"
        if k > 1:
            wires.append(f"  - motor{k - 1}.y -> link{k}.u")
        wires += [f"  - {source} -> error{k}.u1", f"  - motor{k}.y -> error{k}.u2",
                  f"  - error{k}.y -> pi{k}.u", f"  - pi{k}.y -> amplifier{k}.u",
                  f"  - amplifier{k}.y -> motor{k}.u"]
        log.append(f"  speed{k}: motor{k}.y")
    lines += ["wires:", *wires, "solver: {method: ode5, step: 1.0e-3, stop_time: 10}",
              "log:", *log]
    return "\n".join(lines) + "\n"


def cascade_first_run(path: str) -> str:
    """The python engine's first run of the cascade written at `path`, timed inside a
    fresh process."""
    return FIRST_RUN.replace('find_diagram("dc_motor")', repr(path))


def cascade_bdsim(loops: int = LOOPS) -> str:
    """The cascade in bdsim's blocks, run for 10 s at ``dt=1e-3`` (bdsim's own solver,
    scipy's RK45); the whole script is one fresh process's work."""
    body = [f"{name} = {value!r}" for name, value in _VALUES.items()]
    body += ["sim = bdsim.BDSim(animation=False, graphics=False, progress=False)",
             "bd = sim.blockdiagram()",
             "source = bd.STEP(T=0, off=0, on=1)"]
    for k in range(1, loops + 1):
        if k > 1:
            body += [f"link{k} = bd.GAIN(1.0)", f"bd.connect(motor{k - 1}, link{k})",
                     f"source = link{k}"]
        body += [f"error{k} = bd.SUM('+-')",
                 f"pi{k} = bd.LTI_SISO(num=[kp, ki], den=[1, 0])",
                 f"amplifier{k} = bd.CLIP(min=-v_max, max=v_max)",
                 f"motor{k} = bd.LTI_SS(A=np.array([[-b / J, K / J], [-K / L, -R / L]]), "
                 "B=np.array([[0.0], [1 / L]]), C=np.array([[1.0, 0.0]]), "
                 "D=np.array([[0.0]]))",
                 f"bd.connect(source, error{k}[0])", f"bd.connect(motor{k}, error{k}[1])",
                 f"bd.connect(error{k}, pi{k})", f"bd.connect(pi{k}, amplifier{k})",
                 f"bd.connect(amplifier{k}, motor{k})"]
    body += ["bd.compile(report=False)",
             "wall, cpu = time.perf_counter(), time.process_time()",
             "out = sim.run(bd, 10, dt=1e-3)",
             "print(out.t[-1])",
             "print(time.perf_counter() - wall, time.process_time() - cpu)"]
    return "import time\nimport numpy as np\nimport bdsim\n" + "\n".join(body) + "\n"
