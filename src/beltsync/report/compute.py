"""Running a study: every simulation, linear analysis and engagement a report shows.

Everything is computed before the PDF is started, so that a run that fails leaves no
partial report. Figures go into a scratch folder that the caller removes. Progress is
written to stderr, one line per run (the paper's engagements count up in place).
"""

from __future__ import annotations

import platform
import sys
import time
import warnings
from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

from beltsync.analysis.summary import run_metrics
from beltsync.report.study import Study
from beltsync.sim.run import simulate

__all__ = ["RunOutcome", "StepOutcome", "LoopOutcome", "Outcome", "compute", "versions",
           "say"]

#: Distributions whose versions the report lists (beltsync first).
DISTRIBUTIONS = ("beltsync", "control", "numpy", "scipy", "matplotlib", "numba", "PyYAML",
                 "reportlab")


@dataclass
class RunOutcome:
    """One simulation of a study: its entry, result and metrics."""

    entry: object
    result: object
    metrics: dict
    seconds: float


@dataclass
class StepOutcome:
    """One linear analysis: its entry, the analysis dict and the step figures."""

    entry: object
    analysis: dict
    figures: list


@dataclass
class LoopOutcome:
    """One loop broken for the 'bode' section: its step entry, the loop analysis
    (:func:`beltsync.analysis.frequency.loop_analysis`) and its Bode figure."""

    entry: object
    analysis: dict
    figure: Path


@dataclass
class Outcome:
    """All a report shows."""

    study: Study
    scratch: Path
    started: datetime
    runs: list = field(default_factory=list)
    steps: list = field(default_factory=list)
    loops: list = field(default_factory=list)
    versions: dict = field(default_factory=dict)
    seconds: float = 0.0
    extras: dict = field(default_factory=dict)   # a study extension's key -> its runs


def versions() -> dict:
    """``{distribution: version}`` of beltsync and its dependencies, plus Python and
    the platform."""
    out = {}
    for name in DISTRIBUTIONS:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            if name == "beltsync":
                from beltsync.version import __version__
                out[name] = __version__
            else:
                out[name] = "not installed"
    out["Python"] = platform.python_version()
    out["platform"] = f"{platform.system()} {platform.machine()}"
    return out


def say(progress: bool, text: str) -> None:
    """A progress line of the report on stderr (if `progress`)."""
    if progress:
        sys.stderr.write(f"  report: {text}\n")
        sys.stderr.flush()


def compute(study: Study, scratch: Path, seeds: int | None = None,
            progress: bool = True, jobs: int = 0) -> Outcome:
    """Run everything `study` includes.

    Parameters
    ----------
    study : Study
        From :func:`beltsync.report.study.load_study`.
    scratch : Path
        An existing folder for figures; the caller removes it.
    seeds : int, optional
        Noise realisations of a study extension's runs (the paper's engagements;
        default: the study's).
    progress : bool
        Write progress lines to stderr.
    jobs : int
        Processes for a study extension's runs (0: all cores).

    Returns
    -------
    Outcome
    """
    start = time.perf_counter()
    outcome = Outcome(study, Path(scratch), datetime.now(timezone.utc), versions=versions())
    need_runs = any(study.includes(s) for s in ("parameters", "signals", "metrics"))
    if need_runs:
        for k, entry in enumerate(study.runs):
            say(progress, f"run {k + 1}/{len(study.runs)}: {entry.name} "
                           f"({Path(entry.diagram).name}, {entry.engine} engine)")
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = simulate(entry.model, engine=entry.engine)
            outcome.runs.append(RunOutcome(entry, result, run_metrics(result),
                                           time.perf_counter() - t0))
    if study.includes("step"):
        # deferred: it imports matplotlib, python-control, scipy (heavy)
        from beltsync.analysis.linear import step_analysis
        # deferred: it imports matplotlib (heavy)
        from beltsync.analysis.step_figures import step_figures
        for k, entry in enumerate(study.steps):
            say(progress, f"linear analysis {k + 1}/{len(study.steps)}: {entry.name}")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                analysis = step_analysis(entry.model, output=entry.output,
                                         engine=entry.engine)
            folder = outcome.scratch / f"step{k}"
            outcome.steps.append(StepOutcome(entry, analysis, step_figures(analysis, folder)))
    if study.includes("bode"):
        # deferred: it imports matplotlib, python-control, scipy (heavy)
        from beltsync.analysis.frequency import bode_figure, loop_analysis
        for k, entry in enumerate(e for e in study.steps if e.break_at):
            say(progress, f"loop {k + 1}: {entry.name} broken at {entry.break_at}")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                analysis = loop_analysis(entry.model, entry.break_at)
            figure = bode_figure(analysis, outcome.scratch / f"loop{k}.png",
                                 title=f"Loop broken at {entry.break_at}")
            outcome.loops.append(LoopOutcome(entry, analysis, figure))
    from beltsync.report.extensions import active
    for extension, spec in active(study):     # paper:, guidance: ... (their own runs)
        if extension.compute is not None:
            extension.compute(spec, outcome, seeds, progress, jobs)
    outcome.seconds = time.perf_counter() - start
    return outcome
