"""What several commands share: the options that name a diagram, checks of option
values, the progress line."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from beltsync import api
from beltsync.errors import BeltsyncError

__all__ = ["add_model_arguments", "add_allow_path", "parse_set_options", "load_model", "positive",
           "out_dir", "tell", "print_summary"]


def add_model_arguments(parser, names: str = "joint_speed_loop, ...") -> None:
    """The command-line options that name a diagram, for every command that loads one:
    ``file`` (a path or a packaged diagram's name, `names` giving examples), ``--set``
    (read by :func:`parse_set_options`), ``--library``, ``--allow-path`` and
    ``--allow-python``."""
    parser.add_argument("file", help=f"a diagram YAML file, or a packaged diagram's name "
                        f"({names})")
    parser.add_argument("--set", action="append", metavar="BLOCK.PARAM=VALUE",
                        help="override a parameter (repeatable)")
    parser.add_argument("--library", action="append", default=[], metavar="DIR",
                        help="another folder of composite blocks (repeatable)")
    parser.add_argument("--allow-python", action="store_true",
                        help="let the diagram name Python functions to import and run "
                        "(python_function's module:function); refused otherwise")
    add_allow_path(parser)


def add_allow_path(parser) -> None:
    """``--allow-path DIR``: a folder data files may be in besides the folder of the
    file naming them (repeatable)."""
    parser.add_argument("--allow-path", action="append", default=[], metavar="DIR",
                        help="a folder the diagram's data files (from_data) may be read "
                        "from besides the diagram's own folder (repeatable)")


def parse_set_options(pairs) -> dict:
    """``--set`` options (``["block.param=value", ...]``) as ``{"block.param": "value"}``.

    Raises
    ------
    BeltsyncError
        ``--set 'PAIR': expected block.param=value`` for a pair without ``=``, key or
        value.
    """
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise BeltsyncError(f"--set {pair!r}: expected block.param=value")
        out[key.strip()] = value.strip()
    return out


def load_model(args):
    """The diagram named on the command line, with its ``--set``, ``--library`` and
    ``--allow-path`` and ``--allow-python`` (a :class:`beltsync.Model`)."""
    return api.load(args.file, set=parse_set_options(args.set), library=args.library,
                    allow_paths=args.allow_path, allow_python=args.allow_python)


def positive(text: str, option: str) -> float:
    """`text` as a positive, finite number, else a one-line refusal naming `option`."""
    try:
        value = float(text)
    except ValueError:
        raise BeltsyncError(f"{option} {text!r}: expected a number") from None
    if not value > 0 or value == float("inf"):
        raise BeltsyncError(f"{option} {text!r}: must be a positive number")
    return value


def out_dir(text: str) -> Path:
    """`text` as a folder to write into: an existing folder or one that can be made."""
    out = Path(text)
    probe = out
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise BeltsyncError(f"--out {text}: {probe} is a file, not a folder")
    return out


def tell(text: str) -> None:
    """A progress line for the user, on stderr (stdout may be JSON)."""
    print(f"beltsync: {text}", file=sys.stderr, flush=True)


def print_summary(analysis, files: list, as_json: bool, allow_nan: bool = True) -> None:
    """Print what an analysis (a run, a step or a Bode analysis) gives: its
    ``summary()`` with the ``files`` written as one JSON object, or its
    ``summary_text()`` and a line per file. `allow_nan` False: a NaN or infinity in
    the JSON is an error (``simulate --json`` promises strict JSON)."""
    if as_json:
        summary = analysis.summary()
        summary["files"] = [str(f) for f in files]
        print(json.dumps(summary, indent=2, allow_nan=allow_nan))
    else:
        print(analysis.summary_text())
        for f in files:
            print(f"  wrote {f}")
