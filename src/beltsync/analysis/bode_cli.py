"""``beltsync bode FILE``: frequency response and loop margins of a diagram.

Registered by the command line with ``add_parser(subparsers)``; :func:`main` runs it.
Prints the summary (or one JSON object with ``--json``); ``--out DIR`` writes the
figures (``NAME_bode.png`` of the inputs-to-outputs response, ``NAME_loop.png`` of the
loop), ``NAME_bode.json`` and ``NAME_bode.npz`` (the arrays).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from beltsync.diagram.scopes import add_model_arguments
from beltsync.diagram.scopes import parse_set_options as _overrides
from beltsync.errors import BeltsyncError

__all__ = ["add_parser", "main", "summary_of", "write_files", "out_folder"]


def add_parser(subparsers):
    """Add the ``bode`` subcommand to an argparse `subparsers`; returns its parser."""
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
    bode.set_defaults(run=main)
    return bode


def _omega(args):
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
    return np.logspace(np.log10(low), np.log10(high), args.points)


def out_folder(text, what: str = "--out") -> Path:
    """Folder `text`, made if missing; BeltsyncError if it is a file."""
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise BeltsyncError(f"{what} {text}: is a file, not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


def summary_of(name: str, response: dict | None, loop: dict | None) -> dict:
    """What ``--json`` prints (less ``files``): the reports without their arrays."""
    from beltsync.analysis import frequency
    summary = {"diagram": name}
    if response is not None:
        summary["response"] = frequency.json_summary(response)
    if loop is not None:
        summary["loop"] = frequency.json_summary(loop)
    return summary


def write_files(name: str, response: dict | None, loop: dict | None, out: Path) -> list:
    """Write the figures, ``NAME_bode.json`` and ``NAME_bode.npz`` into folder `out`
    (which exists); returns their paths."""
    from beltsync.analysis import frequency
    from beltsync.sim.results import write_atomic
    summary = summary_of(name, response, loop)
    files, arrays = [], {}
    if response is not None:
        files.append(frequency.bode_figure(response, out / f"{name}_bode.png"))
        arrays.update({f"response_{k}": v for k, v in response["series"].items()})
    if loop is not None:
        files.append(frequency.bode_figure(loop, out / f"{name}_loop.png"))
        arrays.update({f"loop_{k}": v for k, v in loop["series"].items()})
    files.append(write_atomic(out / f"{name}_bode.json",
                              lambda handle: json.dump(summary, handle, indent=2),
                              text=True))
    files.append(write_atomic(out / f"{name}_bode.npz",
                              lambda handle: np.savez(handle, **arrays)))
    return files


def main(args) -> int:
    """Run ``beltsync bode`` with parsed `args`; returns the exit status."""
    from beltsync.analysis import frequency
    from beltsync.diagram.resolve import load_model
    from beltsync.resources import find_diagram
    omega = _omega(args)
    model = load_model(find_diagram(args.file), _overrides(args.set), args.library,
                       allow_python=args.allow_python)
    response = (frequency.frequency_analysis(model, omega)
                if model.inputs and model.outputs else None)
    loop = frequency.loop_analysis(model, args.break_at, omega) if args.break_at else None
    if response is None and loop is None:
        raise BeltsyncError("the diagram has no inputs: and outputs: to give a frequency "
                            "response; name a loop with --break PATH", file=model.file)
    summary = summary_of(model.name, response, loop)
    files = write_files(model.name, response, loop, out_folder(args.out)) if args.out else []
    if args.json:
        summary["files"] = [str(f) for f in files]
        print(json.dumps(summary, indent=2))
    else:
        print(frequency.summary_text(response, loop))
        for f in files:
            print(f"  wrote {f}")
    return 0
