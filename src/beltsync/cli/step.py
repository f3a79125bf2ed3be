"""``beltsync step FILE``: linearize a loop at rest and show its unit step responses."""

from __future__ import annotations


from beltsync.cli.check import EXAMPLES
from beltsync.cli.options import (add_model_arguments, load_model, out_dir, positive,
                                  print_summary)

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``step`` on the command's `subparsers`."""
    step = subparsers.add_parser("step", help="linearize a loop at rest and show its unit "
                                 "step responses (Figures 7-8)")
    add_model_arguments(step, EXAMPLES)
    step.add_argument("--output", help="the output paired with the inputs (default: the "
                      "first with as many elements)")
    step.add_argument("--stop-time", help="length of the responses (s)")
    step.add_argument("--small-step", default="0.01",
                      help="step of the nonlinear overlay, input units (0.01)")
    step.add_argument("--engine", choices=("compiled", "python", "reference"),
                      default="python", help="engine of the nonlinear overlay (python: no "
                      "compile time for a short run)")
    step.add_argument("--no-overlay", action="store_true",
                      help="skip the nonlinear simulation")
    step.add_argument("--out", metavar="DIR", help="write figures, JSON and NPZ here")
    step.add_argument("--json", action="store_true", help="print one JSON object")
    step.set_defaults(run=run)


def run(args) -> int:
    """The step analysis of the diagram of `args`; returns 0."""
    out = out_dir(args.out) if args.out else None
    model = load_model(args)
    stop_time = positive(args.stop_time, "--stop-time") if args.stop_time else None
    small_step = positive(args.small_step, "--small-step")
    analysis = model.step(output=args.output, stop_time=stop_time, small_step=small_step,
                          engine=args.engine, nonlinear=not args.no_overlay)
    files = analysis.save(out) if out is not None else []
    print_summary(analysis, files, args.json)
    return 0
