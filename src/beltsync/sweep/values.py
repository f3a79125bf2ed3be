"""Parts of a ``sweep:`` section read by :mod:`beltsync.sweep.spec`: the values of a
grid parameter given as a range or by a value source (an extension point: the paper's
application reads them from a scenario file), and the choice of diagrams;
with the checks they share (every problem a :class:`~beltsync.errors.DiagramError`
naming the study file, the line and the field)."""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from beltsync.diagram.spec import check_keys
from beltsync.diagram.yamlio import LineDict
from beltsync.errors import DiagramError
from beltsync.extensions import entries
from beltsync.sweep.diagrams import Choice

__all__ = ["grid_values", "choices", "MAX_VALUES", "VALUES_GROUP", "ValueSource",
           "value_sources", "value_forms", "fail", "is_number"]

_RANGE_KEYS = (("from", "to", "count"), ("from", "to", "step"))
#: A grid parameter holds at most this many values (a mistyped step would otherwise
#: make a sweep of billions of runs before anything says so).
MAX_VALUES = 100_000


def fail(message: str, file: str, line, where: str):
    raise DiagramError(message, file=file, line=line, field=where)


def is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def is_integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


#: The extension point of value sources (:mod:`beltsync.extensions`): an entry point
#: named for the key that marks the source in a grid's mapping (``scenarios``: the
#: paper's application reads a grid's values from a scenario file) gives a
#: :class:`ValueSource`.
VALUES_GROUP = "beltsync.sweep_values"


@dataclass(frozen=True)
class ValueSource:
    """Where a grid parameter's values may come from besides a range.

    Attributes
    ----------
    values : callable
        ``values(spec, file, base, where) -> tuple of float``: the values of the grid
        parameter (the last part of `where`, ``sweep.grid.NAME``) from `spec`, the
        parameter's mapping (a :class:`~beltsync.diagram.yamlio.LineDict`); `base` is
        the study file's folder; a problem is a :class:`~beltsync.errors.DiagramError`
        naming `file`, the line and the field (:func:`fail`).
    schema : dict
        The JSON Schema of the mapping (in the study schema's choices of grid values).
    form : str
        How error messages show it (``"{scenarios: FILE}"``).
    """

    values: Callable
    schema: dict
    form: str


def value_sources() -> dict:
    """``{key: ValueSource}`` of the installed value sources."""
    return entries(VALUES_GROUP)


def value_forms() -> str:
    """The forms a grid parameter's mapping may take, as error messages list them."""
    forms = ["{from, to, count}", "{from, to, step}"] + [
        source.form for source in value_sources().values()]
    return ", ".join(forms[:-1]) + " or " + forms[-1]


def grid_values(spec: LineDict, file: str, base: Path, where: str) -> tuple:
    """The values of a grid parameter given as a range or by a value source
    (:data:`VALUES_GROUP`)."""
    for key, source in value_sources().items():
        if key in spec:
            return source.values(spec, file, base, where)
    keys = tuple(spec)
    if tuple(sorted(keys)) not in [tuple(sorted(k)) for k in _RANGE_KEYS]:
        fail(f"expected {value_forms()}, "
             f"got the keys {', '.join(map(str, keys)) or 'none'}", file, spec.line, where)
    low, high = spec["from"], spec["to"]
    for key in ("from", "to"):
        if not is_number(spec[key]):
            fail(f"{key} {spec[key]!r}: expected a number", file, spec.line_of(key),
                 f"{where}.{key}")
    if not low < high:
        fail(f"from {low:g} must be below to {high:g}", file, spec.line_of("to"),
             f"{where}.to")
    if "count" in spec:
        count = spec["count"]
        if not is_integer(count) or not 2 <= count <= MAX_VALUES:
            fail(f"count {count!r}: expected a whole number of values, 2 to "
                 f"{MAX_VALUES}", file, spec.line_of("count"), f"{where}.count")
        # both ends included, as numpy.linspace
        return tuple(float(v) for v in np.linspace(float(low), float(high), count))
    step = spec["step"]
    if not (is_number(step) and step > 0) or (high - low) / step >= MAX_VALUES:
        fail(f"step {step!r}: expected a positive number giving at most {MAX_VALUES} "
             "values", file, spec.line_of("step"), f"{where}.step")
    # k steps from `from` while within `to` (a relative 1e-9 of a step absorbs the
    # round-off of (to - from) / step); each value rounded to 12 decimals so that
    # 0.1 + 2 * 0.1 is written 0.3
    n = int(math.floor((high - low) / step + 1e-9)) + 1
    return tuple(round(float(low) + k * float(step), 12) for k in range(n))


def choices(section: LineDict, file: str, base: Path) -> tuple:
    """The diagrams: ``()`` and the one file, or the named choices and the first file."""
    raw = section.get("diagram")
    line = section.line_of("diagram")

    def existing(name, where, at):
        if not isinstance(name, str) or not name.strip():
            fail("expected a diagram file name", file, at, where)
        path = (base / name).resolve()
        if not path.is_file():
            fail(f"no diagram {name!r} (looked for {path})", file, at, where)
        return str(path)
    if not isinstance(raw, LineDict):
        return (), existing(raw, "sweep.diagram", line)
    if not raw:
        fail("expected a diagram file, or a mapping of names to diagrams", file, line,
             "sweep.diagram")
    out = []
    for name, body in raw.items():
        where, at = f"sweep.diagram.{name}", raw.line_of(name)
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_]\w*", name):
            fail(f"choice {name!r}: expected a name (letters, digits, _)", file, at, where)
        if not isinstance(body, LineDict):
            out.append(Choice(name, existing(body, where, at)))
            continue
        check_keys(body, ("file", "blocks"), file, f"{where}.")
        path = existing(body.get("file"), f"{where}.file", body.line_of("file") or at)
        blocks = body.get("blocks") or LineDict()
        if not isinstance(blocks, LineDict) or not blocks:
            fail("expected {BLOCK: {type: TYPE, PARAMETER: VALUE, ...}}", file,
                 body.line_of("blocks") or at, f"{where}.blocks")
        changes = []
        for block, items in blocks.items():
            if not isinstance(items, LineDict) or not items:
                fail("expected {type: TYPE, PARAMETER: VALUE, ...}", file,
                     blocks.line_of(block), f"{where}.blocks.{block}")
            for key, value in items.items():
                if isinstance(value, LineDict) or (value is None and key == "type"):
                    fail(f"{key}: expected a value (a number, a list or an expression; "
                         "null removes a parameter)",
                         file, items.line_of(key), f"{where}.blocks.{block}.{key}")
            changes.append((str(block), tuple((str(k), _plain(v)) for k, v in items.items())))
        out.append(Choice(name, path, tuple(changes)))
    return tuple(out), out[0].file


def _plain(value):
    """A YAML value as plain (hashable) data: lists as tuples."""
    if isinstance(value, list):
        return tuple(_plain(v) for v in value)
    return value
