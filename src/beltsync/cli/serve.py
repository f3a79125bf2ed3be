"""``beltsync serve FILE [--port N] [--host ADDRESS]``: the view of a diagram, served
on this computer and rebuilt whenever its files are saved (docs/view.md)."""

from __future__ import annotations

from beltsync import api
from beltsync.cli.check import EXAMPLES
from beltsync.cli.options import add_model_arguments, parse_set_options, tell
from beltsync.cli.view import ENGINES
from beltsync.errors import BeltsyncError, one_line

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``serve`` on the command's `subparsers`."""
    parser = subparsers.add_parser("serve", help="serve a diagram's view on this "
                                   "computer, rebuilt whenever its file is saved "
                                   "(docs/view.md)")
    add_model_arguments(parser, EXAMPLES)
    parser.add_argument("--port", type=int, default=8765,
                        help="the port (default 8765; 0: any free one)")
    parser.add_argument("--host", default="127.0.0.1",
                        help="a loopback address to listen on (default 127.0.0.1; "
                        "others are refused)")
    parser.add_argument("--engine", choices=ENGINES, default="auto",
                        help="as for simulate (default auto)")
    parser.set_defaults(run=run)


def run(args) -> int:
    """Serve the view of the diagram of `args` until interrupted; returns 0."""
    if not 0 <= args.port <= 65535:
        raise BeltsyncError(f"--port {args.port}: expected a whole number 0..65535")
    overrides = parse_set_options(args.set)

    def ready(server):
        tell(f"serving {server.url} (Ctrl-C to stop); rebuilt when "
             f"{one_line(args.file)} is saved")
    api.serve(args.file, set=overrides, library=args.library, host=args.host,
              port=args.port, engine=args.engine, progress=tell, ready=ready,
              allow_paths=args.allow_path)
    return 0
