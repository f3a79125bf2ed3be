"""``beltsync compile FILE``: compile a diagram's fast path now, for the runs after it.

``engine="auto"`` runs a structure that is not compiled yet on the python engine when
that gives the first result sooner (:mod:`beltsync.sim.auto`); this command compiles
it (a run of two steps on the compiled engine, which compiles the step loop and the
functions a run's end needs) into the cache folder shared by every later process.
"""

from __future__ import annotations

import math
import sys
import time

from beltsync.diagram.scopes import add_model_arguments, parse_set_options
from beltsync.errors import BeltsyncError

__all__ = ["add_command", "main"]


def add_command(subparsers) -> None:
    """Register ``compile`` on the ``beltsync`` command's `subparsers`."""
    command = subparsers.add_parser(
        "compile", help="compile a diagram's fast path now (cached for later runs)")
    add_model_arguments(command)
    command.add_argument("--solver", help="fixed-step solver (default the diagram's)")
    command.add_argument("--step", type=float, help="fixed step (s) (default the diagram's)")
    command.set_defaults(run=main)


def main(args) -> int:
    """Compile the diagram of `args`; one line on stderr says what was compiled."""
    from beltsync.diagram.resolve import load_model
    from beltsync.numerics import get_solver, is_fixed_step
    from beltsync.resources import find_diagram
    from beltsync.sim.cache import cache_dir, is_compiled
    from beltsync.sim.layout import make_layout
    from beltsync.sim.run import simulate
    path = find_diagram(args.file)
    model = load_model(path, parse_set_options(args.set), args.library,
                       allow_python=args.allow_python)
    method, _ = get_solver(args.solver or model.solver.method)
    if not is_fixed_step(method):
        raise BeltsyncError(f"--solver {method}: only fixed-step solvers (ode1..ode5) are "
                            "compiled")
    step = float(args.step if args.step is not None else model.solver.step)
    if not (math.isfinite(step) and step > 0):
        raise BeltsyncError(f"--step {args.step!r}: expected a positive, finite step (s)")
    layout = make_layout(model, step)
    if is_compiled(model, layout, method):
        print(f"beltsync: {path.name}: the fast path ({method}, step {step:g} s) is "
              f"compiled already (cache {cache_dir()})", file=sys.stderr, flush=True)
        return 0
    start = time.perf_counter()
    result = simulate(model, engine="compiled", solver=method, step=step,
                      stop_time=2 * step)
    seconds = time.perf_counter() - start
    if result.path != "compiled":
        raise BeltsyncError(f"{path.name}: the fast path cannot compile this diagram "
                            "(see the warning above); it runs on the python engine")
    print(f"beltsync: {path.name}: compiled the fast path ({method}, step {step:g} s) in "
          f"{seconds:.1f} s; cached in {cache_dir()} for later runs", file=sys.stderr,
          flush=True)
    return 0
