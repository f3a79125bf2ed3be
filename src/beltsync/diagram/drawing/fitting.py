"""Choosing where a drawing is wrapped into bands, to fit a page or an aspect ratio.

The rule (documented in docs/diagrams.md, "Long drawings: bands"):

- By default a drawing is banded only when it is wider than :data:`DEFAULT_MAX_ASPECT`
  times its height *and* does not fit :data:`DEFAULT_PAGE` at its natural size; it is
  then banded in the fewest bands that fit it at natural size, else the way that prints
  it largest on that page, and left as it is when no banding prints it larger. Every
  drawing that fits is drawn exactly as without bands.
- ``page`` given: banded when it does not fit that page at natural size, in the
  fewest bands that fit, else the way that prints it largest there.
- ``max_aspect`` given: banded when wider than that aspect ratio, in the fewest bands
  that make it no wider, or as close as banding gets.
- ``bands`` given: the diagram's own level in that many bands, nothing chosen.

Only the diagram's own level is cut, into 2 to :data:`MAX_BANDS` bands: an expanded
composite stays whole (its inputs usually feed most of its blocks, so cutting it would
send most of its wires round the margins).
"""

from __future__ import annotations

import re

from beltsync.diagram.drawing.scene import scene_size

__all__ = ["PAGES", "parse_page", "print_scale", "choose_bands", "DEFAULT_PAGE",
           "DEFAULT_MAX_ASPECT", "MAX_BANDS", "PAGE_MARGIN_MM"]

_MM = 72 / 25.4                 # pt per mm
#: Paper sheets by name: (width, height) in mm.
PAGES = {"a4": (210.0, 297.0), "a4-landscape": (297.0, 210.0),
         "a3": (297.0, 420.0), "a3-landscape": (420.0, 297.0),
         "letter": (215.9, 279.4), "letter-landscape": (279.4, 215.9)}
#: A named sheet is used less this margin on every side (mm).
PAGE_MARGIN_MM = 10.0
DEFAULT_PAGE = "a4-landscape"
#: Above this width/height a drawing that does not fit the page may be banded.
DEFAULT_MAX_ASPECT = 2.0
#: The most bands the diagram's level is cut into when the bands are chosen.
MAX_BANDS = 12
_GAIN = 1e-3                    # a print less than 0.1 % larger is not larger


def parse_page(text) -> tuple:
    """The area (width, height) in pt a drawing is fitted into: a sheet named in
    :data:`PAGES` less :data:`PAGE_MARGIN_MM` on each side, ``WIDTHxHEIGHT`` in mm
    taken as the area itself (``160x230``: a 16 cm column), or a (width, height) pair
    in pt, as it is. Raises ValueError."""
    if isinstance(text, tuple):
        return (float(text[0]), float(text[1]))
    name = text.strip().lower()
    if name in PAGES:
        w, h = PAGES[name]
        return ((w - 2 * PAGE_MARGIN_MM) * _MM, (h - 2 * PAGE_MARGIN_MM) * _MM)
    match = re.fullmatch(r"(\d+(?:\.\d*)?)\s*x\s*(\d+(?:\.\d*)?)", name)
    if match:
        w, h = float(match.group(1)), float(match.group(2))
        if w > 0 and h > 0:
            return (w * _MM, h * _MM)
    raise ValueError(f"--page {text!r}: expected one of {', '.join(PAGES)} or "
                     "WIDTHxHEIGHT in mm (e.g. 160x230)")


def print_scale(width: float, height: float, area: tuple) -> float:
    """How much a `width` x `height` pt drawing is scaled to fit `area` (pt)."""
    return min(area[0] / width, area[1] / height)


def choose_bands(model, expand=False, page: str | tuple | None = None,
                 max_aspect: float | None = None, bands: int | None = None) -> dict:
    """The bands to draw `model` in: frame key -> number (only frames with more than
    one; only the diagram's own frame, key ``""``, is ever cut). See the module
    docstring for the rule."""
    if bands is not None:
        if bands < 1:
            raise ValueError(f"--bands {bands}: must be 1 or more")
        return {"": bands} if bands > 1 else {}
    if max_aspect is not None and not max_aspect > 0:
        raise ValueError(f"--max-aspect {max_aspect}: must be a positive number")
    area = parse_page(page or DEFAULT_PAGE)
    width, height, _ = scene_size(model, expand, {})
    fits = print_scale(width, height, area) >= 1.0
    if max_aspect is not None:
        if width / height <= max_aspect:
            return {}
    elif page is not None:
        if fits:
            return {}
    elif fits or width / height <= DEFAULT_MAX_ASPECT:
        return {}
    options = [(1, width, height)]
    for n in range(2, MAX_BANDS + 1):
        w, h, made = scene_size(model, expand, {"": n})
        if made.get("", 1) != n:
            break                       # the diagram has fewer layers than n
        options.append((n, w, h))
    if max_aspect is not None:
        within = [o for o in options if o[1] / o[2] <= max_aspect]
        best = within[0] if within else min(options, key=lambda o: o[1] / o[2] - max_aspect
                                            if o[1] / o[2] > max_aspect else float("inf"))
    else:
        # printed at natural size or larger is enough: the fewest bands that fit, else
        # the fewest within 0.1 % of the largest print (a band that gains less than
        # that is not worth the wires it sends round the margins)
        scales = [min(print_scale(w, h, area), 1.0) for _, w, h in options]
        top = max(scales)
        best = next(o for o, s in zip(options, scales) if s >= top * (1 - _GAIN))
    return {"": best[0]} if best[0] > 1 else {}
