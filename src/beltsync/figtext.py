"""User-supplied text in matplotlib figures, drawn as it is written.

Descriptions, log labels, run names, units and block names come from diagram and study
files. matplotlib would read ``$...$`` in them as mathtext (and raise on an unknown
``\\macro``), and would happily lay out a 20000-word name as one line many metres long.
:func:`literal` makes such a text safe for any matplotlib text argument (titles, axis
labels, legend entries, ``ax.text``): one line, at most `limit` characters, and every
``$`` escaped so that nothing is parsed as math.
"""

from __future__ import annotations

__all__ = ["literal", "shorten", "TEXT_LIMIT"]

#: Characters kept of a user text in a figure by default (longer ones end in "...").
TEXT_LIMIT = 80


def shorten(text, limit: int = TEXT_LIMIT) -> str:
    """`text` on one line (runs of white space and control characters become one
    space), cut to at most `limit` characters, the cut marked by an ellipsis."""
    text = "" if text is None else str(text)
    if len(text) > 4 * limit + 64:          # bounded work on huge inputs
        text = text[: 4 * limit + 64]
    text = " ".join("".join(c if c.isprintable() else " " for c in text).split())
    if len(text) > limit:
        text = text[: max(1, limit - 1)].rstrip() + "\u2026"
    return text


def literal(text, limit: int = TEXT_LIMIT) -> str:
    """`text` shortened (:func:`shorten`) and escaped so that matplotlib draws it
    literally: ``$`` becomes ``\\$`` (matplotlib then shows a plain dollar and never
    enters mathtext; backslashes outside math are drawn as they are)."""
    return shorten(text, limit).replace("$", r"\$")
