"""``beltsync simulate FILE``: run a diagram, print its summary, write its files."""

from __future__ import annotations

import sys

from beltsync import api
from beltsync.cli.check import EXAMPLES
from beltsync.cli.options import (add_model_arguments, load_model, positive,
                                  print_summary, tell)
from beltsync.errors import BeltsyncError, one_line

__all__ = ["add_command", "run", "check_solver"]

#: Exit status of a run that ended in trouble (``flag``, ``nonfinite``, ``failed``).
EXIT_TROUBLE = 3


def add_command(subparsers) -> None:
    """Register ``simulate`` on the command's `subparsers`."""
    simulate = subparsers.add_parser("simulate", help="run a diagram")
    add_model_arguments(simulate, EXAMPLES)
    simulate.add_argument("--solver", help="ode1..ode5, RK45, DOP853, LSODA")
    simulate.add_argument("--step", help="fixed step (s)")
    simulate.add_argument("--stop-time", help="stop time (s)")
    simulate.add_argument("--seed", type=int, help="the diagram's seed parameter")
    simulate.add_argument("--engine", choices=("auto", "compiled", "python", "reference"),
                          default="auto", help="auto (default: compiled if cached, else the "
                          "quicker of compiling and the python engine), "
                          "compiled, python or reference")
    simulate.add_argument("--out", metavar="DIR", help="write CSV, NPZ, JSON and figures here")
    simulate.add_argument("--json", action="store_true", help="print one JSON object")
    simulate.set_defaults(run=run)


def check_solver(text: str | None) -> str | None:
    """`text` if it names a solver, else a one-line refusal naming ``--solver``."""
    if text is not None:
        try:
            api.check_solver(text)
        except BeltsyncError as error:
            raise BeltsyncError(f"--solver: {error.message}") from None
    return text


def run(args) -> int:
    """Run the diagram of `args`; returns 0, or 3 for a run that ended in trouble
    (without ``--json``)."""
    if args.seed is not None and args.seed < 0:
        raise BeltsyncError(f"--seed {args.seed}: expected a whole number >= 0")
    check_solver(args.solver)
    model = load_model(args)
    step = positive(args.step, "--step") if args.step else None
    stop_time = positive(args.stop_time, "--stop-time") if args.stop_time else None
    result = model.simulate(engine=args.engine, solver=args.solver, step=step,
                            stop_time=stop_time, seed=args.seed, progress=tell)
    files = result.save(args.out) if args.out else []
    print_summary(result, files, args.json, allow_nan=False)
    if result.ok or args.json:
        return 0
    sys.stdout.flush()
    sys.stderr.write(f"beltsync: {one_line(result.model.file)}: the run ended with "
                     f"{result.stop_reason}: {one_line(result.message)}\n")
    return EXIT_TROUBLE
