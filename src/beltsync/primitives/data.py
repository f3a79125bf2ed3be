"""Signals from data: the ``from_data`` source (a time series, held or interpolated).

The series is given as arrays (``timepts`` and ``values``, in a diagram or through the
Python API) or read from a file when the block is made: a CSV file (first column the
time in s, one column per element after it; a first line that is not numbers is a
header) or an NPZ file (arrays ``timepts`` (or ``time``) and ``values``). In a
diagram, a relative file name is taken from the folder of the YAML file that writes it
(the loader makes it absolute, as it finds composite blocks from the using file's
folder); given to :func:`make_block` or with ``--set``, from the current directory.
What the loader lets a diagram read, and the limits of a file (:func:`read_series`),
are in ``docs/diagrams.md`` ("Data files").
"""

from __future__ import annotations

import io
import os
import stat
import zipfile
from pathlib import Path

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.tables import interval

__all__ = ["read_series", "quoted", "FromData", "MAX_DATA_FILE_BYTES", "QUOTED_CHARACTERS"]

#: Bytes of one data file (CSV or NPZ; an NPZ's arrays unpacked, too): a larger file,
#: or anything but a regular file (a device such as /dev/zero, a pipe), is refused
#: before it is read. 50 MB: about two million rows of a CSV of two columns.
MAX_DATA_FILE_BYTES = 50_000_000
#: Characters of a file's token an error quotes (the rest is cut: "...").
QUOTED_CHARACTERS = 24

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

    Only a regular file is read (not a device such as ``/dev/zero``, a pipe or a
    folder), and only if it holds at most :data:`MAX_DATA_FILE_BYTES` bytes (checked
    before reading; an NPZ's arrays, unpacked, at most as many). No error quotes more of
    the file than one short token (:data:`QUOTED_CHARACTERS` characters), so a file a
    diagram names never shows its content.

    Returns
    -------
    timepts : ndarray, shape (m,)
    values : ndarray, shape (m, k)

    Raises
    ------
    ParameterError
        One line naming the file: not a regular file, too large, unreadable, not
        numbers, missing arrays.
    """
    where = f"parameter 'file' = {path!r}"
    file = Path(path)
    try:
        data = _read_bytes(file, where)
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise ParameterError(f"{where}: cannot read it: {reason}") from None
    if file.suffix.lower() == ".npz":
        return _npz_series(data, where)
    return _csv_series(data, where)


def _read_bytes(file: Path, where: str) -> bytes:
    """The bytes of `file`, a regular file of at most MAX_DATA_FILE_BYTES (checked on the
    open file before reading, and by reading at most one byte more)."""
    with open(file, "rb") as stream:
        status = os.fstat(stream.fileno())
        if not stat.S_ISREG(status.st_mode):
            raise ParameterError(f"{where}: is not a regular file (a data file must be "
                                 "one)")
        if status.st_size > MAX_DATA_FILE_BYTES:
            raise ParameterError(f"{where}: {status.st_size} bytes is over the limit of "
                                 f"{MAX_DATA_FILE_BYTES} bytes of a data file")
        data = stream.read(MAX_DATA_FILE_BYTES + 1)
    if len(data) > MAX_DATA_FILE_BYTES:               # it grew while being read
        raise ParameterError(f"{where}: over the limit of {MAX_DATA_FILE_BYTES} bytes of "
                             "a data file")
    return data


def quoted(token: str) -> str:
    """`token` quoted, cut to QUOTED_CHARACTERS characters (an error names what it
    could not read, never more of a file)."""
    token = token.strip()
    if len(token) > QUOTED_CHARACTERS:
        return repr(token[:QUOTED_CHARACTERS]) + "..."
    return repr(token)


def _csv_series(data: bytes, where: str) -> tuple[np.ndarray, np.ndarray]:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ParameterError(f"{where}: is not a text (UTF-8) CSV file; an NPZ file "
                             "must be named .npz") from None
    rows = [(number, line) for number, line in enumerate(text.splitlines(), 1)
            if line.strip()]
    if rows and not _is_numbers(rows[0][1]):
        rows = rows[1:]                                  # a header
    if not rows:
        raise ParameterError(f"{where}: no rows of numbers: expected rows 'time, value, "
                             "...'")
    table = []
    for number, line in rows:
        fields = line.split(",")
        if len(fields) < 2:
            raise ParameterError(f"{where}: line {number}: expected 'time, value, ...', "
                                 "at least two columns")
        if table and len(fields) != len(table[0]):
            raise ParameterError(f"{where}: line {number} has {len(fields)} columns, the "
                                 f"first row {len(table[0])}")
        row = []
        for column, field in enumerate(fields, 1):
            try:
                row.append(float(field))
            except ValueError:
                raise ParameterError(f"{where}: line {number}, column {column}: "
                                     f"{quoted(field)} is not a number") from None
        table.append(row)
    table = np.array(table, dtype=float)
    return table[:, 0], table[:, 1:]


def _npz_series(data: bytes, where: str) -> tuple[np.ndarray, np.ndarray]:
    if not data.startswith(b"PK\x03\x04"):
        raise ParameterError(f"{where}: is not an NPZ archive (a zip of .npy arrays, as "
                             "numpy.savez writes)")
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            unpacked = sum(member.file_size for member in archive.infolist())
            if unpacked > MAX_DATA_FILE_BYTES:
                raise ParameterError(f"{where}: its arrays unpack to {unpacked} bytes, "
                                     f"over the limit of {MAX_DATA_FILE_BYTES} bytes of a "
                                     "data file")
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            names = set(archive.files)
            time_name = "timepts" if "timepts" in names else "time"
            if time_name not in names or "values" not in names:
                shown = ", ".join(quoted(name) for name in sorted(names)[:8])
                raise ParameterError(f"{where}: expected arrays 'timepts' (or 'time') "
                                     f"and 'values', found {shown or 'none'}")
            arrays = [archive[time_name], archive["values"]]
    except ParameterError:
        raise
    except Exception as error:  # noqa: BLE001 - a damaged archive fails in many ways
        # zipfile.BadZipFile, EOFError, ValueError (a pickled array, a bad header),
        # OSError, zlib.error: the file is damaged; the message names the kind only
        raise ParameterError(f"{where}: cannot read it: a damaged NPZ archive "
                             f"({type(error).__name__})") from None
    for name, array in zip((time_name, "values"), arrays):
        if array.dtype.kind not in "biuf":
            raise ParameterError(f"{where}: array {name!r} holds {array.dtype.name} "
                                 "values: expected numbers")
    return np.array(arrays[0], dtype=float), np.array(arrays[1], dtype=float)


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
                  "timepts and values); relative to the diagram's folder",
                  domain="file"),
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
        # a series read from a file is named by the file (its line is the file's)
        names = ((f"parameter 'file' = {p.file!r}: its times", f"parameter 'file' = "
                  f"{p.file!r}: its values") if p.file else
                 ("parameter 'timepts'", "parameter 'values'"))
        if times.ndim != 1:
            raise ParameterError(f"{names[0]} have shape {times.shape}: expected one time "
                                 "per sample")
        if times.size == 0:
            raise ParameterError(f"{names[0]}: the series has no samples")
        if values.ndim not in (1, 2):
            raise ParameterError(f"{names[1]} have shape {values.shape}: expected one "
                                 "value (or one row) per time")
        values = values.reshape(-1, 1) if values.ndim == 1 else values
        if values.shape[1] == 0:
            raise ParameterError(f"{names[1]} have rows of no elements")
        if values.shape[0] != times.size:
            raise ParameterError(f"{names[1]} have {values.shape[0]} rows for "
                                 f"{times.size} times")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
            raise ParameterError(f"{names[1]}: the series has non-finite numbers")
        if np.any(np.diff(times) < 0):
            raise ParameterError(f"{names[0]} must be non-decreasing")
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
