"""The ``beltsync`` command.

Every error the user can cause ends with one line on stderr naming the file, line and
field, and exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from beltsync.errors import BeltsyncError

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"beltsync: {message} (see 'beltsync --help')\n")
        raise SystemExit(2)


def _overrides(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise BeltsyncError(f"--set {pair!r}: expected block.param=value")
        out[key.strip()] = value.strip()
    return out


def _cmd_blocks(args) -> int:
    from beltsync.primitives.base import block_types
    described = [kind.describe() for kind in block_types().values()]
    if args.json:
        print(json.dumps(described, indent=2))
        return 0
    for d in described:
        head = f"{d['name']}: {d['summary']}"
        if d["equations"]:
            head += f" [{d['equations']}]"
        print(head)
        for kind in ("inputs", "outputs", "states"):
            for s in d[kind]:
                extra = f" <- {', '.join(s['feedthrough'])}" if s.get("feedthrough") else ""
                print(f"    {kind[:-1]:6s} {s['name']}[{s['size']}] ({s['unit']}){extra}"
                      f"  {s['description']}")
        for p in d["params"]:
            default = p["default"]
            print(f"    param  {p['name']} = {default!r} ({p['unit']}, {p['domain']})"
                  f"  {p['description']}")
        print()
    return 0


def _cmd_check(args) -> int:
    from beltsync.diagram.check import connection_table
    from beltsync.diagram.resolve import load_model
    model = load_model(args.file, _overrides(args.set), args.library)
    print(connection_table(model))
    return 0


def _cmd_draw(args) -> int:
    from beltsync.diagram.draw import draw_model
    from beltsync.diagram.resolve import load_model
    model = load_model(args.file, _overrides(args.set), args.library)
    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise BeltsyncError(f"-o {args.output}: expected a .png, .pdf or .svg file")
    draw_model(model, out, expand=args.expand)
    print(f"wrote {out}")
    return 0


def _parser() -> argparse.ArgumentParser:
    from beltsync import __version__
    parser = _Parser(prog="beltsync", description="Block-diagram control-systems toolbox.")
    parser.add_argument("--version", action="version", version=f"beltsync {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    blocks = sub.add_parser("blocks", help="list every block type")
    blocks.add_argument("--json", action="store_true", help="print JSON")
    blocks.set_defaults(run=_cmd_blocks)

    def model_args(p):
        p.add_argument("file", help="a diagram YAML file")
        p.add_argument("--set", action="append", metavar="BLOCK.PARAM=VALUE",
                       help="override a parameter (repeatable)")
        p.add_argument("--library", action="append", default=[], metavar="DIR",
                       help="another folder of composite blocks (repeatable)")

    check = sub.add_parser("check", help="validate a diagram and print its connections")
    model_args(check)
    check.set_defaults(run=_cmd_check)

    draw = sub.add_parser("draw", help="draw a diagram")
    model_args(draw)
    draw.add_argument("-o", "--output", required=True, help="FILE.png, .pdf or .svg")
    draw.add_argument("--expand", action="store_true", help="draw composites' insides")
    draw.set_defaults(run=_cmd_draw)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except BeltsyncError as error:
        sys.stderr.write(f"beltsync: {error}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("beltsync: interrupted\n")
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
