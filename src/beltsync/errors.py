"""Errors that reach the user as one clear line.

Every error a user can cause (bad YAML, a bad parameter, a bad command-line argument)
is a :class:`BeltsyncError`. The command line prints ``str(error)`` and exits with
status 2; nothing else is printed, no traceback.

The message format is ``FILE:LINE: FIELD: what is wrong; what was expected``, with the
parts that are unknown left out.
"""

from __future__ import annotations

import re

__all__ = ["BeltsyncError", "ParameterError", "SignalError", "DiagramError",
           "SimulationError", "brief", "one_line"]


class BeltsyncError(Exception):
    """Base class of every error caused by the user's input.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    file : str, optional
        The file the error is in.
    line : int, optional
        1-based line number in `file`.
    field : str, optional
        Dotted path of the offending field, for example ``blocks.arm.params.m1``.
    """

    def __init__(self, message: str, *, file: str | None = None,
                 line: int | None = None, field: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.field = field

    def __str__(self) -> str:
        where = ""
        if self.file is not None:
            where = str(self.file)
            if self.line is not None:
                where += f":{self.line}"
            where += ": "
        field = f"{self.field}: " if self.field else ""
        return one_line(f"{where}{field}{self.message}")


class ParameterError(BeltsyncError):
    """A block parameter is unknown, of the wrong shape, or outside its domain."""


class SignalError(BeltsyncError):
    """A signal has the wrong size or an unknown name."""


class DiagramError(BeltsyncError, ValueError):
    """A diagram or composite block is malformed."""


class SimulationError(BeltsyncError):
    """A simulation could not be set up (bad solver, step or stop time)."""


# Characters that end a line for str.splitlines (or a terminal), and other controls.
_BREAKS = re.compile("[\x00-\x1f\x7f\x85\u2028\u2029]")


def one_line(text: str) -> str:
    """`text` with line breaks and control characters written as escapes (``\\n``),
    so that a name or a file name a user wrote cannot split the one line of an error."""
    return _BREAKS.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), text)


def brief(value, width: int = 60) -> str:
    """``repr(value)`` on one line, cut to about `width` characters (``...`` marks the
    cut), for quoting a user's value in a message without echoing a megabyte of it."""
    if hasattr(value, "tolist"):           # numpy arrays and scalars: as lists, numbers
        value = value.tolist()
    text = " ".join(repr(value).split())
    return text if len(text) <= width else text[:width - 3] + "..."
