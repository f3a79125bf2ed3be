"""Drawing a scene (:func:`beltsync.diagram.drawing.scene.scene`) as SVG text, each
block, frame and wire its own addressable element.

The picture is the one :mod:`beltsync.diagram.drawing.render` draws with matplotlib
(the same boxes, colours, wires and text positions, 1 pt of the scene = 1 SVG user
unit), written directly so that the interactive view (:mod:`beltsync.view`) can find
a wire or a block by its ``data-`` attributes:

- a block: ``<g class="block" data-key="controller">``;
- a frame (the diagram's, or an expanded composite's):
  ``<g class="frame" data-key="controller">``;
- a wire: ``<g class="wire" data-wire="3" data-source="controller.tau">`` holding the
  visible line and a wider transparent line that takes the pointer.

Text is written as drawn (escaped), each string stretched or squeezed to the width
the layout measured for it (``textLength``), so a browser's font cannot make a label
overflow its box.
"""

from __future__ import annotations

from html import escape

from beltsync.diagram.drawing.scene import COLORS, FONTS

__all__ = ["scene_svg"]

_BLOCK_FACE, _BLOCK_EDGE = "#eef3fb", "#1f3b73"   # as render.py
_WIRE, _FEEDBACK = "#333333", "#b0413e"
_FONT = "DejaVu Sans, Bitstream Vera Sans, Verdana, sans-serif"   # matplotlib's


def _color(value: str) -> str:
    """A matplotlib colour of :data:`COLORS` (a grey level as text, or a name/hex)."""
    try:
        level = float(value)
    except ValueError:
        return value
    return "#{0:02x}{0:02x}{0:02x}".format(round(level * 255))


def _n(value: float) -> str:
    """A coordinate, to 0.01 pt."""
    return f"{value:.2f}".rstrip("0").rstrip(".")


def scene_svg(drawing: dict, wire_attributes=None, block_attributes=None,
              element_id: str | None = None) -> str:
    """The SVG element of `drawing` (a scene), y pointing down as SVG's does.

    Parameters
    ----------
    drawing : dict
        :func:`~beltsync.diagram.drawing.scene.scene`'s result.
    wire_attributes : callable, optional
        ``f(index, wire) -> dict`` of extra attributes of each wire's group
        (``data-signal``, a ``class`` added to ``wire``).
    block_attributes : callable, optional
        ``f(box) -> dict`` of extra attributes of each block's or frame's group.
    element_id : str, optional
        The ``id`` of the ``<svg>`` element (also prefixes the arrow marker's id, so
        several drawings can share a page).

    Returns
    -------
    str
        ``<svg ...>...</svg>``, width and height in pt.
    """
    width, height = drawing["width"], drawing["height"]
    prefix = element_id or "beltsync-diagram"

    def y(value):
        return height - value

    def attrs(extra: dict) -> str:
        return "".join(f' {k}="{escape(str(v))}"' for k, v in extra.items() if v is not None)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="beltsync-diagram"'
           f'{attrs({"id": element_id})} width="{_n(width)}pt" height="{_n(height)}pt" '
           f'viewBox="0 0 {_n(width)} {_n(height)}" font-family="{_FONT}">',
           "<defs>"]
    for name, color in (("arrow", _WIRE), ("arrow-feedback", _FEEDBACK)):
        out.append(f'<marker id="{prefix}-{name}" viewBox="0 0 10 10" refX="10" refY="5" '
                   f'markerWidth="7" markerHeight="7" markerUnits="userSpaceOnUse" '
                   f'orient="auto"><path d="M0,1.5 L10,5 L0,8.5 z" fill="{color}"/>'
                   f'</marker>')
    out.append("</defs>")
    texts_of = {}
    for t in drawing["texts"]:
        texts_of.setdefault(t["owner"], []).append(t)
    boxes = drawing["boxes"]

    def text_svg(t) -> str:
        size, weight, style = FONTS[t["role"]]
        w = t["x1"] - t["x0"]
        # matplotlib puts the text box's bottom (descent included) at y0; the
        # baseline sits about 0.23 em above it in DejaVu Sans
        baseline = y(t["y0"]) - 0.23 * size
        extra = ""
        if weight != "normal":
            extra += f' font-weight="{weight}"'
        if style != "normal":
            extra += f' font-style="{style}"'
        return (f'<text class="{t["role"]}" x="{_n(t["x0"])}" y="{_n(baseline)}" '
                f'font-size="{size:g}" fill="{_color(COLORS[t["role"]])}"{extra} '
                f'textLength="{_n(w)}" lengthAdjust="spacingAndGlyphs">'
                f'{escape(t["text"], quote=False)}</text>')

    # frames first (outermost first: the scene lists parents before children), then
    # wires, then blocks, then wire labels: the order render.py's z-orders give
    frames = [b for b in boxes if b["kind"] == "frame"]
    blocks = [b for b in boxes if b["kind"] != "frame"]
    for b in frames:
        root = b["parent"] is None
        extra = dict(block_attributes(b)) if block_attributes else {}
        cls = "frame root" if root else "frame"
        extra["class"] = f"{cls} {extra['class']}" if "class" in extra else cls
        dash = "" if root else ' stroke-dasharray="3,2"'
        out.append(f'<g{attrs({"data-key": b["key"], **extra})}>')
        out.append(f'<rect x="{_n(b["x0"])}" y="{_n(y(b["y1"]))}" '
                   f'width="{_n(b["x1"] - b["x0"])}" height="{_n(b["y1"] - b["y0"])}" '
                   f'fill="{"none" if root else "#f7f7f4"}" stroke="#737373" '
                   f'stroke-width="0.8"{dash}/>')
        out += [text_svg(t) for t in texts_of.get(b["key"], ())]
        out.append("</g>")
    for i, w in enumerate(drawing["wires"]):
        color = _FEEDBACK if w["feedback"] else _WIRE
        marker = f"{prefix}-arrow-feedback" if w["feedback"] else f"{prefix}-arrow"
        points = " ".join(f"{_n(px)},{_n(y(py))}" for px, py in w["points"])
        extra = dict(wire_attributes(i, w)) if wire_attributes else {}
        cls = "wire feedback" if w["feedback"] else "wire"
        extra["class"] = f"{cls} {extra['class']}" if "class" in extra else cls
        source = ".".join(p for p in w["source"] if p)
        out.append(f'<g{attrs({"data-wire": i, "data-source": source, **extra})}>')
        out.append(f'<polyline class="line" points="{points}" fill="none" '
                   f'stroke="{color}" stroke-width="0.8" stroke-linejoin="miter" '
                   f'marker-end="url(#{marker})"/>')
        out.append(f'<polyline class="hit" points="{points}" fill="none" '
                   f'stroke="transparent" stroke-width="7"/>')
        out.append("</g>")
    for b in blocks:
        extra = dict(block_attributes(b)) if block_attributes else {}
        extra["class"] = f"block {extra['class']}" if "class" in extra else "block"
        out.append(f'<g{attrs({"data-key": b["key"], **extra})}>')
        out.append(f'<rect x="{_n(b["x0"])}" y="{_n(y(b["y1"]))}" '
                   f'width="{_n(b["x1"] - b["x0"])}" height="{_n(b["y1"] - b["y0"])}" '
                   f'fill="{_BLOCK_FACE}" stroke="{_BLOCK_EDGE}" stroke-width="1"/>')
        out += [text_svg(t) for t in texts_of.get(b["key"], ())]
        out.append("</g>")
    for t in drawing["texts"]:
        if t["role"] == "wire":
            out.append(text_svg(t))
    out.append("</svg>")
    return "\n".join(out)
