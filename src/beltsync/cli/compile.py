"""``beltsync compile FILE``: compile a diagram's fast path now, for the runs after it.

``engine="auto"`` runs a structure that is not compiled yet on the python engine when
that gives the first result sooner; this command compiles it (a run of two steps on the
compiled engine, :meth:`beltsync.Model.compile`) into the cache folder shared by every
later process.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from beltsync.cli.options import add_model_arguments, load_model
from beltsync.errors import BeltsyncError

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``compile`` on the command's `subparsers`."""
    command = subparsers.add_parser(
        "compile", help="compile a diagram's fast path now (cached for later runs)")
    add_model_arguments(command)
    command.add_argument("--solver", help="fixed-step solver (default the diagram's)")
    command.add_argument("--step", type=float, help="fixed step (s) (default the diagram's)")
    command.set_defaults(run=run)


def run(args) -> int:
    """Compile the diagram of `args`; one line on stderr says what was compiled."""
    model = load_model(args)
    name = Path(model.file).name
    info = model.fast_path(args.solver, args.step)
    method, step = info["method"], info["step"]
    if not info["fixed_step"]:
        raise BeltsyncError(f"--solver {method}: only fixed-step solvers (ode1..ode5) are "
                            "compiled")
    if not (math.isfinite(step) and step > 0):
        raise BeltsyncError(f"--step {args.step!r}: expected a positive, finite step (s)")
    if info["compiled"]:
        print(f"beltsync: {name}: the fast path ({method}, step {step:g} s) is "
              f"compiled already (cache {info['cache']})", file=sys.stderr, flush=True)
        return 0
    done = model.compile(method, step)
    if done["path"] != "compiled":
        raise BeltsyncError(f"{name}: the fast path cannot compile this diagram "
                            "(see the warning above); it runs on the python engine")
    print(f"beltsync: {name}: compiled the fast path ({method}, step {step:g} s) in "
          f"{done['seconds']:.1f} s; cached in {done['cache']} for later runs",
          file=sys.stderr, flush=True)
    return 0
