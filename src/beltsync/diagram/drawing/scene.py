"""From a model to a drawing as data: boxes, port labels, text boxes and wires.

Every level of the model (the diagram, and each composite drawn expanded) is laid out
on its own by :func:`~beltsync.diagram.drawing.layered.layout_level` (or, wrapped into
bands, :func:`~beltsync.diagram.drawing.banding.layout_banded`); an expanded
composite is then one rigid item of the level above, a frame whose ports sit on its
edges. The diagram itself is the outer frame: its inputs are ports on the frame's left
edge, its outputs on the right edge.

The result, :func:`scene`, is a plain dict in *figure coordinates*: points (1/72 inch)
from the bottom left corner of the figure, the figure being drawn at that size. The
renderer draws exactly this dict, so tests of the dict are tests of the picture.
"""

from __future__ import annotations

import re
from functools import lru_cache

from beltsync.diagram.drawing.banding import layout_banded
from beltsync.diagram.drawing.layered import Edge, Item
from beltsync.figtext import shorten

__all__ = ["scene", "scene_size", "text_size", "FONTS"]

#: Font size (pt), weight and style of each kind of text.
FONTS = {
    "title": (8.0, "bold", "normal"),        # a block's name
    "type": (7.0, "normal", "normal"),       # its type
    "port": (7.0, "normal", "normal"),       # a port's name
    "frame": (8.5, "bold", "normal"),        # a composite's (or the diagram's) name
    "frame_type": (7.0, "normal", "italic"),  # its type (the diagram's description)
    "wire": (6.5, "normal", "normal"),       # a wire's signal name and size
}
COLORS = {"title": "black", "type": "0.35", "port": "#1f3b73", "frame": "0.15",
          "frame_type": "0.35", "wire": "0.30"}

_PAD = 4.0              # inside a box, around its text (pt)
_PORT_PITCH = 12.0      # between two ports of a block (pt)
_FRAME_PORT_PITCH = 15.0
_FRAME_PAD = 10.0       # inside a frame, around its blocks (pt)
_NAME_LIMIT = 40        # characters of a name shown in a box
_MARGIN = 6.0           # around the whole figure (pt)
_MEASURE_DPI = 200      # = beltsync.diagram.draw.PNG_DPI


@lru_cache(maxsize=4096)
def text_size(text: str, role: str) -> tuple:
    """(width, height) in pt of `text` drawn in the font of `role`: the extent
    matplotlib gives the text artist at the resolution of the PNG files (glyph hinting
    makes it depend on that a little: about 1 % of a long line)."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.text import Text
    size, weight, style = FONTS[role]
    fig, renderer = _canvas()
    artist = Text(0, 0, text, fontproperties=FontProperties(size=size, weight=weight,
                                                              style=style),
                  parse_math=False)
    artist.set_figure(fig)
    box = artist.get_window_extent(renderer)
    k = 72.0 / _MEASURE_DPI
    return (box.width * k, box.height * k)


@lru_cache(maxsize=1)
def _canvas():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(dpi=_MEASURE_DPI)
    canvas = FigureCanvasAgg(fig)
    return fig, canvas.get_renderer()


def _fit(text: str, role: str, width: float) -> str:
    """`text` cut (with an ellipsis) to fit in `width` pt."""
    if text_size(text, role)[0] <= width:
        return text
    lo, hi = 0, len(text)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if text_size(text[:mid].rstrip() + "\u2026", role)[0] <= width:
            lo = mid
        else:
            hi = mid - 1
    return text[:lo].rstrip() + "\u2026" if lo else ""


# -- pieces of one level ------------------------------------------------------------------
class _Node:
    """A block or frame of a level, before placement: its item and how to draw it
    relative to the item's top left (y down)."""

    def __init__(self, key, kind, item, texts, children=(), wires=(), ports=()):
        self.key, self.kind, self.item = key, kind, item
        self.texts = list(texts)          # (text, role, x, y_top, w, h)
        self.children = list(children)    # nested _Node with offsets (dx, dy)
        self.wires = list(wires)          # dicts with relative points
        self.ports = list(ports)          # (side, name, x, y)
        self.bands = {}                   # frame key -> bands drawn, where more than 1


def _block(key: str, name: str, type_text: str, inputs: list, outputs: list) -> _Node:
    title = shorten(name, _NAME_LIMIT)
    kind = shorten(type_text, _NAME_LIMIT)
    ins = [shorten(p, _NAME_LIMIT) for p in inputs]
    outs = [shorten(p, _NAME_LIMIT) for p in outputs]
    tw, th = text_size(title, "title")
    kw, kh = text_size(kind, "type")
    in_w = max((text_size(p, "port")[0] for p in ins), default=0.0)
    out_w = max((text_size(p, "port")[0] for p in outs), default=0.0)
    ph = text_size("Ag", "port")[1]
    header = _PAD + th + 1.0 + kh + _PAD
    rows = max(len(ins), len(outs))
    area = rows * _PORT_PITCH
    gap = 8.0 if ins and outs else 0.0
    width = max(tw, kw, in_w + gap + out_w) + 2 * _PAD + 2
    height = header + area + (_PAD if rows else 0.0)
    texts = [(title, "title", (width - tw) / 2, _PAD, tw, th),
             (kind, "type", (width - kw) / 2, _PAD + th + 1.0, kw, kh)]

    def spread(names):
        n = len(names)
        return [(p, header + (k + 0.5) * area / n) for k, p in enumerate(names)]

    item_in, item_out = spread(inputs), spread(outputs)
    for (p, dy), label in zip(item_in, ins):
        w = text_size(label, "port")[0]
        texts.append((label, "port", _PAD, dy - ph / 2, w, ph))
    for (p, dy), label in zip(item_out, outs):
        w = text_size(label, "port")[0]
        texts.append((label, "port", width - _PAD - w, dy - ph / 2, w, ph))
    item = Item(key, width, height, item_in, item_out)
    ports = [("in", p, 0.0, dy) for p, dy in item_in] + \
            [("out", p, width, dy) for p, dy in item_out]
    return _Node(key, "block", item, texts, ports=ports)


def _edge_label(name: str, start: int, stop: int, size: int) -> str:
    n = stop - start
    if start == 0 and stop == size:
        return name if n == 1 else f"{name}[{n}]"
    return f"{name}[{start}]" if n == 1 else f"{name}[{start}:{stop}]"


def _frame(model, key: str, title: str, type_text: str, expand,
           bands: dict) -> _Node:
    """The frame of `model` (the diagram, or a composite drawn expanded), its blocks
    laid out inside, in ``bands.get(key, 1)`` bands; the node's ``bands`` records
    the bands made (frame key -> number, where more than one), its own and inside."""
    prefix = f"{key}." if key else ""
    nodes = {}
    for name, node in model.nodes.items():
        path = prefix + name
        if node.is_composite and _expanded(expand, path):
            nodes[name] = _frame(node.model, path, name, node.type_name, expand, bands)
        else:
            nodes[name] = _block(path, name, node.type_name + (
                " (composite)" if node.is_composite else ""),
                list(node.inputs), list(node.outputs))
    ph = text_size("Ag", "port")[1]
    for name, n in nodes.items():
        n.item.key = name                  # the level's edges name blocks locally
    items = [n.item for n in nodes.values()]
    side_texts = {"in": [], "out": []}
    for side, names in (("in", list(model.inputs)), ("out", list(model.outputs))):
        if not names:
            continue
        labels = [shorten(p, _NAME_LIMIT) for p in names]
        width = max(text_size(p, "port")[0] for p in labels) + 8.0
        ports = [(p, (k + 1) * _FRAME_PORT_PITCH - 3.0) for k, p in enumerate(names)]
        item = Item(f"<{side}>", width, len(names) * _FRAME_PORT_PITCH,
                    kind=side, in_x=width if side == "out" else 0.0, out_x=0.0,
                    inputs=ports if side == "out" else [],
                    outputs=ports if side == "in" else [])
        for (p, dy), label in zip(ports, labels):
            w = text_size(label, "port")[0]
            x = 3.0 if side == "in" else width - 3.0 - w
            side_texts[side].append((label, x, dy - 1.0 - ph, w, ph))
        items.insert(0 if side == "in" else len(items), item)
    edges, meta = [], []
    for name, exposed in model.inputs.items():
        for node, port, start, stop in exposed.targets:
            edges.append(Edge("<in>", name, node, port))
            size = exposed.port.size
            meta.append(((key, name), (prefix + node, port),
                         _edge_label(name, 0, size, size), (0, size)))
    for c in model.connections:
        edges.append(Edge(c.source, c.source_port, c.target, c.target_port))
        meta.append(((prefix + c.source, c.source_port), (prefix + c.target, c.target_port),
                     _edge_label(c.source_port, c.source_start, c.source_stop,
                                 c.source_size), (c.source_start, c.source_stop)))
    for name, exposed in model.outputs.items():
        edges.append(Edge(exposed.node, exposed.node_port, "<out>", name))
        size = model.nodes[exposed.node].outputs[exposed.node_port].size
        meta.append(((prefix + exposed.node, exposed.node_port), (key, name),
                     _edge_label(exposed.node_port, exposed.start, exposed.stop, size),
                     (exposed.start, exposed.stop)))
    level = layout_banded(items, edges, bands.get(key, 1))
    # the frame: a header, then the level; ports of the level's <in>/<out> on the edges
    title_text = shorten(title, _NAME_LIMIT)
    type_line = shorten(type_text, 200)
    tw, th = text_size(title_text, "frame")
    kh = text_size("Ag", "frame_type")[1]
    has_in, has_out = bool(model.inputs), bool(model.outputs)
    left = 0.0 if has_in else _FRAME_PAD
    right = 0.0 if has_out else _FRAME_PAD
    header = _PAD + th + 1.0 + kh + _PAD
    width = max(left + level.width + right, tw + 2 * _PAD, 60.0)
    if width > left + level.width + right:          # centre the level
        extra = width - (left + level.width + right)
        left += extra / 2
    height = header + level.height + _FRAME_PAD
    type_line = _fit(type_line, "frame_type", width - 2 * _PAD)
    kw = text_size(type_line, "frame_type")[0] if type_line else 0.0
    texts = [(title_text, "frame", _PAD, _PAD, tw, th)]
    if type_line:
        texts.append((type_line, "frame_type", _PAD, _PAD + th + 1.0, kw, kh))
    children = []
    for name, node in nodes.items():
        children.append((node, left + node.item.x, header + node.item.y))
    ports = []
    for side in ("in", "out"):
        item = level.items.get(f"<{side}>")
        if item is None:
            continue
        ox, oy = left + item.x, header + item.y
        for label, x, y, w, h in side_texts[side]:
            texts.append((label, "port", ox + x, oy + y, w, h))
        for p, dy in (item.outputs if side == "in" else item.inputs):
            ports.append((side, p, 0.0 if side == "in" else width, oy + dy))
    wires = []
    for e, (src, dst, label, elements) in zip(level.edges, meta):
        pts = [(left + x, header + y) for x, y in e.points]
        if e.source == "<in>":
            pts[0] = (0.0, pts[0][1])
        if e.target == "<out>":
            pts[-1] = (width, pts[-1][1])
        wires.append({"source": src, "target": dst, "label": label,
                      "elements": list(elements), "feedback": e.feedback,
                      "points": pts, "level": key})
    in_ports = [(p, y) for side, p, x, y in ports if side == "in"]
    out_ports = [(p, y) for side, p, x, y in ports if side == "out"]
    item = Item(key, width, height, in_ports, out_ports)
    node = _Node(key, "frame", item, texts, children, wires, ports)
    node.bands = {key: level.bands} if level.bands > 1 else {}
    for child, _, _ in children:
        node.bands.update(child.bands)
    return node


def _expanded(expand, path: str) -> bool:
    """Whether the composite at `path` is drawn expanded: `expand` is True (all),
    False (none) or a collection of composite paths (those; a composite inside one
    that is not expanded is not drawn at all)."""
    if isinstance(expand, bool):
        return expand
    return path in expand


# -- composing into absolute coordinates ----------------------------------------------------
def _collect(node: _Node, dx: float, dy: float, parent, out: dict) -> None:
    it = node.item
    out["boxes"].append({"key": node.key, "kind": node.kind, "parent": parent,
                         "x0": dx, "y0": dy, "x1": dx + it.width, "y1": dy + it.height})
    for side, name, x, y in node.ports:
        out["ports"].append({"box": node.key, "side": side, "name": name,
                             "x": dx + x, "y": dy + y})
    for text, role, x, y, w, h in node.texts:
        out["texts"].append({"text": text, "role": role, "owner": node.key,
                             "x0": dx + x, "y0": dy + y, "x1": dx + x + w,
                             "y1": dy + y + h})
    for wire in node.wires:
        w = dict(wire)
        w["points"] = [(dx + x, dy + y) for x, y in wire["points"]]
        out["wires"].append(w)
    for child, cx, cy in node.children:
        _collect(child, dx + cx, dy + cy, node.key, out)


def _hits_rect(p, q, r, margin=0.0) -> bool:
    """Whether the axis-parallel segment p-q meets rectangle r (x0, y0, x1, y1)."""
    x0, y0, x1, y1 = r[0] - margin, r[1] - margin, r[2] + margin, r[3] + margin
    return (max(p[0], q[0]) > x0 and min(p[0], q[0]) < x1 and
            max(p[1], q[1]) > y0 and min(p[1], q[1]) < y1)


def _overlap(a, b, margin=0.0) -> bool:
    return (a[0] < b[2] + margin and b[0] < a[2] + margin and
            a[1] < b[3] + margin and b[1] < a[3] + margin)


def _ancestors(boxes: dict, key) -> set:
    out = set()
    while key is not None and key in boxes:
        out.add(key)
        key = boxes[key]["parent"]
    return out


def _place_labels(out: dict) -> None:
    """Put each wire's label (``theta[2]``) above one of its horizontal runs, where it
    meets no text, no other block and no wire; where it fits nowhere, its size alone
    (``[2]``: the name is at the source port); else it is left out."""
    boxes = {b["key"]: b for b in out["boxes"]}
    rects = [(t["x0"], t["y0"], t["x1"], t["y1"]) for t in out["texts"]]
    segments = [(i, p, q) for i, w in enumerate(out["wires"])
                for p, q in zip(w["points"], w["points"][1:])]

    def spot(i, wire, text, others):
        w, h = text_size(text, "wire")
        runs = [(p, q) for p, q in zip(wire["points"], wire["points"][1:])
                if abs(p[1] - q[1]) < 1e-6 and abs(p[0] - q[0]) >= w + 6.0]
        runs.sort(key=lambda r: -abs(r[0][0] - r[1][0]))
        for p, q in runs:
            lo, hi = min(p[0], q[0]), max(p[0], q[0])
            for x in ((lo + hi - w) / 2, lo + 3.0, hi - 3.0 - w):
                r = (x, p[1] - 1.5 - h, x + w, p[1] - 1.5)
                if any(_overlap(r, t, 1.0) for t in rects):
                    continue
                if any(_overlap(r, b, 1.0) for b in others):
                    continue
                if any(_hits_rect(a, b, r, 1.0) for j, a, b in segments
                       if not (j == i and (a, b) == (p, q))):
                    continue
                return r
        return None

    labelled = set()          # a fan-out is labelled once
    for i, wire in enumerate(out["wires"]):
        wire["label_shown"] = None
        text = wire["label"]
        # a wire from or to a frame's port is named by the port's label already
        if not text or tuple(wire["source"]) in labelled or \
                wire["source"][0] == wire["level"] or wire["target"][0] == wire["level"]:
            continue
        allowed = _ancestors(boxes, wire["level"])
        others = [(b["x0"], b["y0"], b["x1"], b["y1"]) for k, b in boxes.items()
                  if k not in allowed]
        candidates = [text] + ([text[text.index("["):]] if "[" in text else [])
        for shown in candidates:
            r = spot(i, wire, shown, others)
            if r is not None:
                wire["label_shown"] = shown
                labelled.add(tuple(wire["source"]))
                rects.append(r)
                out["texts"].append({"text": shown, "role": "wire", "owner": f"wire{i}",
                                     "x0": r[0], "y0": r[1], "x1": r[2], "y1": r[3]})
                break


def _root(model, expand, bands: dict | None) -> _Node:
    # the description's first sentence ("Eqs. 2-3" does not end one)
    first = re.split(r"(?<=[\w)\]])\.\s+(?=[A-Z])", " ".join(
        model.spec.description[:2000].split()))[0].strip()
    return _frame(model, "", model.name, first, expand, bands or {})


def scene_size(model, expand=False, bands: dict | None = None) -> tuple:
    """(width, height) in pt of :func:`scene` ``(model, expand, bands)``, and the
    bands made (frame key -> number, where more than one), without placing labels."""
    root = _root(model, expand, bands)
    return root.item.width + 2 * _MARGIN, root.item.height + 2 * _MARGIN, root.bands


def scene(model, expand=False, bands: dict | None = None) -> dict:
    """The drawing of `model` as data (see the module docstring), each frame in
    ``bands[key]`` bands (one where not given; see
    :mod:`beltsync.diagram.drawing.banding`).

    Returns
    -------
    dict
        ``width``, ``height`` (pt); ``boxes`` (key, kind ``"block"`` or ``"frame"``,
        parent frame, x0 y0 x1 y1); ``ports`` (box, side, name, x, y); ``texts``
        (text, role, owner, x0 y0 x1 y1); ``wires`` (source and target as
        [box, port], label, ``elements`` [start, stop) of the source port it
        carries, feedback, level frame, points). The diagram's own frame has key
        ``""``. `expand`: True (every composite drawn expanded), False (none), or
        the paths of the composites to draw expanded (``{"controller"}``). ``bands``: frame key -> bands drawn, where more than one.
    """
    root = _root(model, expand, bands)
    out = {"boxes": [], "ports": [], "texts": [], "wires": []}
    _collect(root, _MARGIN, _MARGIN, None, out)
    _place_labels(out)
    width = root.item.width + 2 * _MARGIN
    height = root.item.height + 2 * _MARGIN

    def flip(y):
        return height - y
    for b in out["boxes"]:
        b["y0"], b["y1"] = flip(b["y1"]), flip(b["y0"])
    for p in out["ports"]:
        p["y"] = flip(p["y"])
    for t in out["texts"]:
        t["y0"], t["y1"] = flip(t["y1"]), flip(t["y0"])
    for w in out["wires"]:
        w["points"] = [(x, flip(y)) for x, y in w["points"]]
        w["source"] = list(w["source"])
        w["target"] = list(w["target"])
    shown = expand if isinstance(expand, bool) else sorted(expand)
    return {"unit": "pt", "width": width, "height": height, "expand": shown,
            "fonts": {k: v[0] for k, v in FONTS.items()}, "bands": root.bands, **out}
