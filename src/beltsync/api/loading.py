"""``beltsync.load``: a diagram file, a packaged diagram's name, YAML text or a dict
made a :class:`~beltsync.api.model.Model`.

Text and dicts are resolved in memory (:func:`beltsync.diagram.resolve.load_model_data`;
no file is written). The model keeps how it was loaded, its ``reload(overrides)``, so
that a run with another ``seed`` (or a batch's cases) is the same load with more
overrides.
"""

from __future__ import annotations

import os

from beltsync.api import arguments
from beltsync.api.errors import user_errors
from beltsync.api.model import Model
from beltsync.diagram.datafiles import allowed_folders
from beltsync.diagram.resolve import load_model, load_model_data
from beltsync.diagram.yamlio import from_plain, load_yaml
from beltsync.resources import find_diagram, user_library

__all__ = ["load", "model_from_file", "model_from_data"]


@user_errors
def load(source, set: dict | None = None, library=None, allow_paths=None,
         allow_python: bool = False) -> Model:
    """Read, resolve and check a diagram.

    Parameters
    ----------
    source : str, path or dict
        A diagram file; the name of a packaged diagram (``"engagement"``,
        ``"joint_speed_loop"``, ``"dc_motor"``); YAML text (a string with a newline,
        as :meth:`beltsync.Diagram.to_yaml` gives); or a dict with the structure of the
        YAML file.
    set : dict, optional
        Overrides, as ``beltsync --set``: ``{"v_belt": 1.0, "controller.feedforward":
        False}``. Strings are expressions evaluated in the diagram's parameter scope.
    library : list of path, optional
        More folders of composite blocks, searched after the diagram's own folder and
        before ``BELTSYNC_LIBRARY`` and the packaged ``blocks/``.
    allow_paths : list of path, optional
        Folders the diagram's data files (``from_data``'s ``file``) may be in besides
        the diagram's own folder (the working folder for text or a dict), as
        ``--allow-path``; a name leading anywhere else is refused
        (:mod:`beltsync.diagram.datafiles`).
    allow_python : bool
        Let the diagram name Python functions to import (``module:function`` in a
        ``python_function`` block); refused otherwise (loading never runs code by
        itself). Callables passed from Python (``Diagram.add(..., output=f)``) need
        no permission.

    Returns
    -------
    Model

    Raises
    ------
    beltsync.DiagramError
        With the one-line message ``FILE:LINE: FIELD: what is wrong``. A diagram given
        as text or dict is named ``<string>`` or ``<dict>``.
    TypeError
        An argument of the wrong type (`set` not a dict, `library` or `allow_paths`
        not a list of folders), naming it.
    """
    overrides = {k: arguments.override_text(v)
                 for k, v in arguments.mapping(set, "set").items()}
    folders = [str(p) for p in user_library(arguments.folders(library, "library"))]
    allowed = allowed_folders(arguments.folders(allow_paths, "allow_paths"))
    if isinstance(source, dict):
        return model_from_data(from_plain(source, "<dict>"), "<dict>", overrides,
                               folders, allowed, allow_python)
    if isinstance(source, str) and "\n" in source:
        return model_from_data(load_yaml(text=source), "<string>", overrides, folders,
                               allowed, allow_python)
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(f"source must be a file, a packaged diagram's name, YAML text or "
                        f"a dict, got {type(source).__name__}")
    path = find_diagram(source)
    return model_from_file(path, overrides, folders, allowed, allow_python)


def model_from_file(path, overrides: dict, library: list, allowed: tuple = (),
                    allow_python: bool = False) -> Model:
    """The :class:`Model` of the diagram file `path` with `overrides` (``--set``
    texts), composites found on `library`, data files in `allowed` folders."""

    def reload(extra: dict):
        return load_model(path, {**overrides, **extra}, library, allow_paths=allowed,
                          allow_python=allow_python)
    reload.batch_overrides = dict(overrides)    # simulate_batch derives cases from it
    return Model(reload({}), reload)


def model_from_data(data, shown: str, overrides: dict, library: list,
                    allowed: tuple = (), allow_python: bool = False) -> Model:
    """The :class:`Model` of a diagram read into memory (`data`, from YAML text or a
    dict; no file is written); messages name `shown`, and composites and data files
    are found relative to the working folder (at the time of loading)."""
    here = os.getcwd()
    folders = [*library, here]

    def reload(extra: dict):
        return load_model_data(data, shown, {**overrides, **extra}, folders,
                               folder=here, allow_paths=allowed,
                               allow_python=allow_python)
    reload.batch_overrides = dict(overrides)    # simulate_batch derives cases from it
    return Model(reload({}), reload, shown)
