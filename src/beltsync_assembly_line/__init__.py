"""The paper's application, beside the toolbox: a planar two-link arm catching slots
on a moving belt (LHG guidance, computed-torque PI control), reproduced and taken
further.

The toolbox (:mod:`beltsync`) imports nothing of this package (``tests/test_layers.py``
checks it); the package adds itself to the toolbox through the toolbox's public
extension points, declared as entry points in ``pyproject.toml``, as a third party's
library would (docs/develop.md, "The application beside the toolbox"):

- ``beltsync.blocks``: its block types (:mod:`.blocks`);
- ``beltsync.commands``: ``beltsync reproduce`` and ``beltsync capture`` (:mod:`.cli`);
- ``beltsync.studies``: the study keys ``paper:`` and ``guidance:`` and their report
  sections (:mod:`.report`);
- ``beltsync.sweep_values``: a sweep grid's values read from a scenario file
  (``{scenarios: FILE}``; :mod:`.paper.scenarios`);
- ``beltsync.result_files``: an engagement's figures for ``Result.write``
  (:mod:`.paper.belt`);
- ``beltsync.bench``: the hand-fused engagement kernel of ``beltsync bench``
  (:mod:`.bench`).

Its Python API (:mod:`.api`): ``reproduce``, ``reproduce_table_text``, ``paper_study``,
``load_capture``, ``run_capture``, ``capture_configurations``; the rest is in
:mod:`.paper` (the reproduction: scenarios, Table 3, the studies behind Table 2) and
:mod:`.capture` (guidance laws compared, capture-region maps).
"""

from __future__ import annotations

import importlib

#: The names of :mod:`.api`, read from the package on first use (``import
#: beltsync_assembly_line.blocks``, what the block registry does, stays light).
API_NAMES = ("reproduce", "reproduce_table_text", "paper_study", "load_capture",
             "run_capture", "capture_configurations")

__all__ = list(API_NAMES)


def __getattr__(name):
    if name in API_NAMES:
        value = getattr(importlib.import_module("beltsync_assembly_line.api"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'beltsync_assembly_line' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(API_NAMES))
