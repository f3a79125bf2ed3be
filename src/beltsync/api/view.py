"""The interactive view of a run (``Model.view()``, ``Result.view()``): :class:`View`.

The page itself is :mod:`beltsync.view`'s; this module hands it the model and the
result. ``beltsync view`` and ``beltsync serve``: :mod:`beltsync.api.serving`.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from beltsync.api.errors import user_errors
from beltsync.errors import DiagramError

__all__ = ["View", "view_of", "write_text"]


class View:
    """The view of one run: :attr:`html` is the whole self-contained page.

    In a notebook it shows itself in a frame (``_repr_html_``); :meth:`save` writes
    the page to a file that opens in any browser without a network.

    Attributes
    ----------
    html : str
        The page.
    result : beltsync.Result
        The run it shows.
    """

    def __init__(self, html: str, result):
        self.html, self.result = html, result

    def __str__(self) -> str:
        return self.html

    def __repr__(self) -> str:
        return (f"<beltsync.View of {self.result.model.name!r}: {len(self.html)} "
                f"characters>")

    def _repr_html_(self) -> str:
        from beltsync.view.notebook import iframe_html
        return iframe_html(self.html)

    @user_errors
    def save(self, path) -> Path:
        """Write the page to `path` (a temporary name first, moved into place when
        complete). Returns the path."""
        return write_text(Path(path), self.html)


def view_of(result, live: bool = False, version: int = 0) -> View:
    """The :class:`View` of `result` (a :class:`beltsync.Result`)."""
    from beltsync.sim.results import json_ready
    from beltsync.view.page import view_page
    html = view_page(result.model.resolved, result, json_ready(result.metrics),
                     live=live, version=version)
    return View(html, result)


def write_text(path: Path, text: str) -> Path:
    """Write `text` to the .html file `path`: to a temporary name in its folder, then
    moved into place (nothing half-written is left). DiagramError for another
    suffix."""
    if path.suffix.lower() not in (".html", ".htm"):
        raise DiagramError(f"{path}: expected an .html file")
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(suffix=".html", dir=path.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
