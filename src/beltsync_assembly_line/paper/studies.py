"""``beltsync reproduce --study NAME``: the studies behind the reconstructed Table 2.

- ``select``: :func:`beltsync_assembly_line.paper.seeds.selection_study`, every candidate of the grid
  scored on the seeds ``beltsync reproduce`` reports, checked on as many other seeds;
- ``sensitivity``: :func:`beltsync_assembly_line.paper.sensitivity.sensitivity_study`, every open
  modelling choice on every Table 3 cell;
- ``elbow``: :func:`beltsync_assembly_line.paper.seeds.refit_study`, the feedforward choices that
  speed up the elbow, each with v_Pe refitted on the seed mean;
- ``fold``: :func:`beltsync_assembly_line.paper.fold.fold_study`, why the joint-2 speed minima stay
  shallow: the elbow speed is the tip's radial speed over a lever, checked step by step;
- ``feedforward``: :func:`beltsync_assembly_line.paper.feedforward.feedforward_study`, Table 2 chosen
  again under each candidate tau_f and compared on held-out seeds.

:func:`run_study` returns a study's data and its text table; the command prints one of
them (the JSON object with ``--json``); docs/reproduction.md records what they printed.
"""

from __future__ import annotations

from beltsync_assembly_line.paper.scenarios import Scenarios

__all__ = ["run_study"]


def run_study(name: str, scenarios: Scenarios, seeds: int = 20, progress: bool = True,
              out=None) -> tuple[dict, str]:
    """Run study `name` on `scenarios` with `seeds` noise seeds.

    Parameters
    ----------
    name : {"select", "sensitivity", "elbow", "fold", "feedforward"}
    scenarios : Scenarios
    seeds : int
        Noise seeds per configuration.
    progress : bool
        Progress lines on stderr.
    out : path, optional
        A folder: each study also writes its CSV record there (the records the package
        keeps in ``beltsync/paper/data``; for ``select`` its ceiling).

    Returns
    -------
    (dict, str)
        The study's results, JSON-ready, and its text tables.
    """
    from beltsync.sim.results import json_ready
    if name == "select":
        from beltsync_assembly_line.paper.seeds import noise_seeds, selection_study, selection_text
        chosen_on = noise_seeds(scenarios.seed, seeds)
        check = noise_seeds(chosen_on[-1] if chosen_on else scenarios.seed, seeds)
        current = {c.conf: dict(c.parameters) for c in scenarios.configurations}
        study = selection_study(str(scenarios.diagram), chosen_on, check_seeds=check,
                                current=current, progress=progress)
        text = selection_text(study)
        if out is not None:
            from beltsync_assembly_line.paper.ceiling import write_ceiling
            write_ceiling(study, out)
    elif name == "elbow":
        from beltsync_assembly_line.paper.seeds import noise_seeds, refit_study, refit_text
        current = {c.conf: dict(c.parameters) for c in scenarios.configurations}
        study = refit_study(str(scenarios.diagram), current,
                            noise_seeds(scenarios.seed, seeds), progress=progress)
        text = refit_text(study)
        if out is not None:
            from beltsync_assembly_line.paper.seeds import write_refit_table
            write_refit_table(study, out)
    elif name == "fold":
        from beltsync_assembly_line.paper.fold import fold_study, fold_text
        study = fold_study(scenarios, seeds=seeds, progress=progress)
        text = fold_text(study)
    elif name == "feedforward":
        from beltsync_assembly_line.paper.feedforward import (feedforward_study, feedforward_text,
                                                write_table)
        study = feedforward_study(scenarios, seeds=seeds, progress=progress)
        text = feedforward_text(study)
        if out is not None:
            write_table(study, out)
    elif name == "sensitivity":
        from beltsync_assembly_line.paper.sensitivity import sensitivity_study, sensitivity_text
        study = sensitivity_study(scenarios, seeds=seeds, progress=progress)
        text = sensitivity_text(study)
        if out is not None:
            from beltsync_assembly_line.paper.sensitivity import write_tables
            write_tables(study, out)
    else:
        raise ValueError(f"unknown study {name!r} (select, sensitivity, elbow, "
                         "fold, feedforward)")
    return json_ready(study), text
