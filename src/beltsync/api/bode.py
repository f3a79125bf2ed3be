""":class:`BodeAnalysis`: the result of :meth:`beltsync.Model.bode` (``beltsync bode``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beltsync.api.errors import user_errors

__all__ = ["BodeAnalysis", "frequency_grid"]


class BodeAnalysis:
    """Frequency response of a linearized diagram, and the margins of a loop in it.

    Attributes
    ----------
    response : dict or None
        :func:`beltsync.analysis.frequency.frequency_analysis` (the diagram's inputs to
        its outputs), with the arrays under ``series``; None without a response asked
        for or possible.
    loop : dict or None
        :func:`beltsync.analysis.frequency.loop_analysis` at the break point, with the
        arrays of L under ``series``; None without a break point.
    margins : dict or None
        The loop's ``gain_margin`` (factor), ``gain_margin_db``, ``phase_crossover``
        (rad/s), ``phase_margin`` (deg), ``gain_crossover`` (rad/s),
        ``stability_margin``, ``closed_loop_stable``, ``closed_loop_bandwidth`` (rad/s,
        -3 dB of L / (1 + L)); None where undefined.
    omega : ndarray, shape (n,)
        The frequencies (rad/s) of the loop's response if there is one, else of the
        diagram's.
    magnitude, phase : ndarray, shape (n_outputs, n_inputs, n)
        Magnitude (absolute) and unwrapped phase (deg) at `omega`: of L (1 x 1) for a
        loop, else of the diagram's channels.
    """

    def __init__(self, name: str, response: dict | None, loop: dict | None):
        self.name = name
        self.response = response
        self.loop = loop

    @property
    def _shown(self) -> dict:
        return self.loop if self.loop is not None else self.response

    margins = property(lambda self: None if self.loop is None else
                       dict(self.loop["margins"]))
    omega = property(lambda self: np.asarray(self._shown["series"]["omega"]))
    magnitude = property(lambda self: np.asarray(self._shown["series"]["magnitude"]))
    phase = property(lambda self: np.asarray(self._shown["series"]["phase_deg"]))

    def __repr__(self) -> str:
        what = f"loop at {self.loop['break']}" if self.loop else "frequency response"
        return f"<beltsync.BodeAnalysis of {self.name!r}: {what}>"

    def summary(self) -> dict:
        """The JSON-ready facts (no arrays): what ``beltsync bode --json`` prints, less
        the files."""
        from beltsync.analysis.bode import summary_of
        return summary_of(self.name, self.response, self.loop)

    def summary_text(self) -> str:
        """The readable summary ``beltsync bode`` prints."""
        from beltsync.analysis.frequency import summary_text
        return summary_text(self.response, self.loop)

    @user_errors
    def figure(self, path, title: str | None = None) -> Path:
        """The Bode plot (of the loop if there is one, else of the diagram's channels),
        written to `path` (PNG, or the suffix's format)."""
        from beltsync.analysis.frequency import bode_figure
        return bode_figure(self._shown, path, title)

    @user_errors
    def save(self, folder) -> list[Path]:
        """Write what ``beltsync bode --out`` writes: ``NAME_bode.png`` (the response),
        ``NAME_loop.png`` (the loop), ``NAME_bode.json`` and ``NAME_bode.npz``."""
        from beltsync.analysis.bode import out_folder, write_files
        return write_files(self.name, self.response, self.loop,
                           out_folder(folder, "folder"))


def frequency_grid(low: float, high: float, points: int):
    """`points` frequencies spaced evenly in log from `low` to `high` (rad/s), as
    ``beltsync bode --omega LOW HIGH --points N`` gives :meth:`beltsync.Model.bode`.

    Returns
    -------
    ndarray, shape (points,)
    """
    return np.logspace(np.log10(low), np.log10(high), points)
