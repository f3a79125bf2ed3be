"""Extension points: what installed distributions add to beltsync, found by entry point
group, so that the toolbox never imports them.

Each extension point is an entry point group ``beltsync.NAME`` (the table below) and is
documented by the module that consumes it. An entry point's name is what it adds (a
command's name, a study section's key, a sweep value source's key); its value is
an importable object (``module`` or ``module:attribute``) of the kind that module
expects. A program that is not installed may add the same objects with :func:`add`
before it asks for them.

======================== ============================================== ==============================
group                    adds                                           consumed by
======================== ============================================== ==============================
``beltsync.blocks``      block types                                    :mod:`beltsync.primitives.registry`
``beltsync.commands``    ``beltsync`` commands (a module with           :mod:`beltsync.cli`
                         ``add_command(subparsers)``)
``beltsync.studies``     study file keys, their report sections and     :mod:`beltsync.report.extensions`
                         runs (a :class:`~beltsync.report.extensions.StudyExtension`)
``beltsync.sweep_values`` sources of a sweep grid's values              :mod:`beltsync.sweep.values`
                         (``{source: ...}`` in a grid)
``beltsync.result_files`` the files ``Result.write`` makes of a kind    :mod:`beltsync.api.result`
                         of run (figures of an engagement)
``beltsync.bench``       hand-fused kernels ``beltsync bench`` measures :mod:`beltsync.bench.run`
                         the fast path against
======================== ============================================== ==============================

``beltsync.blocks`` keeps its own loader (:func:`beltsync.primitives.registry.load_libraries`:
a library's module registers its types as it is imported); the others are read with
:func:`entries`.

An entry point that cannot be loaded is an :class:`ExtensionError` naming it (one line,
exit status 2 on the command line): an extension that silently does not exist would make
a study or a command fail later with a misleading message.
"""

from __future__ import annotations

import importlib.metadata

from beltsync.errors import BeltsyncError

__all__ = ["GROUPS", "ExtensionError", "entries", "add"]

#: The extension points' entry point groups (besides ``beltsync.blocks``).
GROUPS = ("beltsync.commands", "beltsync.studies", "beltsync.sweep_values",
          "beltsync.result_files", "beltsync.bench")

_LOADED: dict = {}      # group -> {name: object}, once read
_ADDED: dict = {}       # group -> {name: object}, added by add()


class ExtensionError(BeltsyncError):
    """An entry point of an extension point could not be loaded."""


def add(group: str, name: str, value) -> None:
    """Add `value` under `name` to extension point `group` (a program's own extension,
    without installing a distribution); it wins over an installed one of that name."""
    if group not in GROUPS:
        raise ValueError(f"no extension point {group!r} (known: {', '.join(GROUPS)})")
    _ADDED.setdefault(group, {})[name] = value


def entries(group: str) -> dict:
    """``{name: object}`` of extension point `group`: its installed entry points, each
    loaded once per process, and what :func:`add` added, sorted by name.

    Raises
    ------
    ExtensionError
        If an entry point cannot be imported (one line naming it).
    """
    if group not in GROUPS:
        raise ValueError(f"no extension point {group!r} (known: {', '.join(GROUPS)})")
    if group not in _LOADED:
        found = {}
        for point in sorted(importlib.metadata.entry_points(group=group),
                            key=lambda e: e.name):
            try:
                found[point.name] = point.load()
            except Exception as error:      # another distribution's code: any failure
                raise ExtensionError(
                    f"extension {point.name!r} (entry point {point.value!r} in group "
                    f"{group!r}) could not be loaded: {type(error).__name__}: "
                    f"{error}") from None
        _LOADED[group] = found
    return dict(sorted({**_LOADED[group], **_ADDED.get(group, {})}.items()))
