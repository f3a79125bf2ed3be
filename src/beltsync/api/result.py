""":class:`Result`: what a run computed, by signal label or path, as numpy arrays or a
python-control ``TimeResponseData``, with the files ``beltsync simulate --out`` writes."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from beltsync.analysis.engagement import is_engagement
from beltsync.analysis.summary import run_metrics, summary_text
from beltsync.api.errors import user_errors
from beltsync.api.outputs import unique_names
from beltsync.extensions import entries
from beltsync.sim.results import Run, json_ready
from beltsync.sim.semantics import TROUBLE_REASONS

__all__ = ["Result"]


@dataclass(eq=False, repr=False)
class Result(Run):
    """The outcome of :meth:`beltsync.Model.simulate`: a run of the model.

    A :class:`~beltsync.sim.results.Run` (what every engine returns: ``time``,
    ``signals``, ``stop_reason``, ``stop_time``, ``message``, ``solver``, ``step``,
    ``seed``, ``engine``, ``final_state``, ``events``, ``event_times``,
    ``event_blocks``, the files of :meth:`to_csv`, :meth:`to_npz`, :meth:`to_json`)
    with the model that ran, so that signals are found by block path too, and with what
    the upper layers make of a run: :attr:`metrics`, :meth:`summary`,
    :meth:`summary_text`, :meth:`plot`, :meth:`save`, :meth:`view`.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Times of the logged rows (s).
    labels : list of str
        The logged signals' labels, in the diagram's order.
    stop_reason : str
        ``stop_time``, ``condition`` (the diagram's stop condition held), ``flag`` (a
        ``fail_on`` flag), ``nonfinite`` (a NaN or Inf, named by block), ``failed``
        (a variable-step solver gave up) or ``chattering`` (too many zero crossings
        too close together: a Zeno model).
    ok : bool
        False if the run ended in trouble (``flag``, ``nonfinite``, ``failed``,
        ``chattering``): the case where ``beltsync simulate`` exits with status 3.
    events, event_times, event_blocks :
        The zero crossings a variable-step run located: how many, when (s), whose.
    stop_time : float
        When the run ended (s).
    message : str
        One line: why and when the run ended.
    solver, step, seed, engine :
        Solver name, step (s), the diagram's seed and the engine that ran.
    model : beltsync.Model
        The model that ran (with the run's seed).
    """

    model: object = None

    @classmethod
    def of(cls, run: Run, model) -> "Result":
        """The result of `run` (a :class:`~beltsync.sim.results.Run`, its arrays
        shared, not copied) of `model` (a :class:`beltsync.Model`)."""
        return cls(**{item.name: getattr(run, item.name) for item in fields(Run)},
                   model=model)

    @property
    def ok(self) -> bool:
        return self.stop_reason not in TROUBLE_REASONS

    def __repr__(self) -> str:
        return (f"<beltsync.Result {self.model.name!r}: {self.stop_reason} at "
                f"{self.stop_time:g} s, {self.time.size} rows, signals "
                f"{', '.join(self.labels)}>")

    def _label(self, key: str) -> str:
        if key in self.signals:
            return key
        for label, path in self.model.resolved.log.items():
            if key in (path.text, f"{path.leaf}.{path.port}") and label in self.signals:
                return label
        raise KeyError(f"no logged signal {key!r} (logged: {', '.join(self.labels)})")

    def __getitem__(self, key: str) -> np.ndarray:
        """A logged signal by label (``"theta"``) or block path (``"arm.theta"``).

        Returns
        -------
        ndarray, shape (n, size)
            One column per element, even for a one-element signal.

        Raises
        ------
        KeyError
            For a signal that was not logged.
        """
        values = self.signals[self._label(key)]
        return values[:, None] if values.ndim == 1 else values

    def __contains__(self, key: str) -> bool:
        try:
            self._label(key)
        except KeyError:
            return False
        return True

    @property
    def metrics(self) -> dict:
        """Metrics of the run, as ``beltsync simulate --json`` prints them: Table 3's
        columns for an engagement, else final value, minimum and maximum per element."""
        return run_metrics(self)

    def summary(self) -> dict:
        """The facts of the run: stop reason and time, message, solver, step, seed,
        engine (``path``), number of rows, the diagram's name and the metrics; what
        ``beltsync simulate --json`` prints (less the files), NaN as None."""
        data = dict(super().summary())
        data["diagram"] = self.model.name
        data["metrics"] = self.metrics
        return json_ready(data)

    def summary_text(self) -> str:
        """The readable summary ``beltsync simulate`` prints."""
        return summary_text(self, self.model.name)

    def to_response(self, title: str | None = None):
        """The logged signals as a python-control time response (:meth:`Run.to_response
        <beltsync.sim.results.Run.to_response>`), titled ``"NAME: SOLVER run"``."""
        return super().to_response(title or f"{self.model.name}: {self.solver} run")

    def plot(self, signals=None, axes=None):
        """Plot logged signals against time, one panel each.

        Parameters
        ----------
        signals : list of str, optional
            Labels or paths (default: every logged signal).
        axes : sequence of matplotlib Axes, optional
            One per signal; made in a new figure if not given.

        Returns
        -------
        list of matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt
        signals = self.labels if signals is None else list(signals)
        if axes is None:
            _, axes = plt.subplots(len(signals), 1, sharex=True, squeeze=False,
                                   figsize=(6, 2.2 * len(signals) + 0.6))
            axes = list(axes[:, 0])
        for ax, key in zip(axes, signals):
            values = self[key]
            for k in range(values.shape[1]):
                # labels drawn as text, not mathtext ($ and \ in a label are literal)
                name = key if values.shape[1] == 1 else f"{key}[{k}]"
                ax.plot(self.time, values[:, k], lw=1.2,
                        label=name.replace("$", r"\$"))
            ax.set_ylabel(key.replace("$", r"\$"))
            ax.grid(alpha=0.3)
            if values.shape[1] > 1:
                ax.legend(fontsize=8)
        axes[-1].set_xlabel("t (s)")
        return list(axes)

    def view(self):
        """The interactive view of this run (:class:`beltsync.api.view.View`; its
        ``.html`` is the page of ``beltsync view``)."""
        from beltsync.api.view import view_of
        return view_of(self)

    def _repr_html_(self) -> str:
        """The run's summary with a plot (Jupyter shows it for a result)."""
        from beltsync.view.notebook import result_html
        return result_html(self, self.model.name, json_ready(self.metrics))

    @user_errors
    def save(self, folder, figures: bool = True) -> list[Path]:
        """Write the run as ``beltsync simulate --out`` does.

        Files: ``NAME.csv`` (time and every element), ``NAME.npz``, ``NAME.json``
        (summary and signals); with `figures`, Figures 9-13 for an engagement
        (``NAME_geometry.png`` ...), else one ``LABEL.png`` per logged signal.

        Parameters
        ----------
        folder : path
            Made if missing.
        figures : bool
            Also write the figures.

        Returns
        -------
        list of Path

        Raises
        ------
        beltsync.DiagramError
            If two log labels would be written to the same figure file (``a.b`` and
            ``a_b``); nothing is written then.
        """
        out = Path(folder)
        name = self.model.name
        # an engagement's figures come from the extension point beltsync.result_files
        # (the paper's application gives them); without it, one figure per signal
        engagement = entries("beltsync.result_files").get("engagement") \
            if is_engagement(self) else None
        if figures and not engagement:
            unique_names(self.labels, file=self.model.file)   # before writing anything
        files = [self.to_csv(out / f"{name}.csv"), self.to_npz(out / f"{name}.npz"),
                 self.to_json(out / f"{name}.json")]
        if figures:
            if engagement:
                files += engagement(self, self.model.resolved, out, prefix=f"{name}_")
            else:
                # deferred: the figures' module imports matplotlib (heavy)
                from beltsync.analysis.figures import signal_figures
                files += signal_figures(self, out)
        return files
