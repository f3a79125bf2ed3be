"""Wrapping a long layered layout into bands stacked vertically.

A level whose layers make it too wide for a page is cut between layers into bands;
each band is laid out on its own (:func:`~beltsync.diagram.drawing.layered.place_level`)
and the bands are stacked top to bottom, the first band's left edge and the last
band's right edge on the level's edges (the level's inputs and outputs stay on the
frame). A wire from one band to a later one leaves its band on the right, runs down a
vertical track in the *right margin*, left along a horizontal track of the *corridor*
below its band, down a track of the *left margin* and into its target's band from the
left. A feedback wire from a later band to an earlier one does the mirror image: out of
its band on the left, up the left margin to the corridor above its band, right along
it, up the right margin and into the earlier band from the right. Every such wire has
a track of its own in both margins and in the corridor, and the margins and corridors
hold nothing else, so these wires never pass through a box or a text.

Where to cut: between the layers crossed by the fewest wires, among the cuts that keep
the widest band within 25 % of the narrowest possible widest band (a cut crossed by few
wires that leaves one band much wider than the others would not shorten the drawing).

The tracks are ordered as a conveyor belt: in a corridor a forward wire leaving its band
lower runs higher; a wire running higher in a corridor takes an inner track in the right
margin and an outer track in the left margin. Wires leaving and entering in the same
order then cross nothing. Coordinates: pt, x right, y down from the level's top left.
"""

from __future__ import annotations

from beltsync.diagram.drawing.layered import (Edge, Item, LevelLayout, place_level,
                                              prepare_level)
from beltsync.diagram.drawing.routing import TRACK_PITCH, _simplify

__all__ = ["layout_banded", "choose_cuts", "wires_crossing"]

_MARGIN = 6.0               # from a band's edge to the first margin or corridor track (pt)
_EMPTY_CORRIDOR = 16.0      # between two bands no wire passes between (pt)
#: Between two tracks of a corridor, and above its first (pt): room for a wire label
#: (6.5 pt text, 6.6 pt tall, drawn 1.5 pt above its wire, kept 1 pt from other wires).
CORRIDOR_PITCH = 10.0
_CHANNEL_GUESS = 24.0       # a channel's width when guessing a band's width (pt)
#: The widest band may be this much wider than the narrowest widest band possible when
#: a cut crossed by fewer wires is chosen (25 %: a quarter more width buys one fewer
#: wire in the margins, about 3 track pitches of corridor).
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
    # fewest wires crossing, then the narrowest: g[k][j] = (crossings, widest, cuts)
    g = [[(0, band(0, j), ()) if band(0, j) <= limit else (inf, inf, ())
          for j in range(n_layers)]]
    for k in range(1, n_bands):
        row = []
        for j in range(n_layers):
            best = (inf, inf, ())
            for i in range(k, j + 1):
                c, w, cuts = g[k - 1][i - 1]
                if c == inf or band(i, j) > limit:
                    continue
                best = min(best, (c + crossing[i - 1], max(w, band(i, j)), cuts + (i - 1,)))
            row.append(best)
        g.append(row)
    return list(g[-1][-1][2])


def _parts(items: dict, edges: list, chains: dict, band_of: list, bounds: list) -> tuple:
    """Each band's items, edges and chains, and the wires between bands."""
    bands = [{"items": {}, "edges": [], "chains": {}} for _ in bounds]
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
        mids = [k for k, _, side in st if side == "mid"]
        exit_key, entry_key = f"~{e.ident}>{bs}", f"~{e.ident}<{bt}"
        order = items[e.source].order
        if bs < bt:                     # forward: out on the right, in on the left
            out_layer = bounds[bs][1] + 1
            out_mids = [k for k in mids if items[k].layer <= bounds[bs][1]]
            in_mids = [k for k in mids if items[k].layer >= bounds[bt][0]]
        else:       # feedback: out on the left, up the left margin, in on the left
            out_layer = bounds[bs][0] - 1
            out_mids = [k for k in mids if items[k].layer >= bounds[bs][0]]
            in_mids = []
            for layer in range(bounds[bt][0], items[e.target].layer):
                key = f"~{e.ident}:{layer}>"
                items[key] = Item(key, 0.0, 0.0, kind="dummy", layer=layer, order=order)
                in_mids.append(key)
        pseudo = {exit_key: Item(exit_key, 0.0, 0.0, kind="dummy", layer=out_layer,
                                 order=order),
                  entry_key: Item(entry_key, 0.0, 0.0, kind="dummy",
                                  layer=bounds[bt][0] - 1, order=order)}
        out_st = [st[0]] + [(k, None, "mid") for k in out_mids] + [(exit_key, None, "mid")]
        in_st = [(entry_key, None, "mid")] + [(k, None, "mid") for k in in_mids] + [st[-1]]
        halves = []
        for b, stations in ((bs, out_st), (bt, in_st)):
            part = bands[b]
            half = Edge(e.source, e.source_port, e.target, e.target_port, ident=e.ident,
                        feedback=e.feedback)
            part["edges"].append(half)
            part["chains"][e.ident] = stations
            for key, _, _ in stations:
                part["items"].setdefault(key, pseudo.get(key) or items.get(key))
            halves.append(half)
        between.append({"edge": e, "from": bs, "to": bt, "out": halves[0],
                        "in": halves[1], "corridor": bs if bs < bt else None})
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
    edges_of_bands = [-1, *cuts, n_layers - 1]
    bounds = [(a + 1, b) for a, b in zip(edges_of_bands, edges_of_bands[1:])]
    band_of = [next(i for i, (lo, hi) in enumerate(bounds) if lo <= g <= hi)
               for g in range(n_layers)]
    bands, between = _parts(by_key, edges, chains, band_of, bounds)
    placed = []
    for part in bands:
        local = part["items"]
        first = min(i.layer for i in local.values())
        for item in local.values():
            item.layer -= first
        placed.append(place_level(local, part["edges"], part["chains"]))
        for item in local.values():
            item.layer += first
    return _stack(by_key, edges, placed, between)


def _stack(by_key: dict, edges: list, placed: list, between: list) -> LevelLayout:
    """Stack the placed bands, route the wires between them (module docstring)."""
    n = len(placed)
    forward = [w for w in between if w["from"] < w["to"]]
    back = [w for w in between if w["from"] > w["to"]]
    # corridor tracks, top to bottom: the lower a wire leaves its band, the higher
    per_corridor = {c: [] for c in range(n - 1)}
    for w in forward:
        per_corridor[w["corridor"]].append(w)
    for wires in per_corridor.values():
        wires.sort(key=lambda w: (-w["out"].points[-1][1], w["edge"].ident))
        for t, w in enumerate(wires):
            w["track"] = t
    top, y = [], 0.0
    for b, level in enumerate(placed):
        top.append(y)
        y += level.height
        if b < n - 1:
            k = len(per_corridor[b])
            for w in per_corridor[b]:
                w["y"] = y + CORRIDOR_PITCH * (1 + w["track"])
            y += CORRIDOR_PITCH * k + _MARGIN if k else _EMPTY_CORRIDOR
    height = y
    # the left margin: feedback wires outermost (the longest first), then forward
    # wires, the higher in their corridor the further out; the right margin: forward
    # wires, the higher in their corridor the further in
    for w in between:
        w["y_out"] = w["out"].points[-1][1] + top[w["from"]]
        w["y_in"] = w["in"].points[0][1] + top[w["to"]]
    back.sort(key=lambda w: (w["y_in"] - w["y_out"], w["edge"].ident))
    forward.sort(key=lambda w: (w["y"], w["edge"].ident))
    n_left = len(back) + len(forward)
    left_width = 2 * _MARGIN + (n_left - 1) * TRACK_PITCH if n_left else 0.0
    left = [left_width] * n
    if not any(w["to"] == 0 for w in back):
        left[0] = 0.0                       # nothing passes beside the first band
    inner = max(left[b] + level.width for b, level in enumerate(placed))
    width = inner + (2 * _MARGIN + (len(forward) - 1) * TRACK_PITCH if forward else 0.0)
    for i, w in enumerate(back + forward):
        w["x_left"] = _MARGIN + i * TRACK_PITCH
    for i, w in enumerate(forward):
        w["x_right"] = inner + _MARGIN + i * TRACK_PITCH
    # move every band into place
    for b, level in enumerate(placed):
        for item in level.items.values():
            item.x += left[b]
            item.y += top[b]
        for e in level.edges:
            e.points = [(x + left[b], yy + top[b]) for x, yy in e.points]
    out = by_key.get("<out>")
    if out is not None:                     # the level's outputs on its right edge
        shift = width - out.width - out.x
        out.x += shift
        for e in placed[-1].edges:
            if e.target == "<out>":
                x, yy = e.points[-1]
                e.points[-1] = (x + shift, yy)
    for w in between:
        a, b = w["out"].points, w["in"].points
        (xe, ye), (xn, yn) = a[-1], b[0]
        if w["from"] < w["to"]:
            turn = [(w["x_right"], ye), (w["x_right"], w["y"]), (w["x_left"], w["y"]),
                    (w["x_left"], yn)]
        else:
            turn = [(w["x_left"], ye), (w["x_left"], yn)]
        w["edge"].points = _simplify(a + turn + b)
    layers = [layer for level in placed for layer in level.layers]
    return LevelLayout(by_key, edges, width, height, layers, bands=n)
