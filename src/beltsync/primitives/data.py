"""Signals from data: the ``from_data`` source (a time series, held or interpolated).

The series is given as arrays (``timepts`` and ``values``, in a diagram or through the
Python API) or read from a file when the block is made: a CSV file (first column the
time in s, one column per element after it; a first line that is not numbers is a
header) or an NPZ file (arrays ``timepts`` (or ``time``) and ``values``). A relative
file name is taken from the current working directory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.tables import interval

__all__ = ["read_series", "FromData"]

_DEFAULT_TIMES = (0.0,)
_DEFAULT_VALUES = (0.0,)


class _Series(Parameter):
    """A vector (one element per time) or a matrix (one row per time)."""

    def _check_shape(self, array: np.ndarray, where: str) -> None:
        if array.ndim not in (1, 2) or array.size == 0:
            raise ParameterError(f"{where}: expected a list of numbers or a list of rows, "
                                 f"got shape {array.shape}")


def read_series(path: str) -> tuple[np.ndarray, np.ndarray]:
    """``(timepts, values)`` from a CSV or NPZ file (module docstring).

    Returns
    -------
    timepts : ndarray, shape (m,)
    values : ndarray, shape (m, k)

    Raises
    ------
    ParameterError
        One line naming the file: unreadable, no numbers, missing arrays.
    """
    where = f"parameter 'file' = {path!r}"
    file = Path(path)
    try:
        if file.suffix.lower() == ".npz":
            with np.load(file, allow_pickle=False) as archive:
                names = set(archive.files)
                time_name = "timepts" if "timepts" in names else "time"
                if time_name not in names or "values" not in names:
                    raise ParameterError(f"{where}: expected arrays 'timepts' (or 'time') "
                                         f"and 'values', found {sorted(names)}")
                times = np.array(archive[time_name], dtype=float)
                values = np.array(archive["values"], dtype=float)
        else:
            lines = file.read_text().splitlines()
            rows = [line for line in lines if line.strip()]
            if rows and not _is_numbers(rows[0]):
                rows = rows[1:]                          # a header
            table = np.array([[float(v) for v in row.split(",")] for row in rows])
            if table.ndim != 2 or table.shape[1] < 2:
                raise ParameterError(f"{where}: expected rows 'time, value, ...' with at "
                                     "least two columns")
            times, values = table[:, 0], table[:, 1:]
    except (OSError, ValueError) as error:
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise ParameterError(f"{where}: cannot read it: {reason}") from None
    return times, values


def _is_numbers(line: str) -> bool:
    try:
        [float(v) for v in line.split(",")]
    except ValueError:
        return False
    return True


@register
class FromData(Primitive):
    """Signal from a time series: y(t) = values at t, held or interpolated linearly.

    ``interpolation: linear`` joins the samples by straight lines, ``hold`` keeps each
    sample until the next time (a repeated time gives a jump: the later row counts from
    it). Before the first time the first row is output; after the last, the last row
    (``after_end: hold``) or zeros (``zero``). The output has one element per column
    of ``values`` (a vector: one element).
    """

    type_name = "from_data"
    outputs = (Signal("y", description="the series at t"),)
    params = (
        Parameter("file", "", description="CSV or NPZ file of the series ('': use "
                  "timepts and values)", domain="text"),
        _Series("timepts", _DEFAULT_TIMES, unit="s", description="sample times, "
                "non-decreasing", shape=("*",)),
        _Series("values", _DEFAULT_VALUES, description="one value (or row) per time",
                shape=("*", "*")),
        Parameter("interpolation", "linear", description="between samples: linear or "
                  "hold", domain="choice", choices=("linear", "hold")),
        Parameter("after_end", "hold", description="after the last time: hold the last "
                  "row, or zero", domain="choice", choices=("hold", "zero")),
    )
    derived = ("times", "data", "linear", "zero_after")

    @classmethod
    def _series(cls, p):
        if p.file:
            given = (np.asarray(p.timepts).tolist() != list(_DEFAULT_TIMES)
                     or np.asarray(p.values).tolist() != list(_DEFAULT_VALUES))
            if given:
                raise ParameterError("parameter 'file' is given with 'timepts' or "
                                     "'values': give one or the other")
            times, values = read_series(p.file)
        else:
            times, values = np.asarray(p.timepts, float), np.asarray(p.values, float)
        if times.ndim != 1:
            raise ParameterError(f"parameter 'timepts' has shape {times.shape}: expected "
                                 "one time per sample")
        values = values.reshape(-1, 1) if values.ndim == 1 else values
        if values.shape[0] != times.size:
            raise ParameterError(f"parameter 'values' has {values.shape[0]} rows; "
                                 f"'timepts' has {times.size} times")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
            raise ParameterError("parameter 'values': the series has non-finite numbers")
        if np.any(np.diff(times) < 0):
            raise ParameterError("parameter 'timepts' must be non-decreasing")
        return times, values

    @classmethod
    def check(cls, p) -> None:
        cls._series(p)

    @classmethod
    def derive(cls, p) -> dict:
        times, values = cls._series(p)
        if times.size == 1:                      # one sample: a constant
            times = np.array([times[0], times[0] + 1.0])
            values = np.vstack([values, values])
        times, values = np.ascontiguousarray(times), np.ascontiguousarray(values)
        times.setflags(write=False)
        values.setflags(write=False)
        return {"times": times, "data": values, "linear": p.interpolation == "linear",
                "zero_after": p.after_end == "zero"}

    @classmethod
    def output_signals(cls, p):
        return (Signal("y", p.data.shape[1], description="the series at t"),)

    @staticmethod
    def output(t, x, u, p, y):
        """The series at time `t` (s), shape (columns,)."""
        times, data = p.times, p.data
        last = times.size - 1
        if t > times[last] and p.zero_after:
            for i in range(y.size):
                y[i] = 0.0
            return
        if t >= times[last]:
            for i in range(y.size):
                y[i] = data[last, i]
            return
        if t <= times[0]:
            for i in range(y.size):
                y[i] = data[0, i]
            return
        j = interval(times, t)        # the last j with times[j] <= t < times[j + 1]
        f = (t - times[j]) / (times[j + 1] - times[j]) if p.linear else 0.0
        for i in range(y.size):
            y[i] = data[j, i] + f * (data[j + 1, i] - data[j, i])
