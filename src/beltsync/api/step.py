""":class:`StepAnalysis`: the result of :meth:`beltsync.Model.step` (``beltsync step``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from beltsync.api.errors import user_errors
from beltsync.api.outputs import unique_names

__all__ = ["StepAnalysis"]


class StepAnalysis:
    """Operating point, linearization and unit step responses of a loop at rest.

    Attributes
    ----------
    report : dict
        Everything computed (see :func:`beltsync.analysis.linear.step_analysis`),
        including ``series`` (numpy arrays of the responses).
    inputs, outputs : list of str
        The channels' input and output labels.
    poles : list of dict
        Every pole of the full linearization (value, natural frequency, damping).
    step_metrics : list of list of dict
        ``step_metrics[i][j]``: rise time, settling time, overshoot ... of output `i`
        for a unit step in input `j` (None where a metric is not defined).
    dc_gain : ndarray, shape (n_outputs, n_inputs)
    operating_point : dict
    """

    def __init__(self, report: dict, name: str):
        self.report = report
        self.name = name

    inputs = property(lambda self: list(self.report["inputs"]))
    outputs = property(lambda self: list(self.report["outputs"]))
    poles = property(lambda self: self.report["poles"])
    step_metrics = property(lambda self: self.report["step"])
    dc_gain = property(lambda self: np.asarray(self.report["dc_gain"]))
    operating_point = property(lambda self: self.report["operating_point"])

    def __repr__(self) -> str:
        return f"<beltsync.StepAnalysis of {self.name!r}: {len(self.inputs)} inputs>"

    def summary(self) -> dict:
        """The JSON-ready facts (no time series): what ``beltsync step --json`` prints,
        less the files."""
        from beltsync.analysis.linear import json_summary
        return json_summary(self.report)

    def summary_text(self) -> str:
        """The readable summary ``beltsync step`` prints."""
        from beltsync.analysis.linear import summary_text
        return summary_text(self.report)

    @user_errors
    def save(self, folder) -> list[Path]:
        """Write the figures (one per input: Figures 7-8 for the joint-speed loop),
        ``NAME_step.json`` (the summary) and ``NAME_step.npz`` (the responses), as
        ``beltsync step --out``.

        Raises
        ------
        beltsync.DiagramError
            If two inputs' figures would share a file; nothing is written then.
        """
        from beltsync.analysis.step_figures import figure_name, step_figures
        from beltsync.sim.results import write_atomic
        unique_names(self.inputs, name=figure_name, what="inputs")
        out = Path(folder)
        summary = self.summary()
        files = list(step_figures(self.report, out, prefix=f"{self.name}_"))
        files.append(write_atomic(out / f"{self.name}_step.json",
                                  lambda handle: json.dump(summary, handle, indent=2),
                                  text=True))
        arrays = {k: np.asarray(v) for k, v in self.report["series"].items()}
        files.append(write_atomic(out / f"{self.name}_step.npz",
                                  lambda handle: np.savez(handle, **arrays)))
        return files
