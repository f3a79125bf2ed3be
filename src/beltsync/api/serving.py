"""``beltsync view`` and ``beltsync serve``: a diagram file run and shown
(:func:`write_view`), or served and rebuilt when it is saved (:func:`serve`,
:func:`served_build`)."""

from __future__ import annotations

import os
from pathlib import Path

from beltsync.api.errors import user_errors
from beltsync.api.loading import load
from beltsync.api.view import view_of
from beltsync.errors import BeltsyncError, DiagramError

__all__ = ["write_view", "serve", "served_build"]


@user_errors
def write_view(source, output, set: dict | None = None, library=None,
               engine: str = "auto", progress=None, allow_paths=None):
    """``beltsync view``: load and run `source`, write its page to `output`.

    Returns
    -------
    (Path, beltsync.Result)
        The file written and the run (``result.ok`` False: it ended in trouble; the
        page says so and is written all the same).
    """
    output = Path(output)
    if output.suffix.lower() not in (".html", ".htm"):
        raise DiagramError(f"-o {output}: expected an .html file")
    result = load(source, set=set, library=library,
                  allow_paths=allow_paths).simulate(engine=engine, progress=progress)
    return view_of(result).save(output), result


def _model_files(model) -> list:
    """The YAML files a resolved model was read from: its own, its composites'."""
    files = [model.file]
    for node in model.nodes.values():
        if node.is_composite:
            files += _model_files(node.model)
    return list(dict.fromkeys(files))


def _read(path) -> str | None:
    try:
        return Path(path).read_text(encoding="utf-8", errors="replace")
    except (OSError, TypeError):
        return None


def served_build(source, set: dict | None = None, library=None, engine: str = "auto",
                 progress=None, allow_paths=None):
    """The build function of :class:`beltsync.view.server.ViewServer` for the diagram
    file `source`: ``build(version)`` loads and runs it and gives the view, or the
    error page with the one-line message at its line. It never raises: a bug of
    beltsync is shown as one line too (``internal error: ...``), never a traceback."""
    from beltsync.view.page import error_page
    from beltsync.view.server import Built
    path = os.fspath(source)

    def build(version: int):
        if not os.path.isfile(path):
            message = (f"{path}: the file is gone (deleted or renamed?); the view comes "
                       "back when it is saved again")
            return Built(error_page(message, path, None, None, version), [path],
                         error=message)
        try:
            result = load(path, set=set, library=library,
                          allow_paths=allow_paths).simulate(engine=engine,
                                                            progress=progress)
            view = view_of(result, live=True, version=version)
        except BeltsyncError as error:
            message = str(error)
            where = error.file if error.file and os.path.isfile(error.file) else path
            return Built(error_page(message, where, error.line, _read(where), version),
                         [path], error=message)
        except Exception as error:              # a bug: one line, never a traceback
            message = (f"internal error: {type(error).__name__}: {error}; please "
                       "report")
            return Built(error_page(message, path, None, _read(path), version), [path],
                         error=message)

        def signal(name: str) -> dict:
            if name not in result:
                raise KeyError(f"unknown signal {name!r}; logged: "
                               f"{', '.join(result.labels)}")
            from beltsync.sim.results import json_ready
            return json_ready({"name": name, "time": result.time,
                               "values": result[name]})
        return Built(view.html, _model_files(result.model.resolved), signal)
    return build


@user_errors
def serve(source, set: dict | None = None, library=None, host: str = "127.0.0.1",
          port: int = 8765, engine: str = "auto", progress=None, ready=None,
          poll: float = 0.5, allow_paths=None):
    """``beltsync serve``: serve the view of the diagram file `source` on this
    computer until interrupted, rebuilt whenever the file (or a composite's file) is
    saved.

    Parameters
    ----------
    source : path
        A diagram file.
    set, library, allow_paths :
        As :func:`beltsync.load`.
    host : str
        A loopback address (127.0.0.1, ::1, localhost); others are refused.
    port : int
        0: any free port.
    engine : str
        As :meth:`beltsync.Model.simulate`.
    progress : callable, optional
        Called with a line of text when something slow starts (a first compile) and
        when the view is rebuilt (or the file fails to load).
    ready : callable, optional
        Called with the :class:`beltsync.view.server.ViewServer` once it listens
        (its ``url``); the tests stop it with ``shutdown()``.
    poll : float
        Seconds between looks at the files (0.5).

    Raises
    ------
    beltsync.DiagramError
        A host that is not local, a port that cannot be listened on, a `source` that
        is not a file.
    """
    from beltsync.resources import find_diagram
    from beltsync.view.server import ViewServer, check_host
    try:
        check_host(host)
    except ValueError as error:
        raise DiagramError(str(error)) from None
    if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
        raise DiagramError(f"--port {port!r}: expected a whole number 0..65535")
    path = find_diagram(source)
    if not os.path.isfile(path):
        raise DiagramError("no such file (serve watches a diagram file)", file=str(path))
    build = served_build(path, set=set, library=library, engine=engine,
                         progress=progress, allow_paths=allow_paths)
    try:
        server = ViewServer(build, host=host, port=port, poll=poll, tell=progress)
    except OSError as error:
        raise DiagramError(f"cannot listen on {host}:{port} ({error.strerror or error}); "
                           "choose another --port") from None
    if ready is not None:
        ready(server)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    return server
