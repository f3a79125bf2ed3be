"""The public API's arguments checked where they enter: a wrong type raises a
``TypeError`` and a wrong value or shape a :class:`~beltsync.errors.DiagramError`, each
naming the argument and what it must be, before any lower layer sees the value (which
would fail somewhere deep inside, naming nothing the caller wrote).
"""

from __future__ import annotations

import math
import numbers
import os

from beltsync.errors import DiagramError

__all__ = ["mapping", "folders", "allowing", "choice", "number", "whole", "optional_text", "flag",
           "vector", "mappings", "seeds", "drawing_options", "frequencies"]


def _kind(value) -> str:
    return type(value).__name__


def mapping(value, name: str) -> dict:
    """`value` (a dict with text keys, or None: empty) as a dict."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise TypeError(f"{name} must be a dict of overrides such as {{'v_belt': 1.0}}, "
                        f"got {_kind(value)}")
    for key in value:
        if not isinstance(key, str) or not key.strip():
            raise TypeError(f"{name}: every key must be a parameter path (a non-empty "
                            f"str), got {key!r}")
    return dict(value)


def mappings(value, name: str) -> list | None:
    """`value` (a list of dicts, or None) as a list."""
    if value is None:
        return None
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be a list of dicts (one per case), got {_kind(value)}")
    return [mapping(item, f"{name}[{i}]") for i, item in enumerate(value)]


def folders(value, name: str) -> list:
    """`value` (a list of folder paths, one path, or None) as a list of paths."""
    if value is None:
        return []
    if isinstance(value, (str, os.PathLike)):
        return [value]
    if isinstance(value, (bytes, dict)) or not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be a list of folders (str or Path), got {_kind(value)}")
    items = list(value)
    for item in items:
        if not isinstance(item, (str, os.PathLike)):
            raise TypeError(f"{name} must be a list of folders (str or Path); an item is "
                            f"{_kind(item)}")
    return items


def choice(value, name: str, options, allow_none: bool = False):
    """`value`, one of `options` (texts)."""
    if value is None and allow_none:
        return None
    if not isinstance(value, str):
        raise TypeError(f"{name} must be one of {', '.join(map(repr, options))} (a str), "
                        f"got {_kind(value)}")
    if value not in options:
        raise DiagramError(f"{name} {value!r}: expected one of "
                           f"{', '.join(map(repr, options))}", field=name)
    return value


def optional_text(value, name: str, what: str):
    """`value`, a non-empty str or None."""
    if value is None:
        return None
    if not isinstance(value, str):
        raise TypeError(f"{name} must be {what} (a str), got {_kind(value)}")
    if not value.strip():
        raise DiagramError(f"{name}: expected {what}, got an empty text", field=name)
    return value


def flag(value, name: str) -> bool:
    """`value`, a bool."""
    import numpy as np
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {_kind(value)}")
    return bool(value)


def number(value, name: str, *, positive: bool = False, allow_none: bool = True):
    """`value` as a finite float (positive if asked), or None where allowed."""
    import numpy as np
    if value is None and allow_none:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number{' > 0' if positive else ''}, got "
                        f"{_kind(value)}")
    value = float(value)
    if not math.isfinite(value) or (positive and value <= 0):
        raise DiagramError(f"{name} {value!r}: expected a finite number"
                           f"{' > 0' if positive else ''}", field=name)
    return value


def whole(value, name: str, minimum: int = 0, allow_none: bool = True):
    """`value` as an int >= `minimum`, or None where allowed."""
    import numpy as np
    if value is None and allow_none:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be a whole number (int) >= {minimum}, got "
                        f"{_kind(value)}")
    if value < minimum:
        raise DiagramError(f"{name} {value!r}: expected a whole number >= {minimum}",
                           field=name)
    return int(value)


def seeds(value, name: str):
    """`value`, a list of whole numbers >= 0, or None."""
    if value is None:
        return None
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be a list of whole numbers >= 0, got {_kind(value)}")
    return [whole(seed, f"{name}[{i}]", allow_none=False) for i, seed in enumerate(value)]


def vector(value, name: str, size: int) -> np.ndarray:
    """`value` as a finite float vector of `size` elements."""
    import numpy as np
    if isinstance(value, (str, bytes, dict)):
        raise TypeError(f"{name} must be a list of {size} numbers, got {_kind(value)}")
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a list of {size} numbers, got "
                        f"{_kind(value)}") from None
    if array.ndim > 1 or array.size != size:
        raise DiagramError(f"{name}: expected {size} numbers, got shape {array.shape}",
                           field=name)
    if not np.all(np.isfinite(array)):
        raise DiagramError(f"{name}: expected finite numbers", field=name)
    return array.reshape(size)


def drawing_options(expand, page, max_aspect, bands) -> tuple:
    """The drawing options of ``Model.draw`` and ``Model.layout``, checked."""
    expand = flag(expand, "expand")
    page = optional_text(page, "page", "a page size such as 'a4'")
    max_aspect = number(max_aspect, "max_aspect", positive=True)
    bands = whole(bands, "bands", minimum=1)
    if page is not None:
        from beltsync.diagram.drawing.fitting import parse_page
        try:
            parse_page(page)
        except ValueError as error:
            raise DiagramError(str(error).replace("--page", "page", 1),
                               field="page") from None
    return expand, page, max_aspect, bands


def frequencies(omega):
    """`omega` (rad/s) checked: None, or positive finite frequencies in a list."""
    import numpy as np
    if omega is None:
        return None
    if isinstance(omega, (str, bytes, dict)) or not hasattr(omega, "__len__"):
        raise TypeError(f"omega must be a list of frequencies (rad/s), got "
                        f"{type(omega).__name__}")
    try:
        array = np.asarray(omega, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("omega must be a list of frequencies (rad/s), numbers") from None
    if array.ndim != 1 or array.size == 0 or not np.all(np.isfinite(array)) \
            or np.any(array <= 0):
        raise DiagramError(f"omega: expected positive finite frequencies (rad/s) in a "
                           f"list, got shape {array.shape}", field="omega")
    return array


def allowing(value, name: str = "allow_paths"):
    """A context in which the folders `value` (:func:`folders`'s) are allowed to every
    diagram load (``--allow-path`` of the commands that run studies:
    :func:`beltsync.diagram.datafiles.allowing`)."""
    from beltsync.diagram.datafiles import allowing as allow
    return allow(folders(value, name))
