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

__all__ = ["evaluate_raw", "evaluate_parameters"]

_WORD = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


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
        if words and _WORD.match(text) and text not in scope and text not in CONSTANTS:
            return text
        return evaluate(text, scope)
    if isinstance(raw, list):
        items = [_evaluate(item, scope, False) for item in raw]
        if any(isinstance(item, str) for item in items):
            raise ExpressionError("a list must hold numbers")
        try:
            return np.array(items, dtype=float)
        except ValueError:
            raise ExpressionError("the rows of a matrix must have the same length") from None
    if isinstance(raw, dict):
        raise ExpressionError("expected a value, got a mapping")
    raise ExpressionError(f"cannot use {raw!r} as a value")


def evaluate_parameters(parameters: dict, lines: dict, given: dict, *, file: str,
                        where: str, given_lines: dict | None = None,
                        given_file: str | None = None) -> dict:
    """Evaluate a model's ``parameters:`` in order, each seeing the ones before it.

    Parameters
    ----------
    parameters : dict
        Raw values by name, in file order.
    lines : dict
        Line of each name.
    given : dict
        Values already evaluated by the user of the model (a composite's use site, or
        ``--set``); they replace the defaults.
    file : str
        The file the parameters are written in, for error messages.
    where : str
        Prefix for field names (``parameters`` or ``blocks.manipulator``).
    given_lines : dict, optional
        Line of each name in `given`, where it was set (for error messages).
    given_file : str, optional
        The file `given` comes from, if not `file` (a composite's use site).

    Raises
    ------
    DiagramError
        For a value that fails to evaluate, or a given name the model does not have.
    """
    for name in given:
        if name not in parameters:
            import difflib
            close = difflib.get_close_matches(name, list(parameters), n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            known = ", ".join(parameters) or "none"
            raise DiagramError(f"unknown parameter {name!r}{hint} (known: {known})",
                               file=given_file or file,
                               line=(given_lines or {}).get(name),
                               field=f"{where}.{name}")
    scope: dict = {}
    for name, raw in parameters.items():
        if name in given:
            scope[name] = given[name]
        else:
            scope[name] = evaluate_raw(raw, scope, file=file, line=lines.get(name),
                                       field=f"parameters.{name}")
    return scope
