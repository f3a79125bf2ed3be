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
