"""``beltsync bode FILE``: frequency response and loop margins of a diagram.

Prints the summary (or one JSON object with ``--json``); ``--out DIR`` writes the
figures (``NAME_bode.png`` of the inputs-to-outputs response, ``NAME_loop.png`` of the
loop), ``NAME_bode.json`` and ``NAME_bode.npz`` (the arrays).
"""

from __future__ import annotations

from pathlib import Path

from beltsync import api
from beltsync.cli.options import add_model_arguments, load_model, print_summary
from beltsync.errors import BeltsyncError

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``bode`` on the command's `subparsers`."""
    bode = subparsers.add_parser("bode", help="frequency response of the linearized "
                                 "diagram, and margins of a loop")
    add_model_arguments(bode)
    bode.add_argument("--break", dest="break_at", metavar="PATH",
                      help="break the loop at this signal (block.port or block.port[k]) "
                      "and give its gain and phase margins")
    bode.add_argument("--omega", nargs=2, metavar=("MIN", "MAX"),
                      help="frequency range (rad/s; default: around the poles)")
    bode.add_argument("--points", type=int, default=400, help="frequencies (400)")
    bode.add_argument("--out", metavar="DIR", help="write figures, JSON and NPZ here")
    bode.add_argument("--json", action="store_true", help="print one JSON object")
    bode.set_defaults(run=run)


def _omega(args):
    """The frequencies of ``--omega MIN MAX`` and ``--points`` (None: the default)."""
    if args.points < 2:
        raise BeltsyncError(f"--points {args.points}: expected at least 2")
    if not args.omega:
        return None
    try:
        low, high = (float(v) for v in args.omega)
    except ValueError:
        raise BeltsyncError(f"--omega {' '.join(args.omega)}: expected two numbers "
                            "(rad/s)") from None
    if not (0 < low < high < float("inf")):
        raise BeltsyncError(f"--omega {' '.join(args.omega)}: expected 0 < MIN < MAX")
    return api.frequency_grid(low, high, args.points)


def run(args) -> int:
    """Run ``beltsync bode`` with parsed `args`; returns the exit status."""
    omega = _omega(args)
    model = load_model(args)
    if not (model.inputs and model.outputs) and not args.break_at:
        raise BeltsyncError("the diagram has no inputs: and outputs: to give a frequency "
                            "response; name a loop with --break PATH", file=model.file)
    analysis = model.bode(args.break_at or None, omega)
    if args.out and Path(args.out).exists() and not Path(args.out).is_dir():
        raise BeltsyncError(f"--out {args.out}: is a file, not a folder")
    files = analysis.save(args.out) if args.out else []
    print_summary(analysis, files, args.json)
    return 0
