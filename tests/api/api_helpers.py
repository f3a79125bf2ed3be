"""Helpers of the public-API tests (a module of its own: tests/diagram has a conftest
too, so ``from conftest import`` would be ambiguous)."""

import contextlib
import io
from pathlib import Path

from beltsync.cli import main

ROOT = Path(__file__).resolve().parents[2]


def cli(*argv) -> tuple[int, str, str]:
    """``beltsync ARGV`` in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exit_:
            status = exit_.code
    return status, out.getvalue(), err.getvalue()
