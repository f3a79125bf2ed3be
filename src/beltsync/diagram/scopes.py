"""Parameter scopes: a model's own parameters evaluated in order with the values given
at its use site and the ``--set`` overrides, and where each value was written.

The origin of a value (``(file, line, field)``) lets an error inside a composite point
at the place the user wrote the offending number, which may be a file further out or
the command line.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

from beltsync.diagram.expressions import CONSTANTS
from beltsync.diagram.params import WORD, evaluate_raw
from beltsync.errors import DiagramError

__all__ = ["Raw", "raw_overrides", "split_overrides", "evaluate_with_overrides",
           "origins_of", "is_word_default", "outside_origin"]


def split_overrides(overrides: dict) -> tuple[dict, dict]:
    """Split ``{"a": v, "b.c": w, "b.d.e": z}`` into own names ``{"a": v}`` and per
    block ``{"b": {"c": w, "d.e": z}}``."""
    own, per_block = {}, {}
    for key, value in overrides.items():
        head, _, rest = key.partition(".")
        if rest:
            per_block.setdefault(head, {})[rest] = value
        else:
            own[key] = value
    return own, per_block


@dataclass(frozen=True)
class Raw:
    """An override from the command line, evaluated where it lands."""

    text: str


def raw_overrides(overrides: dict) -> dict:
    return {key: value if not isinstance(value, str) else Raw(value)
            for key, value in overrides.items()}


def is_word_default(params_spec: dict, name: str) -> bool:
    """Whether the default of parameter `name` is a bare word (a choice such as
    ``friction: paper``) rather than a number or an expression."""
    raw = params_spec.get(name)
    if not isinstance(raw, str) or not WORD.match(raw.strip()):
        return False
    text = raw.strip()
    earlier = list(params_spec)[:list(params_spec).index(name)]
    if text in earlier:                # the value of an earlier parameter
        return is_word_default(params_spec, text)
    return text not in CONSTANTS


def origins_of(spec, params_spec, lines, given, given_lines, given_file, given_origins,
             own, path) -> dict:
    """``(file, line, field)`` where the value of each of the model's parameters was
    written: ``--set``, the composite's use site (or further out), or its own default."""
    origins = {}
    for name in params_spec:
        if name in own:
            origins[name] = ("--set", None, ".".join(path + (name,)))
        elif name in given:
            origins[name] = given_origins.get(name, (given_file or spec.file,
                                                     given_lines.get(name), name))
        else:
            origins[name] = (spec.file, lines.get(name), f"parameters.{name}")
    return origins


def evaluate_with_overrides(spec, params_spec, lines, given, given_lines, given_file,
                             own, path=()) -> dict:
    unknown = [k for k in own if k not in params_spec]
    if unknown:
        known = ", ".join(params_spec) or "none"
        key = ".".join(path + (unknown[0],))
        raise DiagramError(f"--set {key}: the {spec.kind} has no parameter "
                           f"{unknown[0]!r} (parameters: {known}; a block parameter is "
                           "set as block.param)", file=spec.file, field=key)
    scope: dict = {}
    for name, raw in params_spec.items():
        if name in own:
            value = own[name]
            # a bare word stands for itself only where the default is a word too, so
            # that a misspelt name is reported here and not deep inside the model
            scope[name] = evaluate_raw(value.text if isinstance(value, Raw) else value,
                                       scope, file="--set", line=None,
                                       field=".".join(path + (name,)),
                                       words=is_word_default(params_spec, name))
        elif name in given:
            scope[name] = given[name]
        else:
            scope[name] = evaluate_raw(raw, scope, file=spec.file, line=lines.get(name),
                                       field=f"parameters.{name}")
    extra = [k for k in given if k not in params_spec]
    if extra:
        close = difflib.get_close_matches(extra[0], list(params_spec), n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        known = ", ".join(params_spec) or "none"
        raise DiagramError(f"composite block {spec.name!r} has no parameter {extra[0]!r}"
                           f"{hint} (parameters: {known})", file=given_file or spec.file,
                           line=given_lines.get(extra[0]), field=extra[0])
    return scope


def outside_origin(raw, origins: dict, file: str):
    """``(file, line, field)`` where the value of `raw` was written, if `raw` is just
    the name of a parameter whose value came from outside `file`; else None."""
    if not isinstance(raw, str):
        return None
    origin = origins.get(raw.strip())
    if origin is None or origin[0] == file:
        return None
    return origin
