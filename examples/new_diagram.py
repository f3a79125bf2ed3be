"""Write a new diagram in Python, save it as YAML, linearize it and compare its step
response with python-control's.

    python examples/new_diagram.py [OUT_FOLDER]

The diagram: a mass-spring-damper (m x'' + c x' + k x = F) built from primitive blocks,
an integrator each for speed and position, closed through gains. Its linearization must
be the transfer function 1 / (m s^2 + c s + k).
"""

import sys
from pathlib import Path

import control as ct
import numpy as np

import beltsync

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples")
out.mkdir(parents=True, exist_ok=True)

d = beltsync.Diagram("spring_mass", description="m x'' + c x' + k x = F",
                     parameters={"m": 2.0, "c": 1.2, "k": 8.0})
d.add("forces", "sum", signs="+--")              # F - c v - k x
d.add("accel", "gain", K="1/m")
d.add("speed", "integrator")
d.add("position", "integrator")
d.add("damping", "gain", K="c")
d.add("spring", "gain", K="k")
d.connect("accel.y", "speed.u").connect("speed.y", "position.u", "damping.u")
d.connect("position.y", "spring.u")
d.connect("forces.y", "accel.u").connect("damping.y", "forces.u2")
d.connect("spring.y", "forces.u3")
d.input("F", "forces.u1").output("x", "position.y")
d.solver(method="ode5", step=1e-3, stop_time=10).log("position.y", label="x")

path = d.save(out / "spring_mass.yaml")
print(f"wrote {path}")

model = beltsync.load(path)                       # the saved file, checked
linear = model.linearize()
print(linear)

expected = ct.tf([1], [2.0, 1.2, 8.0])            # 1 / (m s^2 + c s + k)
t = np.linspace(0, 10, 1001)
ours = ct.step_response(linear, t).outputs
theirs = ct.step_response(expected, t).outputs
difference = float(np.max(np.abs(ours - theirs)))
print(f"largest difference of the step responses: {difference:.2e}")
# two exact realisations of one transfer function: round-off only
assert difference < 1e-9, difference

# the nonlinear simulation of a unit force step agrees too (ODE5 at 1 ms)
result = model.simulate(inputs=[1.0])
simulated = np.interp(t, result.time, result["x"][:, 0])
print(f"simulation vs linear step: {np.max(np.abs(simulated - theirs)):.2e}")
assert np.max(np.abs(simulated - theirs)) < 1e-6
