"""The application's commands, added to ``beltsync`` through the extension point
``beltsync.commands`` (:mod:`beltsync.cli`): ``reproduce`` (:mod:`.reproduce`) and
``capture`` (:mod:`.capture`). Each calls only :mod:`beltsync_assembly_line.api` (and
the toolbox's :mod:`beltsync.api`), as the toolbox's commands call only theirs.
"""
