"""The result of a simulation run, and its export to CSV, NPZ and JSON."""

from __future__ import annotations

import csv
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Run", "write_atomic", "json_ready"]


def json_ready(value):
    """`value` (nested dicts, lists, arrays, numbers) with every NaN and infinity
    replaced by None, so that ``json.dumps(..., allow_nan=False)`` gives standard JSON
    (RFC 8259 has no NaN; ``jq`` and most parsers reject it)."""
    if isinstance(value, dict):
        return {key: json_ready(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(item) for item in value]
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


@dataclass(eq=False)
class Run:
    """What a run computed, and why it ended: what every engine returns.

    The public :class:`beltsync.Result` (:meth:`beltsync.Model.simulate`) is a
    :class:`Run` with the model that ran and what the upper layers add (metrics,
    figures, the view); :class:`Run` itself is what the simulator, batches and studies
    pass around.

    Attributes
    ----------
    time : ndarray, shape (n_times,)
        Times (s): every step ``t_n = n * step`` from 0, then the stop time if the run
        ended inside a step.
    signals : dict of ndarray
        Logged signals by label, each of shape ``(n_times,)`` (one element) or
        ``(n_times, size)``.
    stop_reason : str
        ``"stop_time"``, ``"condition"`` (the diagram's stop condition held),
        ``"flag"`` (a ``fail_on`` flag was raised), ``"nonfinite"`` (a NaN or Inf in the
        state or a signal), ``"failed"`` (a variable-step solver, or an algebraic
        loop's solve, gave up) or ``"chattering"`` (too many zero crossings too close
        together: a Zeno model); see :data:`beltsync.sim.semantics.STOP_REASONS`.
    stop_time : float
        When the run ended (s).
    message : str
        One line: why, when, and for a failure which block and values.
    solver, step, seed, engine :
        Solver name, step (s), the diagram's seed (or None) and the engine that ran
        (``"reference"``, ``"python"`` or ``"compiled"``).
    final_state : ndarray
        The state at `stop_time`.
    events : int
        Zero crossings located (variable-step runs with ``zero_crossing: on``;
        :mod:`beltsync.sim.crossings`); 0 for every other run.
    event_times : ndarray, shape (events,)
        When each was located (s): the end of its bracket.
    event_blocks : list of str
        Which block's crossing function changed sign there (its path).
    """

    time: np.ndarray
    signals: dict
    stop_reason: str
    stop_time: float
    message: str
    solver: str
    step: float
    seed: int | None = None
    engine: str = ""
    final_state: np.ndarray = field(default_factory=lambda: np.zeros(0))
    events: int = 0
    event_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    event_blocks: list = field(default_factory=list)

    def __getitem__(self, label: str) -> np.ndarray:
        """The logged signal `label` as stored: shape ``(n_times,)`` for one element,
        ``(n_times, size)`` for more."""
        return self.signals[label]

    @property
    def labels(self) -> list[str]:
        """The logged signals' labels, in the diagram's order."""
        return list(self.signals)

    def column_names(self) -> list[str]:
        """CSV column names: ``time`` then ``label`` or ``label[k]``."""
        names = ["time"]
        for label, values in self.signals.items():
            if values.ndim == 1:
                names.append(label)
            else:
                names += [f"{label}[{k}]" for k in range(values.shape[1])]
        return names

    def table(self) -> np.ndarray:
        """Every logged value as one array, shape ``(n_times, n_columns)``."""
        columns = [self.time[:, None]]
        for values in self.signals.values():
            columns.append(values[:, None] if values.ndim == 1 else values)
        return np.hstack(columns)

    def summary(self) -> dict:
        """JSON-ready facts of the run (not the time series)."""
        return {"stop_reason": self.stop_reason, "stop_time": self.stop_time,
                "message": self.message, "solver": self.solver, "step": self.step,
                "seed": self.seed, "path": self.engine, "n_times": int(self.time.size),
                "events": int(self.events)}

    def to_response(self, title: str | None = None):
        """The logged signals as a python-control time response.

        Returns
        -------
        control.TimeResponseData
            Outputs named ``label`` (one element) or ``label[k]``, in the order of
            :attr:`labels`; ``outputs`` has shape (n_outputs, n_times). `title`
            defaults to ``"SOLVER run"``.
        """
        import control as ct      # deferred: python-control is a heavy import
        table = self.table()
        return ct.TimeResponseData(self.time, table[:, 1:].T,
                                   output_labels=self.column_names()[1:],
                                   title=title or f"{self.solver} run", issiso=False)

    def to_csv(self, path: str | Path) -> Path:
        """Write ``time`` and every logged signal as CSV (written atomically)."""
        def write(handle):
            writer = csv.writer(handle)
            writer.writerow(self.column_names())
            for row in self.table():
                writer.writerow([repr(float(v)) for v in row])
        return write_atomic(path, write, text=True)

    def to_npz(self, path: str | Path) -> Path:
        """Write every logged signal and ``time`` as a NumPy ``.npz`` archive."""
        arrays = {"time": self.time, **{k: v for k, v in self.signals.items()}}
        return write_atomic(path, lambda handle: np.savez(handle, **arrays))

    def to_json(self, path: str | Path) -> Path:
        """Write the summary and every logged signal as standard JSON (a NaN or
        infinity, as in the last row of a run that ended on one, is written null)."""
        data = dict(Run.summary(self))   # the run's own facts (also for a Result)
        data["event_times"] = np.asarray(self.event_times, dtype=float).tolist()
        data["event_blocks"] = list(self.event_blocks)
        data["time"] = self.time.tolist()
        data["signals"] = {k: v.tolist() for k, v in self.signals.items()}
        data = json_ready(data)
        return write_atomic(path, lambda handle: json.dump(data, handle, allow_nan=False),
                            text=True)


def write_atomic(path: str | Path, write, text: bool = False) -> Path:
    """Call ``write(handle)`` on a temporary file beside `path`, then move it into
    place: a failure leaves any earlier file intact and no partial file behind."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(handle, "w" if text else "wb", **({"newline": ""} if text else {})) as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)   # mkstemp makes 0600; give the usual mode
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
