"""Simulate the paper's engagement (configuration 1) and plot Figures 9-13.

    python examples/engagement_figures.py [OUT_FOLDER]

Loads the packaged diagram by name, runs it (the compiled fast path: the first run of
a new installation compiles for 20-40 s, later runs load the machine code), and draws the
figures from the result's arrays with matplotlib.
"""

import sys
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")                  # no window: the figures go to files
import matplotlib.pyplot as plt  # noqa: E402

import beltsync  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples")
out.mkdir(parents=True, exist_ok=True)

model = beltsync.load("engagement")            # configuration 1, seed 1
result = model.simulate()
print(result.message)
print(f"engagement time {result.metrics['engagement_time_s']:.4f} s, "
      f"largest tip speed {result.metrics['vP_max_m_s']:.2f} m/s")

t = result.time
tip, slot = result["tip_position"], result["slot_position"]

fig, ax = plt.subplots(figsize=(5, 5))             # Figure 9: the paths
ax.plot(slot[:, 0], slot[:, 1], label="slot S")
ax.plot(tip[:, 0], tip[:, 1], label="tip P")
ax.plot([0], [0], "ko")
ax.set(xlabel="x (m)", ylabel="y (m)", title="Figure 9: engagement geometry",
       aspect="equal")
ax.legend()
fig.savefig(out / "figure9.png", dpi=100)

panels = [(10, "tip_speed", "tip speed (m/s)", 1.0),
          (11, "theta", "joint angles (deg)", 180 / np.pi),
          (12, "theta_dot", "joint speeds (rad/s)", 1.0),
          (13, "theta_ddot", "joint accelerations (rad/s^2)", 1.0)]
for number, label, ylabel, scale in panels:
    fig, ax = plt.subplots(figsize=(6, 3.5))
    values = result[label] * scale                 # shape (n, size)
    for k in range(values.shape[1]):
        ax.plot(t, values[:, k], label=f"joint {k + 1}" if values.shape[1] > 1 else None)
    ax.set(xlabel="t (s)", ylabel=ylabel, title=f"Figure {number}: {ylabel}")
    if values.shape[1] > 1:
        ax.legend()
    ax.grid(alpha=0.3)
    fig.savefig(out / f"figure{number}.png", dpi=100)
plt.close("all")
print(f"wrote Figures 9-13 into {out}")
