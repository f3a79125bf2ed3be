"""``beltsync ARGV`` run in the test process, for the tests of every layer (tests/ is
on the path through ``pythonpath`` in pyproject.toml)."""

import contextlib
import io

from beltsync.cli import main


def run_cli(*argv) -> tuple[int, str, str]:
    """``beltsync ARGV`` in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exit_:            # argparse's usage errors
            status = exit_.code
    return status, out.getvalue(), err.getvalue()
