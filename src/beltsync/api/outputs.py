"""File names of the outputs the API (and so the command line) writes.

Two signals must never share a file: logged labels ``a.b`` and ``a_b`` both become
``a_b.png`` once made safe for a file name, so a second figure would silently replace
the first. :func:`unique_names` refuses such a set before anything is written.
"""

from __future__ import annotations

from beltsync.errors import DiagramError

__all__ = ["safe_name", "unique_names"]


def safe_name(label: str) -> str:
    """`label` with every character other than a letter, digit, ``_`` or ``-``
    replaced by ``_`` (the rule of the signal figures' file names)."""
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in label)


def unique_names(labels, name=safe_name, what: str = "log labels",
                 file: str | None = None) -> dict:
    """``{label: name(label)}``, checked to be one file per label.

    Raises
    ------
    DiagramError
        Naming the two labels that would be written to the same file.
    """
    seen, out = {}, {}
    for label in labels:
        target = name(label)
        key = target.lower()          # case-insensitive file systems (macOS, Windows)
        if key in seen:
            raise DiagramError(f"{what} {seen[key]!r} and {label!r} would both be written "
                               f"to {target!r}; rename one", file=file, field="log")
        seen[key] = label
        out[label] = target
    return out

