"""Drawing a model as a block diagram, with matplotlib only.

Blocks are boxes with their input ports on the left and outputs on the right; wires are
orthogonal arrows. Layout: each block gets a column from the longest forward path that
reaches it (wires that close a loop are *feedback* and are left out of that count), the
blocks of a column are ordered to keep wires short, and feedback wires are routed back
in lanes below the blocks. Collapsed, composites are single boxes; expanded
(``expand=True``), every primitive is drawn and each composite is a dashed frame
around its blocks.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # drawing never needs a screen
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyBboxPatch, Rectangle  # noqa: E402

from beltsync.diagram.flatten import flatten  # noqa: E402
from beltsync.diagram.resolve import Model  # noqa: E402

__all__ = ["Box", "Wire", "layout", "draw_model", "draw_boxes"]

_BOX_WIDTH = 2.4
_COLUMN_GAP = 1.8
_ROW_GAP = 0.9
_PORT_PITCH = 0.38
_LANE = 0.32


@dataclass
class Box:
    """A block to draw: `key` unique, `title` and `subtitle` shown inside."""

    key: str
    title: str
    subtitle: str
    inputs: list
    outputs: list
    group: tuple = ()
    x: float = 0.0
    y: float = 0.0
    column: int = 0
    column_right: float = 0.0   # right edge of the box's column (wires turn beyond it)

    @property
    def height(self) -> float:
        return max(1.0, _PORT_PITCH * (max(len(self.inputs), len(self.outputs)) + 1))

    @property
    def width(self) -> float:
        """Wide enough that the port names on both sides leave the middle to the
        title (about 0.075 units per character of the 6-point port labels, 0.1 per
        character of the 8.5-point title)."""
        side = 0.075 * (max(map(len, self.inputs), default=0)
                        + max(map(len, self.outputs), default=0))
        middle = 0.1 * max(len(self.title), len(self.subtitle) * 0.75)
        return max(_BOX_WIDTH, side + middle + 0.4)

    def port_y(self, port: str, side: str) -> float:
        ports = self.inputs if side == "in" else self.outputs
        n = len(ports)
        i = ports.index(port)
        return self.y + self.height / 2 - self.height * (i + 1) / (n + 1)


@dataclass
class Wire:
    """A wire from `source`'s output `source_port` to `target`'s `target_port`."""

    source: str
    source_port: str
    target: str
    target_port: str
    label: str = ""
    feedback: bool = field(default=False)


def layout(boxes: list, wires: list) -> None:
    """Give every box a column and a position; mark feedback wires (in place)."""
    by_key = {b.key: b for b in boxes}
    succ = {b.key: [] for b in boxes}
    for w in wires:
        succ[w.source].append(w.target)
    # Feedback edges: back edges of a depth-first search started at the sources
    # (boxes without wired inputs) in file order.
    has_input = {w.target for w in wires}
    roots = [b.key for b in boxes if b.key not in has_input] + [b.key for b in boxes]
    state, back = {}, set()
    for root in roots:
        if root in state:
            continue
        stack = [(root, iter(succ[root]))]
        state[root] = "open"
        while stack:
            node, children = stack[-1]
            for child in children:
                if state.get(child) == "open":
                    back.add((node, child))
                elif child not in state:
                    state[child] = "open"
                    stack.append((child, iter(succ[child])))
                    break
            else:
                state[node] = "done"
                stack.pop()
    for w in wires:
        w.feedback = (w.source, w.target) in back or w.source == w.target
    forward = [(w.source, w.target) for w in wires if not w.feedback]
    column = {b.key: 0 for b in boxes}
    for _ in range(len(boxes)):
        changed = False
        for s, t in forward:
            if column[t] < column[s] + 1:
                column[t] = column[s] + 1
                changed = True
        if not changed:
            break
    columns: dict = {}
    for b in boxes:
        b.column = column[b.key]
        columns.setdefault(b.column, []).append(b)
    # order each column by the mean row of the boxes feeding it (two sweeps); keep
    # boxes of one composite together
    rank = {b.key: i for i, b in enumerate(boxes)}
    for _ in range(2):
        for c in sorted(columns):
            def key(b):
                feeders = [rank[s] for s, t in forward if t == b.key]
                return (b.group, sum(feeders) / len(feeders) if feeders else rank[b.key])
            columns[c].sort(key=key)
            for i, b in enumerate(columns[c]):
                rank[b.key] = i + 0.001 * c
    widths = {c: max(b.width for b in items) for c, items in columns.items()}
    starts, x = {}, 0.0
    for c in sorted(columns):
        starts[c] = x
        x += widths[c] + _COLUMN_GAP
    # Boxes of one composite share a horizontal band (their frame then holds nothing
    # else); bands of nested composites are next to each other.
    first = {}
    for b in boxes:
        first.setdefault(b.group[:1], len(first))
    bands: dict = {}
    for b in boxes:
        bands.setdefault(b.group, []).append(b)
    top = 0.0
    for group in sorted(bands, key=lambda g: (first[g[:1]], g)):
        bottom = top
        for c in sorted(columns):
            y = top
            for b in (b for b in columns[c] if b.group == group):
                b.x = starts[c] + (widths[c] - b.width) / 2
                b.column_right = starts[c] + widths[c]
                b.y = y - b.height / 2
                y -= b.height + _ROW_GAP
            bottom = min(bottom, y)
        top = bottom - (0.6 if any(group for group in bands) else 0.0)
    del by_key


def draw_boxes(boxes: list, wires: list, title: str, groups: dict | None = None):
    """Draw laid-out boxes and wires; returns the matplotlib figure."""
    by_key = {b.key: b for b in boxes}
    xs = [b.x for b in boxes] + [b.x + b.width for b in boxes]
    tops = [b.y + b.height / 2 for b in boxes]
    bottoms = [b.y - b.height / 2 for b in boxes]
    n_feedback = sum(w.feedback for w in wires)
    low = min(bottoms) - 0.6 - _LANE * (n_feedback + 1)
    width = max(xs) - min(xs) + 3.0
    height = max(tops) - low + 1.4
    fig, ax = plt.subplots(figsize=(min(4 + 1.6 * width, 40), min(2 + 1.1 * height, 40)))
    ax.set_xlim(min(xs) - 1.5, max(xs) + 1.5)
    ax.set_ylim(low - 0.3, max(tops) + 1.0)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title, fontsize=12)
    for name, keys in (groups or {}).items():
        members = [by_key[k] for k in keys if k in by_key]
        if not members:
            continue
        depth = name.count(".")
        pad = 0.35 - 0.08 * min(depth, 3)
        x0 = min(b.x for b in members) - pad
        x1 = max(b.x + b.width for b in members) + pad
        y0 = min(b.y - b.height / 2 for b in members) - pad
        y1 = max(b.y + b.height / 2 for b in members) + pad + 0.25
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls="--",
                               lw=0.9, ec="0.45"))
        ax.text(x0 + 0.05, y1 - 0.05, name, fontsize=7, va="top", ha="left", color="0.3",
                style="italic")
    for b in boxes:
        ax.add_patch(FancyBboxPatch((b.x, b.y - b.height / 2), b.width, b.height,
                                    boxstyle="round,pad=0.02", fc="#eef3fb", ec="#1f3b73",
                                    lw=1.2))
        ax.text(b.x + b.width / 2, b.y + 0.12, b.title, ha="center", va="bottom",
                fontsize=8.5, weight="bold")
        ax.text(b.x + b.width / 2, b.y - 0.02, b.subtitle, ha="center", va="top",
                fontsize=6.5, color="0.3")
        for port in b.inputs:
            ax.text(b.x + 0.06, b.port_y(port, "in"), port, fontsize=6, va="center",
                    ha="left", color="#1f3b73")
        for port in b.outputs:
            ax.text(b.x + b.width - 0.06, b.port_y(port, "out"), port, fontsize=6,
                    va="center", ha="right", color="#1f3b73")
    lane = 0
    gap_use: dict = {}
    for w in wires:
        s, t = by_key[w.source], by_key[w.target]
        x0, y0 = s.x + s.width, s.port_y(w.source_port, "out")
        x1, y1 = t.x, t.port_y(w.target_port, "in")
        if w.feedback:
            lane += 1
            y_lane = min(bottoms) - 0.4 - _LANE * lane
            out_x = x0 + 0.25 + 0.08 * (lane % 5)
            in_x = x1 - 0.25 - 0.08 * (lane % 5)
            path = [(x0, y0), (out_x, y0), (out_x, y_lane), (in_x, y_lane), (in_x, y1),
                    (x1, y1)]
            color = "#b0413e"
        else:
            slot = gap_use.get(s.column, 0)
            gap_use[s.column] = slot + 1
            x_mid = s.column_right + 0.3 + (slot % 6) * (_COLUMN_GAP - 0.6) / 6
            path = [(x0, y0), (x_mid, y0), (x_mid, y1), (x1, y1)]
            color = "#333333"
        xs_, ys_ = zip(*path)
        ax.plot(xs_[:-1] + (xs_[-1] - 0.12,), ys_, color=color, lw=0.9)
        ax.annotate("", xy=path[-1], xytext=(path[-1][0] - 0.13, path[-1][1]),
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=0.9,
                                    mutation_scale=8, shrinkA=0, shrinkB=0))
        if w.label:
            ax.text(x0 + 0.08, y0 + 0.05, w.label, fontsize=5.5, color="0.35",
                    va="bottom")
    return fig


def _collapsed(model: Model):
    boxes, wires = [], []
    for name, node in model.nodes.items():
        boxes.append(Box(name, name, node.type_name + (" (composite)" if node.is_composite
                                                         else ""),
                         list(node.inputs), list(node.outputs)))
    for name, exposed in model.inputs.items():
        boxes.insert(0, Box(f"in:{name}", name, "input", [], ["out"]))
        for node, port, _, _ in exposed.targets:
            wires.append(Wire(f"in:{name}", "out", node, port))
    for name, exposed in model.outputs.items():
        boxes.append(Box(f"out:{name}", name, "output", ["in"], []))
        wires.append(Wire(exposed.node, exposed.node_port, f"out:{name}", "in"))
    seen = set()
    for c in model.connections:
        key = (c.source, c.source_port, c.target, c.target_port)
        if key not in seen:
            seen.add(key)
            wires.append(Wire(*key))
    return boxes, wires, {}


def _expanded(model: Model):
    flat = flatten(model)
    boxes, wires, groups = [], [], {}
    for leaf in flat.leaves:
        parts = leaf.path.split(".")
        group = tuple(parts[:-1])
        boxes.append(Box(leaf.path, parts[-1], leaf.block.type.type_name,
                         [s.name for s in leaf.block.inputs],
                         [s.name for s in leaf.block.outputs], group=group))
        for depth in range(1, len(parts)):
            groups.setdefault(".".join(parts[:depth]), []).append(leaf.path)
    for name in flat.inputs:
        boxes.insert(0, Box(f"in:{name}", name, "input", [], ["out"]))
    seen = set()
    for i, leaf in enumerate(flat.leaves):
        ports = [s.name for s in leaf.block.inputs for _ in range(s.size)]
        for k, source in enumerate(flat.sources[i]):
            if source[0] == "out":
                src = flat.leaves[source[1]]
                src_ports = [s.name for s in src.block.outputs for _ in range(s.size)]
                key = (src.path, src_ports[source[2]], leaf.path, ports[k])
            else:
                key = (f"in:{source[1]}", "out", leaf.path, ports[k])
            if key not in seen:
                seen.add(key)
                wires.append(Wire(*key))
    return boxes, wires, groups


def draw_model(model: Model, path: str | Path | None = None, expand: bool = False):
    """Draw `model`; write it to `path` (.png, .pdf or .svg) if given.

    The file is written to a temporary name and moved into place when complete.

    Returns
    -------
    matplotlib.figure.Figure
    """
    boxes, wires, groups = _expanded(model) if expand else _collapsed(model)
    layout(boxes, wires)
    first_sentence = model.spec.description.strip().split(". ")[0].split("\n")[0]
    if len(first_sentence) > 90:
        first_sentence = first_sentence[:87].rsplit(" ", 1)[0] + "..."
    title = model.name + (f": {first_sentence}" if first_sentence else "")
    fig = draw_boxes(boxes, wires, title, groups)
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, tmp = tempfile.mkstemp(suffix=path.suffix, dir=path.parent)
        os.close(handle)
        try:
            fig.savefig(tmp, dpi=200, bbox_inches="tight")
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
        plt.close(fig)
    return fig
