"""A layered (Sugiyama) layout of one level of a block diagram, with orthogonal wires.

The steps (Sugiyama, Tagawa and Toda 1981; the usual textbook refinements):

1. **Feedback**: a depth-first search from the sources, in file order, marks the wires
   that close a loop; they are laid out as if reversed, so the rest is acyclic.
2. **Layers** by signal flow: longest path from the sources; a source (a block fed by
   nothing) then moves right to just before the first block it feeds. The level's own
   inputs are alone in the first layer, its outputs alone in the last.
3. **Dummies**: a wire spanning several layers passes a dummy point in each layer it
   crosses; a feedback wire gets one in every layer from its target's to its source's,
   so it leaves its source to the right, runs back left between the blocks and enters
   its target from the left (tight loops, no long bands under the drawing).
4. **Crossing reduction**: barycentre sweeps, down and up, with each neighbour placed at
   its *port* (not its centre), keeping the order with the fewest crossings.
5. **Coordinates**: columns as wide as their widest block; in each column the blocks
   keep their order and spacing and are moved as close as they can get to the ports
   they are wired to (least squares under the order constraints: pool-adjacent-
   violators), so that most wires run straight.
6. **Orthogonal routing** (:mod:`beltsync.diagram.drawing.routing`): between two
   columns every wire that changes height gets a vertical track of its own; horizontal
   runs happen only at port heights and dummy heights, which lie between the blocks,
   so no wire passes through a block.

Coordinates here are points, x to the right and y *down* from the level's top left.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from beltsync.diagram.drawing.routing import EPS, TRACK_PITCH, route

__all__ = ["Item", "Edge", "LevelLayout", "layout_level", "prepare_level", "arrange_level",
           "place_level"]

_BOX_GAP = 16.0             # vertical gap between two blocks of a column (pt)
_DUMMY_GAP = 11.0           # vertical gap next to a wire passing a column (pt)


@dataclass
class Item:
    """A thing placed in a layer: a block, a composite's frame, the level's inputs or
    outputs (``kind`` ``"in"``/``"out"``), or a dummy point of a wire.

    Ports are ``(name, dy)`` with `dy` the distance (pt) below the item's top; an
    input port sits at x offset `in_x` from the item's left, an output at `out_x`."""

    key: str
    width: float
    height: float
    inputs: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    kind: str = "box"
    in_x: float = 0.0
    out_x: float | None = None
    order: int = 0                  # file order, for stable decisions
    layer: int = 0
    x: float = 0.0
    y: float = 0.0                  # top

    def port(self, name: str, side: str) -> tuple:
        """(x, y) of port `name` on `side` (``"in"`` or ``"out"``)."""
        if self.kind == "dummy":
            return (self.x, self.y)
        ports = self.inputs if side == "in" else self.outputs
        for port, dy in ports:
            if port == name:
                dx = self.in_x if side == "in" else (
                    self.width if self.out_x is None else self.out_x)
                return (self.x + dx, self.y + dy)
        raise KeyError(f"{self.key} has no {side}put port {name!r}")

    def port_fraction(self, name: str | None, side: str) -> float:
        """Where port `name` lies down the item, 0 (top) to 1 (bottom)."""
        if self.kind == "dummy" or name is None or self.height <= 0:
            return 0.5
        ports = self.inputs if side == "in" else self.outputs
        for port, dy in ports:
            if port == name:
                return dy / self.height
        return 0.5


@dataclass
class Edge:
    """A wire from `source`'s output `source_port` to `target`'s input `target_port`."""

    source: str
    source_port: str
    target: str
    target_port: str
    ident: int = 0
    feedback: bool = False
    points: list = field(default_factory=list)      # the routed polyline


@dataclass
class LevelLayout:
    """The result: items placed, edges routed, the level's size (pt), and the number
    of bands it is drawn in (:mod:`beltsync.diagram.drawing.banding`)."""

    items: dict
    edges: list
    width: float
    height: float
    layers: list
    bands: int = 1


# -- 1. feedback ------------------------------------------------------------------------
def _mark_feedback(items: dict, edges: list) -> None:
    """Mark as feedback a small set of wires whose removal leaves no loop: the greedy
    order of Eades, Lin and Smyth (1993), wires counted with their multiplicity, ties
    broken by file order; a wire that runs against that order is feedback."""
    weight: dict = {}
    for e in edges:
        if e.source != e.target:
            weight[(e.source, e.target)] = weight.get((e.source, e.target), 0) + 1
    alive = set(items)
    left, right = [], []

    def degree(k, inward):
        return sum(w for (s, t), w in weight.items()
                   if (t if inward else s) == k and (s if inward else t) in alive
                   and s != t)

    def by_order(keys):
        return sorted(keys, key=lambda k: (items[k].kind != "in", items[k].kind == "out",
                                           items[k].order))
    while alive:
        changed = True
        while changed:
            changed = False
            for k in by_order(alive):
                if items[k].kind != "in" and degree(k, False) == 0:
                    right.insert(0, k)
                    alive.discard(k)
                    changed = True
            for k in by_order(alive):
                if degree(k, True) == 0:
                    left.append(k)
                    alive.discard(k)
                    changed = True
        if alive:
            k = max(by_order(alive), key=lambda k: (items[k].kind == "in",
                                                    degree(k, False) - degree(k, True)))
            left.append(k)
            alive.discard(k)
    rank = {k: i for i, k in enumerate(left + right)}
    for e in edges:
        e.feedback = rank[e.source] >= rank[e.target]


# -- 2. layers --------------------------------------------------------------------------
def _assign_layers(items: dict, edges: list) -> None:
    dag = {(e.target, e.source) if e.feedback else (e.source, e.target)
           for e in edges if e.source != e.target}
    preds = {k: set() for k in items}
    succs = {k: set() for k in items}
    for s, t in dag:
        preds[t].add(s)
        succs[s].add(t)
    outs = [k for k, i in items.items() if i.kind == "out"]
    base = 0      # sources share the first layer with the level's inputs (below them)
    # topological order (Kahn), ties by file order
    indeg = {k: len(preds[k]) for k in items}
    ready = sorted((k for k in items if indeg[k] == 0), key=lambda k: items[k].order)
    topo = []
    while ready:
        k = ready.pop(0)
        topo.append(k)
        for t in sorted(succs[k], key=lambda k: items[k].order):
            indeg[t] -= 1
            if indeg[t] == 0:
                ready.append(t)
    layer = {}
    for k in topo:
        if items[k].kind == "in":
            layer[k] = 0
        else:
            layer[k] = max([layer[p] + 1 for p in preds[k]] + [base])
    # sources move right, next to what they feed
    for k in reversed(topo):
        if not preds[k] and succs[k] and items[k].kind not in ("in", "out"):
            layer[k] = max(base, min(layer[t] for t in succs[k]) - 1)
    # the level's outputs: right of what feeds them, and in the last layer (blocks
    # that feed nothing may share it)
    feeding = [layer[p] + 1 for k in outs for p in preds[k]]
    others = [layer[k] for k in items if items[k].kind != "out"]
    last = max(feeding + others + [0])
    for k in outs:
        layer[k] = last
    for k, item in items.items():
        item.layer = layer[k]


# -- 3. dummies ---------------------------------------------------------------------------
def _chains(items: dict, edges: list) -> dict:
    """Each edge's chain of (item key, port, side) stations, left to right for forward
    wires; dummies are added to `items`."""
    chains = {}
    for e in edges:
        s, t = items[e.source], items[e.target]
        if e.feedback:
            span = range(s.layer, t.layer - 1, -1)          # s.layer down to t.layer
        else:
            span = range(s.layer + 1, t.layer)
        stations = [(e.source, e.source_port, "out")]
        for layer in span:
            key = f"~{e.ident}:{layer}"
            items[key] = Item(key, 0.0, 0.0, kind="dummy", layer=layer, order=s.order)
            stations.append((key, None, "mid"))
        stations.append((e.target, e.target_port, "in"))
        chains[e.ident] = stations
    return chains


def _links(items: dict, chains: dict) -> list:
    """(a, port_a, side_a, b, port_b, side_b) of consecutive stations."""
    out = []
    for stations in chains.values():
        for (a, pa, sa), (b, pb, sb) in zip(stations, stations[1:]):
            out.append((a, pa, sa, b, pb, sb))
    return out


# -- 4. crossing reduction ----------------------------------------------------------------
def _positions(layers: list, items: dict) -> dict:
    return {k: i for layer in layers for i, k in enumerate(layer)}


def _point(items, pos, key, port, side) -> float:
    return pos[key] + items[key].port_fraction(port, side if side != "mid" else "in")


def _crossings(layers, items, links) -> int:
    pos = _positions(layers, items)
    by_gap: dict = {}
    for a, pa, sa, b, pb, sb in links:
        la, lb = items[a].layer, items[b].layer
        if la == lb:
            continue
        if la > lb:
            a, pa, sa, b, pb, sb = b, pb, sb, a, pa, sa
        by_gap.setdefault(min(la, lb), []).append(
            (_point(items, pos, a, pa, sa), _point(items, pos, b, pb, sb)))
    total = 0
    for segs in by_gap.values():
        for i in range(len(segs)):
            for j in range(i + 1, len(segs)):
                if (segs[i][0] - segs[j][0]) * (segs[i][1] - segs[j][1]) < 0:
                    total += 1
    return total


def _order(items: dict, links: list) -> list:
    n_layers = max(i.layer for i in items.values()) + 1
    layers = [[] for _ in range(n_layers)]
    for k in sorted(items, key=lambda k: (items[k].order, k)):
        layers[items[k].layer].append(k)
    neighbours = {k: [] for k in items}
    for a, pa, sa, b, pb, sb in links:
        neighbours[a].append((b, pb, sb, pa, sa))
        neighbours[b].append((a, pa, sa, pb, sb))
    best, best_count = [list(layer) for layer in layers], _crossings(layers, items, links)
    for sweep in range(12):
        down = sweep % 2 == 0
        indices = range(1, n_layers) if down else range(n_layers - 2, -1, -1)
        for li in indices:
            ref = li - 1 if down else li + 1
            pos = _positions(layers, items)
            def bary(k):
                vals = [_point(items, pos, n, pn, sn) - items[k].port_fraction(
                        po, so if so != "mid" else "in")
                        for n, pn, sn, po, so in neighbours[k]
                        if items[n].layer in (ref, li) and n != k]
                return sum(vals) / len(vals) if vals else pos[k]
            values = {k: bary(k) for k in layers[li]}
            layers[li].sort(key=lambda k: (values[k], pos[k]))
        count = _crossings(layers, items, links)
        if count < best_count:
            best, best_count = [list(layer) for layer in layers], count
    return best


# -- 5. coordinates -----------------------------------------------------------------------
def _gap(a: Item, b: Item) -> float:
    if a.kind == "dummy" and b.kind == "dummy":
        return TRACK_PITCH + 3.0
    if a.kind == "dummy" or b.kind == "dummy":
        return _DUMMY_GAP
    return _BOX_GAP


def _isotonic(targets: list, weights: list) -> list:
    """Non-decreasing least-squares fit (pool adjacent violators)."""
    blocks = []         # [value, weight, count]
    for t, w in zip(targets, weights):
        blocks.append([t, w, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            v2, w2, c2 = blocks.pop()
            v1, w1, c1 = blocks.pop()
            blocks.append([(v1 * w1 + v2 * w2) / (w1 + w2), w1 + w2, c1 + c2])
    out = []
    for v, _, c in blocks:
        out.extend([v] * c)
    return out


def _place_layer(layer: list, items: dict, desired: dict) -> None:
    """Tops of the items of `layer`, in order and spaced, as close to `desired` as the
    constraints allow."""
    offsets, acc = [], 0.0
    for i, k in enumerate(layer):
        if i:
            prev = items[layer[i - 1]]
            acc += prev.height + _gap(prev, items[k])
        offsets.append(acc)
    targets = [desired.get(k, items[k].y) - off for k, off in zip(layer, offsets)]
    weights = [1.0 if k in desired else 1e-3 for k in layer]
    fitted = _isotonic(targets, weights)
    for k, base, off in zip(layer, fitted, offsets):
        items[k].y = base + off


def _coordinates(layers, items, links) -> None:
    for layer in layers:
        _place_layer(layer, items, {})
    neighbours = {k: [] for k in items}
    for a, pa, sa, b, pb, sb in links:
        neighbours[a].append((b, pb, sb, pa, sa))
        neighbours[b].append((a, pa, sa, pb, sb))

    def dy(key, port, side):
        item = items[key]
        if item.kind == "dummy" or port is None:
            return 0.0
        return item.port(port, side)[1] - item.y

    for sweep in range(16):
        direction = (-1, 1, 0)[sweep % 3] if sweep < 15 else 0
        order = range(len(layers)) if direction != 1 else range(len(layers) - 1, -1, -1)
        for li in order:
            desired = {}
            for k in layers[li]:
                wanted = []
                for n, pn, sn, po, so in neighbours[k]:
                    ln = items[n].layer
                    if n == k or (direction and ln != li + direction and ln != li):
                        continue
                    wanted.append(items[n].y + dy(n, pn, sn) - dy(k, po, so))
                if wanted:
                    wanted.sort()
                    m = len(wanted)
                    desired[k] = (wanted[(m - 1) // 2] + wanted[m // 2]) / 2
            _place_layer(layers[li], items, desired)
    top = min(i.y for i in items.values())
    for item in items.values():
        item.y -= top


def _straighten(layers: list, items: dict, chains: dict) -> None:
    """Put the dummies of each wire at one height where the blocks around them allow,
    so that a long wire runs straight (the height that moves them least)."""
    where = {k: (li, i) for li, layer in enumerate(layers) for i, k in enumerate(layer)}

    def fits(key, y):
        li, i = where[key]
        layer, item = layers[li], items[key]
        if i > 0:
            above = items[layer[i - 1]]
            if above.y + above.height + _gap(above, item) > y + EPS:
                return False
        if i + 1 < len(layer):
            below = items[layer[i + 1]]
            if y + _gap(item, below) > below.y + EPS:
                return False
        return True

    for stations in chains.values():
        dummies = [k for k, _, side in stations if side == "mid"]
        if len(dummies) < 2:
            continue
        candidates = sorted({items[k].y for k in dummies})
        best = None
        for y in candidates:
            if all(fits(k, y) for k in dummies):
                cost = sum(abs(items[k].y - y) for k in dummies)
                if best is None or cost < best[0]:
                    best = (cost, y)
        if best is not None:
            for k in dummies:
                items[k].y = best[1]


def _unjog(layers: list, items: dict, links: list) -> None:
    """Move single items up or down, within the room their column leaves them, where
    that makes more of their wires run straight (no small jogs between two blocks)."""
    where = {k: (li, i) for li, layer in enumerate(layers) for i, k in enumerate(layer)}
    mine = {k: [] for k in items}
    for a, pa, sa, b, pb, sb in links:
        if items[a].layer != items[b].layer:
            mine[a].append((pa, sa, b, pb, sb))
            mine[b].append((pb, sb, a, pa, sa))

    def height(key, port, side):
        item = items[key]
        if item.kind == "dummy" or port is None:
            return item.y
        return item.port(port, "in" if side == "in" else "out")[1]

    def straight(key):
        return sum(abs(height(key, po, so) - height(n, pn, sn)) < EPS
                   for po, so, n, pn, sn in mine[key])

    def room(key):
        li, i = where[key]
        layer, item = layers[li], items[key]
        lo, hi = -float("inf"), float("inf")
        if i > 0:
            above = items[layer[i - 1]]
            lo = above.y + above.height + _gap(above, item)
        if i + 1 < len(layer):
            below = items[layer[i + 1]]
            hi = below.y - _gap(item, below) - item.height
        return lo, hi

    for _ in range(2):
        for layer in layers:
            for key in layer:
                item = items[key]
                if item.kind == "dummy" or not mine[key]:
                    continue
                lo, hi = room(key)
                best, best_count, y0 = item.y, straight(key), item.y
                for po, so, n, pn, sn in mine[key]:
                    y = y0 + height(n, pn, sn) - height(key, po, so)
                    if lo - EPS <= y <= hi + EPS:
                        item.y = y
                        count = straight(key)
                        if count > best_count:
                            best, best_count = y, count
                        item.y = y0
                item.y = best


def _close_gaps(items: dict) -> None:
    """Remove empty horizontal bands (no item of any layer in them) taller than a
    block gap: isolated parts of a diagram then sit close together."""
    spans = sorted((i.y, i.y + i.height) for i in items.values())
    shifts, reach = [], None
    for top, bottom in spans:
        if reach is not None and top - reach > 2 * _BOX_GAP:
            shifts.append((top, top - reach - _BOX_GAP))
        reach = bottom if reach is None else max(reach, bottom)
    for item in items.values():
        item.y -= sum(amount for at, amount in shifts if item.y >= at - EPS)


def prepare_level(items: list, edges: list) -> tuple:
    """Steps 1-3 of the layout: number the items (file order) and edges, mark the
    feedback wires, assign layers and add the dummies. Returns ``(items by key,
    chains)``; `chains` maps an edge's ident to its stations ``(key, port, side)``."""
    by_key = {}
    for i, item in enumerate(items):
        item.order = i
        by_key[item.key] = item
    for i, e in enumerate(edges):
        e.ident = i
    if not by_key:
        return by_key, {}
    _mark_feedback(by_key, edges)
    _assign_layers(by_key, edges)
    return by_key, _chains(by_key, edges)


def arrange_level(by_key: dict, chains: dict, floating=frozenset()) -> tuple:
    """Steps 4-5 of the layout on items whose layers are numbered from 0: order the
    layers and place the items (y). Items named in `floating` (dummies whose height
    the caller sets before routing) take no part. Returns ``(layers, height)``: the
    keys of each layer (floating ones left out) and the height of the placed items."""
    fixed = {k: v for k, v in by_key.items() if k not in floating}
    if floating:
        chains = {i: [s for s in st if s[0] not in floating] for i, st in chains.items()}
    links = _links(fixed, chains)
    layers = _order(fixed, links)
    _coordinates(layers, fixed, links)
    _straighten(layers, fixed, chains)
    _unjog(layers, fixed, links)
    top = min(i.y for i in fixed.values())
    for item in fixed.values():
        item.y -= top
    _close_gaps(fixed)
    n_layers = max(i.layer for i in by_key.values()) + 1
    layers += [[] for _ in range(n_layers - len(layers))]
    return layers, max(i.y + i.height for i in fixed.values())


def place_level(by_key: dict, edges: list, chains: dict) -> LevelLayout:
    """Steps 4-6 of the layout on items whose layers are numbered from 0: order the
    layers, place the items, route `edges` along their `chains`. Coordinates in pt,
    y down, from the top left of the level."""
    layers, height = arrange_level(by_key, chains)
    width = route(layers, by_key, edges, chains)
    return LevelLayout(by_key, edges, width, height, layers)


def layout_level(items: list, edges: list) -> LevelLayout:
    """Lay out `items` and route `edges` (both changed in place; see the module
    docstring). Returns the placed level; coordinates in pt, y down."""
    by_key, chains = prepare_level(items, edges)
    if not by_key:
        return LevelLayout({}, edges, 0.0, 0.0, [])
    return place_level(by_key, edges, chains)
