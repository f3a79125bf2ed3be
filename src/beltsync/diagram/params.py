"""Evaluating raw parameter values from YAML: numbers, expressions, lists, words.

A raw value is what YAML gave: a number, a bool, a string or a (nested) list. Strings
are expressions (:mod:`beltsync.diagram.expressions`) evaluated in the scope of the
model's parameters, with one exception: a bare word that names nothing in scope
(``friction: physical``) is taken as the word itself, for parameters whose value is a
choice or a text.
"""

from __future__ import annotations

import re

import numpy as np

from beltsync.diagram.expressions import CONSTANTS, ExpressionError, evaluate
from beltsync.errors import DiagramError

__all__ = ["evaluate_raw", "WORD"]

#: A bare word: a name, or a choice such as ``physical``.
WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def evaluate_raw(raw, scope: dict, *, file: str, line: int | None, field: str,
                 words: bool = True, text: bool = False):
    """Evaluate one raw YAML value in `scope`.

    Parameters
    ----------
    raw : number, bool, str or list
        The value as YAML gave it.
    scope : dict
        Parameter values visible here.
    file, line, field
        Where the value is, for error messages.
    words : bool
        Whether a bare word naming nothing in scope stands for itself.
    text : bool
        Whether the value is text (a choice or a text parameter): then a string is
        taken as it is, unless it is the name of a parameter in scope.

    Raises
    ------
    DiagramError
        Naming the file, line and field.
    """
    if text and isinstance(raw, str):
        name = raw.strip()
        return scope[name] if name in scope else raw
    try:
        return _evaluate(raw, scope, words)
    except ExpressionError as error:
        raise DiagramError(error.message, file=file, line=line, field=field) from None


def _evaluate(raw, scope, words):
    if raw is None:
        raise ExpressionError("a value is missing")
    if isinstance(raw, bool):
        return raw
    if isinstance(raw, (int, float)):
        return float(raw)
    if isinstance(raw, str):
        text = raw.strip()
        if words and WORD.match(text) and text not in scope and text not in CONSTANTS:
            return text
        return evaluate(text, scope)
    if isinstance(raw, list):
        items = [_evaluate(item, scope, False) for item in raw]
        if any(isinstance(item, (str, bool, np.bool_)) for item in items):
            raise ExpressionError("a list must hold numbers")
        try:
            return np.array(items, dtype=float)
        except ValueError:
            raise ExpressionError("the rows of a matrix must have the same length") from None
    if isinstance(raw, dict):
        raise ExpressionError("expected a value, got a mapping")
    raise ExpressionError(f"cannot use {raw!r} as a value")
