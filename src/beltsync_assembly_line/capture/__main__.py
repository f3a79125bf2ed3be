"""``python -m beltsync_assembly_line.capture STUDY.yaml [options]``: the command ``beltsync capture``
(:mod:`beltsync_assembly_line.cli.capture` says what it does)."""

from __future__ import annotations

import sys

from beltsync.cli import main as command


def main(argv=None) -> int:
    """``beltsync capture ARGV``; returns the exit status."""
    return command(["capture", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
