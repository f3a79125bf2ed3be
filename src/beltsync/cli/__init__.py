"""The ``beltsync`` command: one module per command (:data:`COMMAND_MODULES`), each
calling only :mod:`beltsync.api`; this module parses, runs and turns every way out into
an exit status.

Exit statuses (README "What is promised", docs/diagrams.md "What is checked, and the
errors"), each failure one line on stderr and never a traceback:

- 0: done (a run ended at its stop time or stop condition; with ``--json`` also a run
  that ended in trouble: the JSON's ``stop_reason`` and ``message`` say so);
- 1: stdout was closed by its reader (``beltsync check FILE | head``);
- 2: bad input (``FILE:LINE: FIELD: what is wrong``, or a bad option);
- 3: a run ended in trouble (``flag``, ``nonfinite``, ``failed``): the line names the
  block, signal and time; ``--out`` files are written all the same;
- 70: an internal error (a bug of beltsync: ``beltsync: internal error: ...; please
  report``);
- 130: interrupted.

Python warnings raised while a command runs (numpy, python-control, numba) never reach
stderr; an internal error's line quotes the first.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings

from beltsync import extensions
from beltsync.errors import BeltsyncError, one_line
from beltsync.version import __version__

__all__ = ["main", "EXIT_OK", "EXIT_INPUT", "EXIT_TROUBLE", "EXIT_INTERNAL"]

#: Exit statuses (see the module docstring).
EXIT_OK, EXIT_INPUT, EXIT_TROUBLE, EXIT_INTERNAL = 0, 2, 3, 70


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"beltsync: {message} (see 'beltsync --help')\n")
        raise SystemExit(2)


#: The commands, in the order ``beltsync --help`` lists them: one module each, with
#: ``add_command(subparsers)``, which calls ``subparsers.add_parser(...)`` and sets
#: ``run=`` (a function of the parsed arguments returning the exit status) with
#: ``set_defaults``. Errors it raises as :class:`~beltsync.errors.BeltsyncError` end in
#: one line and exit status 2. Each imports the standard library, ``beltsync.api``
#: (whose names load their modules on first use), ``beltsync.errors`` and
#: ``beltsync.cli.options`` only, so building the parser is cheap; what a command
#: needs is imported when it runs.
COMMAND_MODULES: tuple[str, ...] = tuple(f"beltsync.cli.{name}" for name in (
    "blocks", "check", "draw", "view", "serve", "simulate", "step", "bode",
    "report", "bench", "schema", "sweep", "compile", "tune"))

#: The extension point of commands added by other distributions (the paper's
#: application adds ``reproduce`` and ``capture``): each entry point names a module
#: with ``add_command(subparsers)`` as above; they follow the toolbox's commands, in the
#: order of their names.
COMMANDS_GROUP = "beltsync.commands"


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="beltsync", description="Block-diagram control-systems toolbox.")
    parser.add_argument("--version", action="version", version=f"beltsync {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_command(sub)
    for module in extensions.entries(COMMANDS_GROUP).values():
        module.add_command(sub)
    return parser


class _Warnings:
    """Python warnings of a command: counted, the first kept, none printed (the
    ``showwarning`` of :func:`main`; nothing is stored per warning, so a run warning at
    every step costs no memory)."""

    def __init__(self):
        self.count, self.first = 0, ""

    def show(self, message, category, filename, lineno, file=None, line=None):
        self.count += 1
        if not self.first:
            self.first = f"{category.__name__}: {message}"


def _internal_error(error: BaseException, caught: _Warnings) -> str:
    """The one line of an unexpected exception (a bug): its class and message, cut."""
    def cut(text: str, width: int) -> str:
        text = " ".join(text.split())
        return text if len(text) <= width else text[:width - 3] + "..."
    text = str(error)
    what = type(error).__name__ + (f": {cut(text, 200)}" if text else "")
    if caught.first:
        what += f" (after the warning {cut(caught.first, 120)})"
    return f"beltsync: internal error: {one_line(what)}; please report it\n"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (see the module docstring)."""
    caught = _Warnings()
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = caught.show
        try:
            parser = _parser()          # imports the commands' modules
        except BeltsyncError as error:  # an extension that does not load: one line
            sys.stderr.write(f"beltsync: {error}\n")
            return EXIT_INPUT
        except Exception as error:      # noqa: BLE001 - a bug: one line
            sys.stderr.write(_internal_error(error, caught))
            return EXIT_INTERNAL
        args = parser.parse_args(argv)  # its refusals: one line, SystemExit(2)
        return _run(args, caught)


def _run(args, caught: _Warnings) -> int:
    """`args.run(args)` with every way out turned into an exit status and one line."""
    try:
        status = args.run(args)
        sys.stdout.flush()   # inside the try: a closed pipe shows up here
        return status
    except BrokenPipeError:
        # the reader went away (beltsync check FILE | head): stop quietly, and keep
        # Python from complaining again when it flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except BeltsyncError as error:
        sys.stderr.write(f"beltsync: {error}\n")
        # bad input, or (a user's callable failing in a run) trouble in a run
        return getattr(error, "exit_status", EXIT_INPUT)
    except OSError as error:
        # a file that cannot be written (--out into a file, a full disk): one line
        sys.stderr.write(f"beltsync: {one_line(str(error))}\n")
        return EXIT_INPUT
    except KeyboardInterrupt as error:
        # a sweep says what it kept on disk (beltsync.sweep.SweepInterrupted)
        said = one_line(str(error)) if str(error) else ""
        sys.stderr.write(f"beltsync: interrupted{': ' + said if said else ''}\n")
        return 130
    except Exception as error:   # noqa: BLE001 - a bug: one line, never a traceback
        sys.stderr.write(_internal_error(error, caught))
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
