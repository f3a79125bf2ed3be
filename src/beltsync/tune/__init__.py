"""Response optimization: a diagram's parameters tuned toward an objective under
constraints, over batched runs (``beltsync tune STUDY.yaml``, ``Model.tune``;
docs/tuning.md).

- :mod:`beltsync.tune.spec`: the tuning study file, checked (:func:`load_tuning`);
- :mod:`beltsync.tune.measures`: integrals, step metrics, margins, slacks of one run;
- :mod:`beltsync.tune.search`: the batched evaluations, the optimizers, the history;
- :mod:`beltsync.tune.output`: the tuned values, the patch, the history, the figures.
"""

from beltsync.tune.search import Evaluation, TuneOutcome, Tuning, tune
from beltsync.tune.spec import TuneSpec, load_tuning, tuning_from_dict

__all__ = ["Evaluation", "TuneOutcome", "TuneSpec", "Tuning", "load_tuning", "tune",
           "tuning_from_dict"]
