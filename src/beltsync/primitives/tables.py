"""Lookup tables: 1-D and 2-D, linear interpolation, clipped or extrapolated.

Breakpoints are strictly increasing, at least two. Between breakpoints the table is
interpolated linearly (bilinearly in 2-D); beyond the ends ``extrapolation: clip``
holds the end values and ``linear`` continues the end segments (Simulink's "Clip" and
"Linear"). Sizes are checked when the block is made (at load), each problem one line.
The output has corners at the breakpoints, evaluated at every solver stage without
zero-crossing detection (see :mod:`beltsync.primitives.nonlinear`).
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.math import Elementwise

__all__ = ["interval", "segment_fraction", "Lookup1D", "Lookup2D", "EXTRAPOLATION"]

EXTRAPOLATION = ("clip", "linear")


def interval(breakpoints, v) -> int:
    """Index j of the segment ``[b_j, b_(j+1)]`` that holds `v`: the last j with
    ``b_j <= v``, kept in ``0 .. len - 2`` (so values beyond the ends get the end
    segments); binary search."""
    low, high = 0, breakpoints.size - 2
    if not v >= breakpoints[1]:          # also NaN: segment 0
        return 0
    while low < high:
        middle = (low + high + 1) // 2
        if breakpoints[middle] <= v:
            low = middle
        else:
            high = middle - 1
    return low


def segment_fraction(breakpoints, v, j, clip: bool) -> float:
    """Where `v` lies on segment j: 0 at ``b_j``, 1 at ``b_(j+1)``; kept in [0, 1]
    when `clip`."""
    f = (v - breakpoints[j]) / (breakpoints[j + 1] - breakpoints[j])
    if clip:
        return 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
    return f


def check_breakpoints(p, name: str) -> None:
    """At least two, strictly increasing; ParameterError naming `name` otherwise."""
    b = np.asarray(getattr(p, name))
    if b.size < 2:
        raise ParameterError(f"parameter {name!r} = {b.tolist()!r}: give at least two "
                             "breakpoints")
    if np.any(np.diff(b) <= 0):
        raise ParameterError(f"parameter {name!r} = {b.tolist()!r} must be strictly "
                             "increasing")


_EXTRAPOLATION = Parameter("extrapolation", "clip", description="beyond the "
                           "breakpoints: hold the end values (clip) or continue the end "
                           "segments (linear)", domain="choice", choices=EXTRAPOLATION)


@register
class Lookup1D(Elementwise):
    """1-D lookup table: y = table(u), linear between breakpoints, each element."""

    type_name = "lookup_1d"
    inputs = (Signal("u", description="input, in the unit of the breakpoints"),)
    outputs = (Signal("y", description="table value at u", feedthrough=("u",)),)
    params = (
        Parameter("breakpoints", (0.0, 1.0), description="input values, strictly "
                  "increasing", shape=("*",)),
        Parameter("table", (0.0, 1.0), description="output at each breakpoint",
                  shape=("*",)),
        _EXTRAPOLATION,
        Parameter("size", 1, description="number of elements of u and y",
                  domain="positive_integer"),
    )
    derived = ("clip",)

    @classmethod
    def check(cls, p) -> None:
        check_breakpoints(p, "breakpoints")
        if p.table.size != p.breakpoints.size:
            raise ParameterError(f"parameter 'table' has {p.table.size} values; "
                                 f"'breakpoints' has {p.breakpoints.size}")

    @classmethod
    def derive(cls, p) -> dict:
        return {"clip": p.extrapolation == "clip"}

    @staticmethod
    def output(t, x, u, p, y):
        """Interpolated table values, shape (size,)."""
        for i in range(y.size):
            j = interval(p.breakpoints, u[i])
            f = segment_fraction(p.breakpoints, u[i], j, p.clip)
            y[i] = p.table[j] + f * (p.table[j + 1] - p.table[j])


@register
class Lookup2D(Primitive):
    """2-D lookup table: y = table(u1, u2), bilinear; u1 picks the row, u2 the column.

    ``table[r][c]`` is the value at ``(row_breakpoints[r], column_breakpoints[c])``.
    u1, u2 and y have ``size`` elements (one lookup per element).
    """

    type_name = "lookup_2d"
    inputs = (Signal("u1", "size", description="row input"),
              Signal("u2", "size", description="column input"))
    outputs = (Signal("y", "size", description="table value at (u1, u2)",
                      feedthrough=("u1", "u2")),)
    params = (
        Parameter("row_breakpoints", (0.0, 1.0), description="values of u1 (one per "
                  "row), strictly increasing", shape=("*",)),
        Parameter("column_breakpoints", (0.0, 1.0), description="values of u2 (one per "
                  "column), strictly increasing", shape=("*",)),
        Parameter("table", ((0.0, 0.0), (0.0, 0.0)), description="output at each "
                  "(row, column) breakpoint pair", shape=("*", "*")),
        _EXTRAPOLATION,
        Parameter("size", 1, description="number of elements of u1, u2 and y",
                  domain="positive_integer"),
    )
    derived = ("clip",)

    @classmethod
    def check(cls, p) -> None:
        check_breakpoints(p, "row_breakpoints")
        check_breakpoints(p, "column_breakpoints")
        want = (p.row_breakpoints.size, p.column_breakpoints.size)
        if p.table.shape != want:
            raise ParameterError(f"parameter 'table' has shape {p.table.shape}; the "
                                 f"breakpoints give {want} (rows, columns)")

    @classmethod
    def derive(cls, p) -> dict:
        return {"clip": p.extrapolation == "clip"}

    @staticmethod
    def output(t, x, u, p, y):
        """Bilinear table values, shape (size,)."""
        n = y.size
        rows, columns, table = p.row_breakpoints, p.column_breakpoints, p.table
        for i in range(n):
            r = interval(rows, u[i])
            c = interval(columns, u[n + i])
            fr = segment_fraction(rows, u[i], r, p.clip)
            fc = segment_fraction(columns, u[n + i], c, p.clip)
            low = table[r, c] + fc * (table[r, c + 1] - table[r, c])
            high = table[r + 1, c] + fc * (table[r + 1, c + 1] - table[r + 1, c])
            y[i] = low + fr * (high - low)
