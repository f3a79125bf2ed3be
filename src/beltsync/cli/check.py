"""``beltsync check FILE``: load and check a diagram, print its connection table."""

from __future__ import annotations

from beltsync.cli.options import add_model_arguments, load_model

__all__ = ["add_command", "run"]

#: Packaged diagrams named in the help of the commands that load one.
EXAMPLES = "engagement, joint_speed_loop, dc_motor, ..."


def add_command(subparsers) -> None:
    """Register ``check`` on the command's `subparsers`."""
    check = subparsers.add_parser("check", help="validate a diagram and print its "
                                  "connections")
    add_model_arguments(check, EXAMPLES)
    check.set_defaults(run=run)


def run(args) -> int:
    """Print the connection table of the diagram of `args`; returns 0."""
    print(load_model(args).connections())
    return 0
