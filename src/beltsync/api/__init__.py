"""The public Python API of beltsync (re-exported by :mod:`beltsync`).

The layers below it (diagram, sim, analysis, report, ...) are the implementation; this
package is the surface a user imports and the command line calls. (The paper's
application has its own, :mod:`beltsync_assembly_line.api`.)

Its names load their modules on first use (``beltsync.api.load`` imports
:mod:`beltsync.api.model` when first read): this table is the one seam where the
package's start-up is decided. ``import beltsync.api`` imports nothing but the standard
library, so the command line's start (``beltsync --help``, ``beltsync blocks``) pays
only for what its command uses; python-control, scipy.signal, matplotlib and numba are
imported by the modules of the commands that need them, when they run.
"""

from __future__ import annotations

import importlib

#: Public name -> the module of ``beltsync.api`` that defines it.
_NAMES = {
    "load": "loading", "Model": "model", "ENGINES": "model",
    "Result": "result", "StepAnalysis": "step",
    "BodeAnalysis": "bode", "frequency_grid": "bode",
    "Diagram": "builder",
    "block_types": "catalog", "block_reference": "catalog", "check_solver": "catalog", "check_page": "catalog",
    "json_schema": "catalog",
    "load_study": "studies", "make_report": "studies",
    "run_bench": "bench", "startup_bench": "bench",
    "load_sweep": "sweeps", "run_sweep": "sweeps", "missing_extra": "sweeps",
    "load_tuning": "tuning", "run_tuning": "tuning", "write_tuning": "tuning",
    "tuning_table_text": "tuning", "TUNE_METHODS": "tuning",
    "MAX_TUNE_EVALUATIONS": "tuning",
    "View": "view", "write_view": "serving", "serve": "serving",
}

__all__ = sorted(_NAMES)


def __getattr__(name):
    if name in _NAMES:
        value = getattr(importlib.import_module(f"beltsync.api.{_NAMES[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'beltsync.api' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_NAMES))
