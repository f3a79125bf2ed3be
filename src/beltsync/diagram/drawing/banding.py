"""Wrapping a long layered layout into bands stacked vertically.

A level whose layers make it too wide for a page is cut between layers into bands;
each band is laid out on its own (:func:`~beltsync.diagram.drawing.layered.arrange_level`
and :func:`~beltsync.diagram.drawing.routing.route`) and the bands are stacked top to
bottom, the level's inputs on its left edge and its outputs on its right edge.

Between two bands lies a *corridor*. A wire from one band to the next leaves its source
on the right, drops on a vertical track of the channel right of the source's column
into the corridor, runs along a corridor track of its own and rises on a track of the
channel left of its target's column into the target from the left. A wire to a band
further down runs along the corridor below its own band to the *left margin*, down a
track of the margin and into its target's band from the left. A feedback wire from a
later band to an earlier one leaves its band on the left, runs up the left margin and
enters the earlier band from the left (its loop closes in the margin, outside every
other wire). Channels, corridors and margins hold no boxes and no text, so these
wires never pass through either. Corridor tracks are :data:`CORRIDOR_PITCH` apart, so
that a wire's label fits on its corridor run.

Where to cut: between the layers crossed by the fewest wires, among the cuts that keep
the widest band within 25 % of the narrowest possible widest band (a cut crossed by few
wires that leaves one band much wider than the others would not shorten the drawing);
never so that the level's inputs or its outputs make a band alone.

Corridor tracks are ordered by where their runs lie, the run further left higher: of
two runs that overlap in part, neither then crosses the other's drop or rise.
Coordinates: pt, x right, y down from the level's top left.
"""

from __future__ import annotations

from beltsync.diagram.drawing.layered import (Edge, Item, LevelLayout, arrange_level,
                                              place_level, prepare_level)
from beltsync.diagram.drawing.routing import EPS, TRACK_PITCH, route

__all__ = ["layout_banded", "choose_cuts", "wires_crossing"]

_MARGIN = 6.0               # from a band's edge to the first margin or corridor track (pt)
_EMPTY_CORRIDOR = 16.0      # between two bands no wire passes between (pt)
#: Between two tracks of a corridor, and above its first (pt): room for a wire label
#: (6.5 pt text, 6.6 pt tall, drawn 1.5 pt above its wire, kept 1 pt from other wires).
CORRIDOR_PITCH = 10.0
_CHANNEL_GUESS = 24.0       # a channel's width when guessing a band's width (pt)
_NO_CUT = 10 ** 6           # counted as wires crossing a gap that must not be cut
#: The widest band may be this much wider than the narrowest widest band possible when
#: a cut crossed by fewer wires is chosen (25 %: each wire crossing costs a corridor
#: track and two channel tracks, worth some width but not a band much wider than the
#: others, which would not shorten the drawing).
BALANCE = 1.25


def wires_crossing(items: dict, chains: dict) -> list:
    """Number of wires crossing each gap between layers (gap g: between g and g+1)."""
    n_layers = max(i.layer for i in items.values()) + 1
    count = [0] * max(n_layers - 1, 0)
    for stations in chains.values():
        layers = [items[k].layer for k, _, _ in stations]
        for g in range(min(layers), max(layers)):
            count[g] += 1
    return count


def choose_cuts(items: dict, chains: dict, n_bands: int) -> list:
    """The gaps to cut at (ascending) to make `n_bands` bands: the fewest wires
    crossing, among the cuts whose widest band is within :data:`BALANCE` of the
    narrowest widest band (see the module docstring). Two dynamic programmes over the
    layers (the linear partition problem), O(bands x layers^2)."""
    n_layers = max(i.layer for i in items.values()) + 1
    n_bands = min(n_bands, n_layers)
    if n_bands <= 1:
        return []
    width = [0.0] * n_layers
    for item in items.values():
        width[item.layer] = max(width[item.layer], item.width)
    crossing = wires_crossing(items, chains)
    # the level's inputs alone (first layer) or outputs alone (last) make no band
    kinds = [{i.kind for i in items.values() if i.layer == g} - {"dummy"}
             for g in range(n_layers)]
    if kinds[0] == {"in"}:
        crossing[0] += _NO_CUT
    if kinds[-1] == {"out"}:
        crossing[-1] += _NO_CUT
    prefix = [0.0]
    for w in width:
        prefix.append(prefix[-1] + w + _CHANNEL_GUESS)

    def band(i, j):                 # guessed width of a band of layers i..j
        return prefix[j + 1] - prefix[i]

    inf = float("inf")
    # narrowest widest band: f[k][j], layers 0..j in k + 1 bands
    f = [[band(0, j) for j in range(n_layers)]]
    for k in range(1, n_bands):
        f.append([min((max(f[k - 1][i - 1], band(i, j)) for i in range(k, j + 1)),
                      default=inf) for j in range(n_layers)])
    limit = BALANCE * f[-1][-1] + 1e-9
    # fewest wires crossing, then the narrowest widest band, then the most even bands
    # (least sum of squared widths): g[k][j] = (crossings, widest, squares, cuts)
    g = [[(0, band(0, j), band(0, j) ** 2, ()) if band(0, j) <= limit
          else (inf, inf, inf, ()) for j in range(n_layers)]]
    for k in range(1, n_bands):
        row = []
        for j in range(n_layers):
            best = (inf, inf, inf, ())
            for i in range(k, j + 1):
                c, w, sq, cuts = g[k - 1][i - 1]
                if c == inf or band(i, j) > limit:
                    continue
                best = min(best, (c + crossing[i - 1], max(w, band(i, j)),
                                  sq + band(i, j) ** 2, cuts + (i - 1,)))
            row.append(best)
        g.append(row)
    return list(g[-1][-1][3])


def _dummy(items: dict, key: str, layer: int, order: int) -> str:
    items[key] = Item(key, 0.0, 0.0, kind="dummy", layer=layer, order=order)
    return key


def _parts(items: dict, edges: list, chains: dict, band_of: list, bounds: list) -> tuple:
    """Each band's items, edges, chains and floating dummies (placed in a corridor,
    see :func:`_stack`), and the wires between bands."""
    bands = [{"items": {}, "edges": [], "chains": {}, "floating": set()} for _ in bounds]
    for key, item in items.items():
        if item.kind != "dummy":
            bands[band_of[item.layer]]["items"][key] = item
    between = []
    for e in edges:
        st = chains[e.ident]
        bs, bt = band_of[items[e.source].layer], band_of[items[e.target].layer]
        if bs == bt:
            part = bands[bs]
            part["edges"].append(e)
            part["chains"][e.ident] = st
            for key, _, _ in st[1:-1]:
                part["items"][key] = items[key]
            continue
        order, s_layer, t_layer = items[e.source].order, items[e.source].layer, \
            items[e.target].layer
        wire = {"edge": e, "from": bs, "to": bt}
        if bs < bt:                     # forward: drop into the corridor below bs
            drop = _dummy(items, f"~{e.ident}v", s_layer + 1, order)
            out_st = [st[0], (drop, None, "mid")]
            bands[bs]["floating"].add(drop)
            wire.update(corridor=bs, drop=drop)
            if bt == bs + 1:            # ... and rise from it into the target
                rise = _dummy(items, f"~{e.ident}^", t_layer - 1, order)
                in_st = [(rise, None, "mid"), st[-1]]
                bands[bt]["floating"].add(rise)
                wire["rise"] = rise
            else:                       # ... or down the left margin
                first = bounds[bt][0]
                in_st = [(_dummy(items, f"~{e.ident}<", first - 1, order), None, "mid")]
                in_st += [(_dummy(items, f"~{e.ident}:{g}<", g, order), None, "mid")
                          for g in range(first, t_layer)] + [st[-1]]
        else:                           # feedback: out on the left, up the left margin
            first_s, first_t = bounds[bs][0], bounds[bt][0]
            out_st = [st[0]] + [(k, None, "mid") for k, _, side in st
                                if side == "mid" and items[k].layer >= first_s]
            out_st.append((_dummy(items, f"~{e.ident}>", first_s - 1, order), None, "mid"))
            in_st = [(_dummy(items, f"~{e.ident}<", first_t - 1, order), None, "mid")]
            in_st += [(_dummy(items, f"~{e.ident}:{g}<", g, order), None, "mid")
                      for g in range(first_t, t_layer)] + [st[-1]]
        halves = []
        for b, stations in ((bs, out_st), (bt, in_st)):
            part = bands[b]
            half = Edge(e.source, e.source_port, e.target, e.target_port, ident=e.ident,
                        feedback=e.feedback)
            part["edges"].append(half)
            part["chains"][e.ident] = stations
            for key, _, _ in stations:
                part["items"][key] = items[key]
            halves.append(half)
        wire["out"], wire["in"] = halves
        between.append(wire)
    return bands, between


def layout_banded(items: list, edges: list, n_bands: int) -> LevelLayout:
    """Lay out `items` and route `edges` like
    :func:`~beltsync.diagram.drawing.layered.layout_level`, in `n_bands` bands (fewer
    when the level has fewer layers; one band is exactly ``layout_level``). The
    result's ``bands`` says how many were made."""
    by_key, chains = prepare_level(items, edges)
    if not by_key:
        return LevelLayout({}, edges, 0.0, 0.0, [])
    cuts = choose_cuts(by_key, chains, n_bands)
    if not cuts:
        return place_level(by_key, edges, chains)
    n_layers = max(i.layer for i in by_key.values()) + 1
    ends = [-1, *cuts, n_layers - 1]
    bounds = [(a + 1, b) for a, b in zip(ends, ends[1:])]
    band_of = [next(i for i, (lo, hi) in enumerate(bounds) if lo <= g <= hi)
               for g in range(n_layers)]
    bands, between = _parts(by_key, edges, chains, band_of, bounds)
    for part in bands:
        local = part["items"]
        first = min(i.layer for i in local.values())
        for item in local.values():
            item.layer -= first             # each band's layers from 0
        part["layers"], part["height"] = arrange_level(local, part["chains"],
                                                       part["floating"])
    return _stack(by_key, edges, bands, between)


def _route(bands: list, between: list, top: list) -> None:
    """Route every band, its floating dummies at their corridor tracks."""
    for w in between:
        for role in ("drop", "rise"):
            if role in w:
                band = w["from"] if role == "drop" else w["to"]
                bands[band]["items"][w[role]].y = w["y"] - top[band]
    for part in bands:
        part["width"] = route(part["layers"], part["items"], part["edges"], part["chains"])


def _stack(by_key: dict, edges: list, bands: list, between: list) -> LevelLayout:
    """Stack the arranged bands, route them and the wires between them."""
    n = len(bands)
    forward = [w for w in between if w["from"] < w["to"]]
    back = [w for w in between if w["from"] > w["to"]]
    through = {c: [w for w in forward if w["corridor"] == c] for c in range(n - 1)}
    top, y = [], 0.0
    for b, part in enumerate(bands):
        top.append(y)
        y += part["height"]
        if b < n - 1:
            k = len(through[b])
            y += CORRIDOR_PITCH * k + _MARGIN if k else _EMPTY_CORRIDOR
    height = y
    margin = [w for w in forward if "rise" not in w]
    n_left = len(back) + len(margin)
    left_width = 2 * _MARGIN + (n_left - 1) * TRACK_PITCH if n_left else 0.0
    left = [left_width] * n

    def place_tracks(rank, apart=False):
        for c, wires in through.items():
            wires.sort(key=rank)
            if apart:
                wires[:] = _apart(wires, left)
            for t, w in enumerate(wires):
                w["y"] = top[c] + bands[c]["height"] + CORRIDOR_PITCH * (1 + t)

    def run(w):                             # the corridor run's ends (level x)
        xe = w["out"].points[-2][0] + left[w["from"]]
        xn = w["in"].points[1][0] + left[w["to"]] if "rise" in w else 0.0
        return min(xe, xn) + max(xe, xn)

    place_tracks(lambda w: w["edge"].ident)
    _route(bands, between, top)
    place_tracks(lambda w: (run(w), w["edge"].ident))
    _route(bands, between, top)
    place_tracks(lambda w: (run(w), w["edge"].ident), apart=True)
    _route(bands, between, top)
    # the left margin: feedback wires outermost (the longest first), then the wires
    # bound for a band further down, the higher in their corridor the further out
    for w in between:
        w["y_out"] = w["out"].points[-1][1] + top[w["from"]]
        w["y_in"] = w["in"].points[0][1] + top[w["to"]]
    back.sort(key=lambda w: (w["y_in"] - w["y_out"], w["edge"].ident))
    margin.sort(key=lambda w: (w["y"], w["edge"].ident))
    for i, w in enumerate(back + margin):
        w["x_left"] = _MARGIN + i * TRACK_PITCH
    width = max(left[b] + part["width"] for b, part in enumerate(bands))
    for b, part in enumerate(bands):
        for item in part["items"].values():
            item.x += left[b]
            item.y += top[b]
        for e in part["edges"]:
            e.points = [(x + left[b], yy + top[b]) for x, yy in e.points]
    out = by_key.get("<out>")
    if out is not None:                     # the level's outputs on its right edge
        shift = width - out.width - out.x
        out.x += shift
        for e in bands[-1]["edges"]:
            if e.target == "<out>":
                x, yy = e.points[-1]
                e.points[-1] = (x + shift, yy)
    for w in between:
        a, b = w["out"].points, w["in"].points
        if "rise" in w:
            turn = []
        elif w["from"] < w["to"]:
            turn = [(w["x_left"], w["y"]), (w["x_left"], b[0][1])]
        else:
            turn = [(w["x_left"], a[-1][1]), (w["x_left"], b[0][1])]
        w["edge"].points = _straighten(a + turn + b)
    layers = [layer for part in bands for layer in part["layers"]]
    return LevelLayout(by_key, edges, width, height, layers, bands=n)


def _apart(wires: list, left: list) -> list:
    """`wires` (of one corridor, in the order wanted, top first) reordered as little
    as needed so that a wire dropping into the corridor where another rises out of it
    (the same x, from two bands routed apart) runs above it: the drop then ends before
    the rise begins."""
    def drop_x(w):
        return w["out"].points[-2][0] + left[w["from"]]

    def rise_x(w):
        return w["in"].points[1][0] + left[w["to"]] if "rise" in w else None

    above = {id(w): {id(o) for o in wires if o is not w and rise_x(w) is not None
                     and abs(drop_x(o) - rise_x(w)) < 1.0} for w in wires}
    done, out, pending = set(), [], list(wires)
    while pending:
        ready = [w for w in pending if above[id(w)] <= done] or pending
        w = ready[0]
        pending.remove(w)
        done.add(id(w))
        out.append(w)
    return out


def _straighten(points: list) -> list:
    """Drop repeated points and the middle one of three on a line (in either direction:
    a run that doubles back on itself is cut short)."""
    out = []
    for p in points:
        if out and abs(out[-1][0] - p[0]) < EPS and abs(out[-1][1] - p[1]) < EPS:
            continue
        out.append(p)
        while len(out) >= 3:
            (x0, y0), (x1, y1), (x2, y2) = out[-3:]
            if (abs(x0 - x1) < EPS and abs(x1 - x2) < EPS) or \
                    (abs(y0 - y1) < EPS and abs(y1 - y2) < EPS):
                del out[-2]
            else:
                break
    return out
