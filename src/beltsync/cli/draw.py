"""``beltsync draw FILE -o FILE.png|.svg|.pdf [--layout-json]``: the block diagram."""

from __future__ import annotations

import json
from pathlib import Path

from beltsync import api
from beltsync.cli.check import EXAMPLES
from beltsync.cli.options import add_model_arguments, load_model
from beltsync.errors import BeltsyncError

__all__ = ["add_command", "run"]

#: File types the drawing is written as.
FORMATS = (".png", ".svg", ".pdf")


def add_command(subparsers) -> None:
    """Register ``draw`` on the command's `subparsers`."""
    parser = subparsers.add_parser("draw", help="draw a diagram")
    add_model_arguments(parser, EXAMPLES)
    parser.add_argument("-o", "--output", help="FILE.png, .svg or .pdf")
    parser.add_argument("--expand", action="store_true",
                        help="draw composites' insides, each in a frame")
    parser.add_argument("--layout-json", action="store_true",
                        help="print the layout (boxes, port labels, text boxes, wire "
                             "polylines; pt from the figure's bottom left) as JSON")
    parser.add_argument("--page", metavar="PAGE",
                        help="wrap the drawing into bands when it does not fit PAGE at "
                             "its natural size: a4, a4-landscape, a3, a3-landscape, "
                             "letter, letter-landscape (less 10 mm margins) or "
                             "WIDTHxHEIGHT in mm (default: a4-landscape, and only "
                             "drawings wider than 2:1 are wrapped)")
    parser.add_argument("--max-aspect", metavar="RATIO",
                        help="wrap the drawing into bands until width/height <= RATIO")
    parser.add_argument("--bands", metavar="N",
                        help="draw the diagram's own level in N bands (1: never wrap)")
    parser.set_defaults(run=run)


def _band_options(args) -> dict:
    """--page, --max-aspect and --bands, checked (ValueError: one line)."""
    if args.page is not None:
        api.check_page(args.page)
    max_aspect = bands = None
    if args.max_aspect is not None:
        try:
            max_aspect = float(args.max_aspect)
        except ValueError:
            max_aspect = float("nan")
        if not 0 < max_aspect < float("inf"):
            raise ValueError(f"--max-aspect {args.max_aspect!r}: expected a positive number")
    if args.bands is not None:
        try:
            bands = int(args.bands)
        except ValueError:
            bands = 0
        if bands < 1:
            raise ValueError(f"--bands {args.bands!r}: expected a whole number, 1 or more")
    return {"page": args.page, "max_aspect": max_aspect, "bands": bands}


def _draw(model, args) -> str:
    """Write the drawing and/or return the layout JSON: the text to print. Raises
    ValueError (one line) on bad options, before anything is written."""
    if not args.output and not args.layout_json:
        raise ValueError("draw: give -o FILE.png/.svg/.pdf, --layout-json, or both")
    options = _band_options(args)
    lines = []
    if args.output:
        out = Path(args.output)
        if out.suffix.lower() not in FORMATS:
            raise ValueError(f"-o {args.output}: expected a .png, .pdf or .svg file")
        model.draw(out, expand=args.expand, **options)
        if not args.layout_json:
            lines.append(f"wrote {out}")
    if args.layout_json:
        lines.append(json.dumps(model.layout(args.expand, **options), indent=1))
    return "\n".join(lines)


def run(args) -> int:
    """Draw the diagram of `args`; returns 0."""
    model = load_model(args)
    try:
        text = _draw(model, args)
    except BeltsyncError:
        raise
    except ValueError as exc:   # the drawing's own refusals (an unknown suffix, ...)
        raise BeltsyncError(str(exc)) from None
    print(text)
    return 0
