"""Every user error leaves the public API as a :class:`beltsync.DiagramError`.

The layers below raise several classes of :class:`~beltsync.errors.BeltsyncError`
(parameter, signal, simulation, analysis errors). A Python user catches one class,
``beltsync.DiagramError`` (a ``ValueError``), whose ``str()`` is the line the command
line prints after ``beltsync:``.
"""

from __future__ import annotations

import functools

from beltsync.errors import BeltsyncError, DiagramError

__all__ = ["user_errors", "as_diagram_error"]


def as_diagram_error(error: BeltsyncError) -> DiagramError:
    """`error` as a :class:`DiagramError` with the same file, line, field and message
    (`error` itself if it already is one)."""
    if isinstance(error, DiagramError):
        return error
    converted = DiagramError(error.message, file=error.file, line=error.line,
                             field=error.field)
    converted.__cause__ = error
    if hasattr(error, "exit_status"):       # trouble in a run (a user's callable)
        converted.exit_status = error.exit_status
    return converted


def user_errors(function):
    """Decorator: a :class:`BeltsyncError` raised inside `function` leaves it as a
    :class:`DiagramError` (same message)."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except BeltsyncError as error:
            converted = as_diagram_error(error)
            if converted is error:
                raise
            raise converted from error
    return wrapper
