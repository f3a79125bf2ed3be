"""``beltsync schema KIND``: the JSON Schema of a diagram, composite-block or study
file."""

from __future__ import annotations

import json

from beltsync import api

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``schema`` on the command's `subparsers`."""
    schema = subparsers.add_parser("schema", help="print the JSON Schema of a diagram, "
                                   "composite-block or study file")
    schema.add_argument("kind", choices=("diagram", "block", "study"))
    schema.set_defaults(run=run)


def run(args) -> int:
    """Print the schema; returns 0."""
    print(json.dumps(api.json_schema(args.kind), indent=2))
    return 0
