"""Where the fast path keeps compiled code, and whether a structure is compiled already;
nothing here imports numba (``engine="auto"`` asks before anything is compiled).

The generated module of a structure (:mod:`beltsync.sim.codegen`) is written to the
cache folder (``BELTSYNC_CACHE``, default ``~/.cache/beltsync``) as ``bs_DIGEST.py``,
DIGEST a hash of its text; numba keeps its machine code beside it in ``__pycache__``.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from beltsync.errors import BeltsyncError
from beltsync.sim.codegen import module_source
from beltsync.sim.layout import Layout

__all__ = ["cache_dir", "ready_cache_dir", "is_compiled", "MODULES", "source_digest",
           "generated_source", "in_numba_cache"]

#: Generated modules imported in this process, by digest (beltsync.sim.compiled).
MODULES: dict = {}


def cache_dir() -> Path:
    """Where generated modules and numba's machine code are kept."""
    root = os.environ.get("BELTSYNC_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "beltsync"


def ready_cache_dir() -> Path:
    """:func:`cache_dir`, created if missing.

    Raises
    ------
    BeltsyncError
        One line naming ``BELTSYNC_CACHE`` (or the default folder) when the folder
        cannot be made or written: a file of that name, no permission.
    """
    folder = cache_dir()
    where = (f"BELTSYNC_CACHE={os.environ['BELTSYNC_CACHE']}"
             if os.environ.get("BELTSYNC_CACHE") else f"the compile cache {folder}")
    if folder.exists() and not folder.is_dir():
        raise BeltsyncError(f"{where}: is a file, not a folder (the compile cache is a "
                            "folder; point BELTSYNC_CACHE at one)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise BeltsyncError(f"{where}: cannot make the compile cache folder: "
                            f"{error.strerror or type(error).__name__}") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise BeltsyncError(f"{where}: the compile cache folder is not writable (point "
                            "BELTSYNC_CACHE at a folder of your own)")
    return folder


def source_digest(source: str) -> str:
    """The name of the generated module of `source` in the cache: a hash of its text."""
    return hashlib.sha1(source.encode()).hexdigest()[:16]


def generated_source(model, layout: Layout) -> str:
    """The generated module's text for `model`: one for every fixed-step method (the
    method's tableau is an argument of its loop)."""
    stop_port = None
    if model.stop is not None:
        stop_port = (layout.flat.index(model.stop.signal.leaf), model.stop.signal.port)
    return module_source(layout, stop_port)


def in_numba_cache(module) -> bool:
    """Whether numba's disk cache holds the generated module's run loop ``run_into``
    (compiled by an earlier process or call), judged by its index file."""
    if module.run_into.signatures:       # compiled (or loaded) in this process
        return True
    return _indexed(Path(module.__file__))


def _indexed(path: Path) -> bool:
    """Whether numba's cache beside the generated module `path` has a readable index of
    its run loop (a damaged one counts as none: the run compiles, healing it)."""
    import pickle
    for index in (path.parent / "__pycache__").glob(f"{path.stem}.run_into-*.nbi"):
        try:
            with open(index, "rb") as stream:
                pickle.load(stream)                     # numba's version
                pickle.loads(stream.read())             # (stamp, overloads)
            return True
        except Exception:  # noqa: BLE001 - any damage: not compiled
            continue
    return False


def is_compiled(model, layout: Layout) -> bool:
    """Whether the fast path of `model`'s structure is compiled already (for every
    fixed-step method at once): in this process, or in numba's disk cache (by an
    earlier process or ``beltsync compile``), so that a run costs no compile."""
    digest = source_digest(generated_source(model, layout))
    module = MODULES.get(digest)
    if module is not None:
        return in_numba_cache(module)
    path = cache_dir() / f"bs_{digest}.py"
    return path.exists() and _indexed(path)
