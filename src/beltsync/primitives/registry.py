"""Which block types exist: the registry, and where its entries come from.

A block type is a :class:`~beltsync.primitives.base.Primitive` subclass made known to
diagrams by its ``type_name`` with :func:`register` (a class decorator, or a plain call
``register(MyBlock)``). Types come from three places, all through that one call:

- the modules of the package :mod:`beltsync.primitives`: importing the package imports
  every module in its folder (found by listing the folder, not from a list kept by
  hand), and each registers its types;
- *block libraries*: installed distributions that declare an entry point in the group
  ``beltsync.blocks`` (:data:`ENTRY_POINT_GROUP`). The entry point names a module
  (``mylib.blocks``: importing it registers its types with ``@register``) or a
  callable of no arguments that returns the block types to register (``mylib:blocks``).
  A library is loaded the first time anything asks which types exist
  (:func:`block_types`, :func:`get_type`), once per process; ``beltsync blocks`` then
  lists its types and diagrams use them by type name like the built-in ones;
- any module a program imports before it loads a diagram (``@register`` at import).

A library that fails to load, or a type name registered twice by two different
classes, is a :class:`~beltsync.errors.BeltsyncError` naming the entry point (one line,
exit status 2 on the command line): a block that silently does not exist would make a
diagram fail later with a misleading "unknown block type".

In a package's ``pyproject.toml``::

    [project.entry-points."beltsync.blocks"]
    mylib = "mylib.blocks"
"""

from __future__ import annotations

import difflib
import importlib
import importlib.metadata
import pkgutil
import types

from beltsync.errors import BeltsyncError, ParameterError

__all__ = ["ENTRY_POINT_GROUP", "register", "block_types", "get_type", "load_libraries",
           "import_modules", "unregister", "LibraryError"]

#: The entry point group of block libraries.
ENTRY_POINT_GROUP = "beltsync.blocks"

_REGISTRY: dict = {}
_LOADED: dict = {}          # entry point name -> its value, once loaded
_FAILED: dict = {}          # entry point name -> the one line of its failure
_SCANNED = False            # whether the installed distributions were listed


class LibraryError(BeltsyncError):
    """A block library could not be loaded, or registers a name already taken."""


def register(cls):
    """Make the block type `cls` known to diagrams by its ``type_name``; returns `cls`
    (so it serves as a class decorator).

    Raises
    ------
    TypeError
        If `cls` has no ``type_name``, or another class already has that name.
    """
    if not isinstance(cls, type) or not getattr(cls, "type_name", ""):
        raise TypeError(f"{getattr(cls, '__name__', cls)!r} has no type_name")
    known = _REGISTRY.get(cls.type_name)
    if known is not None and known is not cls:
        raise TypeError(f"block type {cls.type_name!r} registered twice: by "
                        f"{known.__module__}.{known.__qualname__} and "
                        f"{cls.__module__}.{cls.__qualname__}")
    _REGISTRY[cls.type_name] = cls
    return cls


def unregister(type_name: str) -> None:
    """Forget the block type `type_name` (tests that register a type of their own take
    it away again); an unknown name is ignored."""
    _REGISTRY.pop(type_name, None)


def import_modules(package) -> list[str]:
    """Import every module of the package `package` (its folder listed, private
    modules, names starting with ``_``, left out); returns their names.

    What ``beltsync.primitives`` does at import, and what a block library with many
    modules may do in its own ``__init__``.
    """
    names = []
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        importlib.import_module(f"{package.__name__}.{info.name}")
        names.append(f"{package.__name__}.{info.name}")
    return names


def _entry_points():
    return importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)


def load_libraries(rescan: bool = False) -> list[str]:
    """Load every installed block library not yet loaded (entry point group
    :data:`ENTRY_POINT_GROUP`); returns the names of the entry points loaded now.

    The installed distributions are listed once per process (listing them reads
    every distribution's metadata: milliseconds, too slow for each block a diagram
    makes); `rescan` lists them again, for a library installed while the process
    runs.

    Raises
    ------
    LibraryError
        If an entry point cannot be imported, its callable raises or returns something
        other than block types, or a name is taken (one line naming the entry point).
    """
    global _SCANNED
    if _SCANNED and not rescan and not _FAILED:
        return []
    _SCANNED = True
    done = []
    for point in sorted(_entry_points(), key=lambda e: e.name):
        if point.name in _LOADED:
            continue
        if point.name in _FAILED:           # refused again: never silently missing
            raise LibraryError(_FAILED[point.name])
        where = f"block library {point.name!r} (entry point {point.value!r} in group " \
                f"{ENTRY_POINT_GROUP!r})"
        try:
            value = point.load()
            if not isinstance(value, types.ModuleType):
                if not callable(value):
                    raise TypeError(f"expected a module or a callable, got {value!r}")
                kinds = list(value() or ())
                for kind in kinds:
                    register(kind)
        except Exception as error:          # a third party's code: any failure
            _FAILED[point.name] = f"{where}: could not be loaded: " \
                                  f"{type(error).__name__}: {error}"
            raise LibraryError(_FAILED[point.name]) from None
        _LOADED[point.name] = value
        done.append(point.name)
    return done


def block_types() -> dict:
    """All registered block types by name, sorted.

    The built-in types are always among them (importing this module runs the
    ``beltsync.primitives`` package's ``__init__``, which imports its modules), and the
    installed block libraries are loaded on the first call (:func:`load_libraries`).
    """
    load_libraries()
    return dict(sorted(_REGISTRY.items()))


def get_type(type_name: str):
    """The block type called `type_name`.

    Raises
    ------
    ParameterError
        If there is none, suggesting the closest names.
    """
    types_ = block_types()
    if type_name not in types_:
        close = difflib.get_close_matches(str(type_name), list(types_), n=3, cutoff=0.5)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise ParameterError(f"unknown block type {type_name!r}{hint}")
    return types_[type_name]
