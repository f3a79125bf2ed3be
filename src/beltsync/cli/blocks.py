"""``beltsync blocks``: every block type, its ports, states and parameters."""

from __future__ import annotations

import json

from beltsync import api

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``blocks`` on the command's `subparsers`."""
    blocks = subparsers.add_parser("blocks", help="list every block type")
    shown = blocks.add_mutually_exclusive_group()
    shown.add_argument("--json", action="store_true", help="print JSON")
    shown.add_argument("--markdown", action="store_true",
                       help="print the block reference as Markdown (docs/blocks.md)")
    blocks.set_defaults(run=run)


def run(args) -> int:
    """Print every block type (one JSON list with ``--json``, the Markdown reference
    with ``--markdown``); returns 0."""
    if args.markdown:
        print(api.block_reference())
        return 0
    described = api.block_types()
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
        if d.get("zero_crossings"):
            print(f"    zero crossings  {d['zero_crossings']}")
        print()
    return 0
