"""Orthogonal wires between the columns of a layered layout.

Between two columns lies a *channel*. Each wire's part in a channel runs horizontally
from the left column at its port's (or dummy's) height, vertically on a track of the
channel, and horizontally on into the right column; a feedback wire's turns are parts
with both ends on one side. Every part that bends gets a track; parts whose vertical
runs overlap get different tracks, ordered so that wires cross as little as they can
(of two wires both going down, the one starting lower turns first), a fan-out shares
one track, and a run from the left never ends right of another wire's run from the
right at the same height (the two would look like one wire). Coordinates: pt, y down.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["route", "TRACK_PITCH", "EPS"]

#: Distance between two vertical tracks of a channel (pt).
TRACK_PITCH = 5.0
_CHANNEL_MARGIN = 6.0       # from a column's edge to the first/last track (pt)
#: Coordinates closer than this (pt) are the same (shared by the layout modules).
EPS = 1e-6


@dataclass
class _Segment:
    """The part of a wire inside one channel (between column c and c + 1)."""

    edge: int
    kind: str          # "through", "uleft" (both ends on the left), "uright"
    y_left: list       # heights of its horizontal runs from the left edge
    y_right: list      # heights of its horizontal runs from the right edge
    net: tuple
    track: int = -1

    @property
    def span(self) -> tuple:
        ys = self.y_left + self.y_right
        return (min(ys), max(ys))

    @property
    def straight(self) -> bool:
        return (self.kind == "through" and abs(self.y_left[0] - self.y_right[0]) < EPS)


def _tracks(segments: list) -> int:
    """Give each bending segment of one channel a track; returns the number used."""
    bending = [s for s in segments if not s.straight]
    # a fan-out (same net, same left height) shares one track
    groups: dict = {}
    for s in bending:
        groups.setdefault(s.net, []).append(s)

    def sort_key(group):
        s = group[0]
        lo = min(g.span[0] for g in group)
        hi = max(g.span[1] for g in group)
        if s.kind == "uleft":
            return (0, hi - lo, lo)
        if s.kind == "uright":
            return (3, -(hi - lo), lo)
        down = s.y_right[0] > s.y_left[0]      # y grows downwards
        return (1, s.y_left[0]) if not down else (2, -s.y_left[0])

    keys = {id(g): sort_key(g) for g in groups.values()}
    spans = {id(g): (min(s.span[0] for s in g), max(s.span[1] for s in g))
             for g in groups.values()}
    lefts = {id(g): [y for s in g for y in s.y_left] for g in groups.values()}
    rights = {id(g): [y for s in g for y in s.y_right] for g in groups.values()}
    # a run from the left at height y must end left of another group's run from the
    # right at (about) the same height, else the two would look like one wire
    before = {id(g): set() for g in groups.values()}
    for g in groups.values():
        for o in groups.values():
            if o is not g and any(abs(a - b) < 4.0 for a in lefts[id(o)]
                                  for b in rights[id(g)]):
                before[id(g)].add(id(o))
    pending = dict((id(g), g) for g in groups.values())
    used: list = []          # per track: list of spans
    track_of = {}
    while pending:
        free = [g for i, g in pending.items() if not (before[i] & set(pending))]
        g = min(free or pending.values(), key=lambda g: keys[id(g)])
        del pending[id(g)]
        lo, hi = spans[id(g)]
        t = max((track_of[o] + 1 for o in before[id(g)] if o in track_of), default=0)
        while True:
            if t >= len(used):
                used.append([])
            if all(hi < a - 2.0 or lo > b + 2.0 for a, b in used[t]):
                break
            t += 1
        used[t].append((lo, hi))
        track_of[id(g)] = t
        for s in g:
            s.track = t
    return len(used)


def route(layers: list, items: dict, edges: list, chains: dict) -> float:
    """Place the columns (as wide as their widest item, with a channel after each as
    wide as its tracks need) and set every edge's polyline (`points`).

    Parameters
    ----------
    layers : list of list of str
        Item keys of each layer, top to bottom.
    items : dict
        Key -> :class:`~beltsync.diagram.drawing.layered.Item`, heights placed; their
        x is set here.
    edges : list of Edge
        Laid-out edges; each gets its `points` (pt, y down).
    chains : dict
        Edge ident -> its stations ``(item key, port, side)``, source to target.

    Returns
    -------
    float
        The level's width (pt).
    """
    n = len(layers)
    col_width = [max((items[k].width for k in layer), default=0.0) for layer in layers]
    segments: dict = {c: [] for c in range(-1, n)}
    seg_of: dict = {e.ident: [] for e in edges}          # in the order of the chain
    for e in edges:
        st = chains[e.ident]
        for (a, pa, sa), (b, pb, sb) in zip(st, st[1:]):
            ia, ib = items[a], items[b]
            ya = ia.port(pa, "out" if sa != "in" else "in")[1] if pa else ia.y
            yb = ib.port(pb, "in" if sb != "out" else "out")[1] if pb else ib.y
            if ia.layer < ib.layer:
                seg = _Segment(e.ident, "through", [ya], [yb],
                               (e.source, e.source_port, ya) if sa == "out" else (e.ident, a))
                segments[ia.layer].append(seg)
                seg_of[e.ident].append((ia.layer, seg))
            elif ia.layer > ib.layer:            # feedback, running left
                seg = _Segment(e.ident, "through", [yb], [ya], (e.ident, a))
                segments[ib.layer].append(seg)
                seg_of[e.ident].append((ib.layer, seg))
            elif sa == "out":                    # leaving its source: turn on the right
                seg = _Segment(e.ident, "uleft", [ya, yb], [], (e.ident, a))
                segments[ia.layer].append(seg)
                seg_of[e.ident].append((ia.layer, seg))
            else:                                # entering its target from the left
                seg = _Segment(e.ident, "uright", [], [ya, yb], (e.ident, a))
                segments[ia.layer - 1].append(seg)
                seg_of[e.ident].append((ia.layer - 1, seg))
    n_tracks = {c: _tracks(segs) for c, segs in segments.items()}
    chan_width = {c: (2 * _CHANNEL_MARGIN + (n_tracks[c] - 1) * TRACK_PITCH
                      if n_tracks[c] else (2 * _CHANNEL_MARGIN if segments[c] and c not in
                                           (-1, n - 1) else 0.0))
                  for c in segments}
    for c in range(0, n - 1):
        chan_width[c] = max(chan_width[c], 2 * _CHANNEL_MARGIN)
    x = chan_width[-1]
    col_x = []
    for c in range(n):
        col_x.append(x)
        x += col_width[c] + chan_width[c]
    width = x
    for c, layer in enumerate(layers):
        for k in layer:
            item = items[k]
            if item.kind == "in":
                item.x = col_x[c]
            elif item.kind == "out":
                item.x = col_x[c] + col_width[c] - item.width
            else:
                item.x = col_x[c] + (col_width[c] - item.width) / 2
    for k, item in items.items():
        if item.kind == "dummy":
            item.x = col_x[item.layer]

    def track_x(c, t):
        return col_x[c] + col_width[c] + _CHANNEL_MARGIN + t * TRACK_PITCH if c >= 0 \
            else _CHANNEL_MARGIN + t * TRACK_PITCH

    for e in edges:
        st = chains[e.ident]
        pts = []
        own = list(seg_of.get(e.ident, []))
        for (a, pa, sa), (b, pb, sb) in zip(st, st[1:]):
            ia, ib = items[a], items[b]
            pa_xy = ia.port(pa, "out" if sa != "in" else "in") if pa else None
            pb_xy = ib.port(pb, "in" if sb != "out" else "out") if pb else None
            c, seg = own.pop(0)
            if not pts:                     # a port, or (a band's entry) a dummy
                pts.append(pa_xy if pa_xy is not None else (ia.x, ia.y))
            ya, yb = (pa_xy[1] if pa_xy else ia.y), (pb_xy[1] if pb_xy else ib.y)
            if seg.kind == "through" and ia.layer < ib.layer:
                left_x, right_x = col_x[c] + col_width[c] if c >= 0 else 0.0, col_x[c + 1]
                if pa_xy is None:                     # leaving a dummy: cross its column
                    pts.append((left_x, ya))
                if seg.straight:
                    pts.append((right_x, yb))
                else:
                    tx = track_x(c, seg.track)
                    pts += [(tx, ya), (tx, yb), (right_x, yb)]
                if pb_xy is not None:
                    pts.append(pb_xy)
            elif seg.kind == "through":                # feedback, right to left
                right_x, left_x = col_x[c + 1], col_x[c] + col_width[c]
                if seg.straight:
                    pts += [(right_x, ya), (left_x, yb)]
                else:
                    tx = track_x(c, seg.track)
                    pts += [(right_x, ya), (tx, ya), (tx, yb), (left_x, yb)]
            elif seg.kind == "uleft":
                tx = track_x(c, seg.track)
                pts += [(tx, ya), (tx, yb), (col_x[c] + col_width[c], yb)]
            else:                                      # uright, into the target
                tx = track_x(c, seg.track)
                pts += [(col_x[c + 1], ya), (tx, ya), (tx, yb), pb_xy]
        e.points = _simplify(pts)
    return width


def _simplify(points: list) -> list:
    """Drop repeated points and the middle one of three collinear points."""
    out = []
    for p in points:
        if out and abs(out[-1][0] - p[0]) < EPS and abs(out[-1][1] - p[1]) < EPS:
            continue
        out.append(p)
    changed = True
    while changed and len(out) > 2:
        changed = False
        for i in range(1, len(out) - 1):
            (x0, y0), (x1, y1), (x2, y2) = out[i - 1], out[i], out[i + 1]
            if ((abs(x0 - x1) < EPS and abs(x1 - x2) < EPS and (y1 - y0) * (y2 - y1) >= 0)
                    or (abs(y0 - y1) < EPS and abs(y1 - y2) < EPS
                        and (x1 - x0) * (x2 - x1) >= 0)):
                del out[i]
                changed = True
                break
    return out
