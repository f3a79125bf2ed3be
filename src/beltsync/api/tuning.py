"""Tuning studies in the public API: read one, run its search, write its outputs
(``beltsync tune``; docs/tuning.md). ``Model.tune`` tunes a loaded model directly."""

from __future__ import annotations

from beltsync.api import arguments
from beltsync.api.errors import user_errors

__all__ = ["load_tuning", "run_tuning", "write_tuning", "tuning_table_text",
           "TUNE_METHODS", "MAX_TUNE_EVALUATIONS"]

#: The optimizers of a tuning study (docs/tuning.md, "optimizer").
TUNE_METHODS = ("nelder-mead", "powell", "differential-evolution", "gradient")
#: The largest evaluation budget a study may ask for.
MAX_TUNE_EVALUATIONS = 100_000


@user_errors
def load_tuning(path, allow_paths=None):
    """Read and check a tuning study (a file, or a packaged study's name:
    ``"dc_motor_tuning"``); returns its :class:`beltsync.tune.TuneSpec`. `allow_paths`
    are folders its diagram's data files may be in (``--allow-path``).

    Raises
    ------
    beltsync.DiagramError
        With the file, line and field of the first problem.
    """
    from beltsync.tune import load_tuning as load
    with arguments.allowing(allow_paths):
        return load(path)


@user_errors
def run_tuning(spec, progress=None, on_evaluation=None, scheduler: str = "local",
               address: str | None = None, jobs: int = 0, allow_paths=None):
    """Run the search of `spec` (from :func:`load_tuning`); returns the
    :class:`beltsync.tune.TuneOutcome` (also when interrupted: its ``status`` says so).

    Parameters
    ----------
    spec : beltsync.tune.TuneSpec
        The study.
    progress : callable, optional
        Called with one line (evaluations, best so far, time left) as it goes.
    on_evaluation : callable, optional
        Called with each evaluation.
    scheduler : {"local", "dask"}
        Where the candidates' runs are: this process, or chunks on Dask distributed
        workers (the same outcome, bit for bit; docs/tuning.md, "On Dask").
    address : str, optional
        A running Dask scheduler (``tcp://host:8786``); without it ``dask`` starts a
        ``LocalCluster`` on this machine.
    jobs : int
        The LocalCluster's worker processes (0: one per core).
    allow_paths : list of path, optional
        Folders the diagram's data files may be in besides its own (``--allow-path``),
        for every load of the search (in the LocalCluster's workers too; workers of a
        scheduler at `address` are started elsewhere and do not have them).
    """
    from beltsync.tune import tune
    with arguments.allowing(allow_paths):
        return tune(spec, progress=progress, on_evaluation=on_evaluation,
                    scheduler=scheduler, address=address, jobs=jobs)


def write_tuning(outcome, folder, allow_paths=None) -> dict:
    """Write the outputs of `outcome` into `folder` (docs/tuning.md, "Outputs");
    returns ``{kind: path}``; `allow_paths` as :func:`run_tuning`'s (the figure's
    runs)."""
    from beltsync.tune.output import write_outputs
    with arguments.allowing(allow_paths):
        return write_outputs(outcome, folder)


def tuning_table_text(outcome) -> str:
    """The before/after table ``beltsync tune`` prints."""
    from beltsync.tune.output import table_text
    return table_text(outcome)
