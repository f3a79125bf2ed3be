"""The interactive view of a diagram and its run as one self-contained HTML page.

The page holds everything it shows and needs nothing from outside (no network):

- the diagram drawn as SVG (:func:`beltsync.diagram.drawing.svg.scene_svg`) once per
  *state*: every composite collapsed (``""``), each composite opened in place with
  the composites around it (its path, ``"controller"``), and every composite open
  (``"*"``). A state is laid out by the same layered layout as ``beltsync draw``;
  opening a composite shows the state where it is open;
- per wire, the signal it carries (:mod:`beltsync.view.signals`): name, size, units,
  sample time and whether it was logged;
- the run's logged signals, as little-endian float64 in base64 (every logged row, bit
  for bit the run's), and the time points;
- the side panel (:mod:`beltsync.view.side`);
- uPlot (MIT; ``assets/uPlot.LICENSE``) and the page's own script and style, inlined.

A diagram file that cannot be loaded has a page of its own (:func:`error_page`): the
one-line message and the file's text with the line marked.
"""

from __future__ import annotations

import base64
import json
from html import escape
from importlib import resources

import numpy as np

from beltsync.diagram.drawing.fitting import choose_bands
from beltsync.diagram.drawing.scene import scene
from beltsync.diagram.drawing.svg import scene_svg
from beltsync.diagram.tree import Subsystem
from beltsync.sim.semantics import TROUBLE_REASONS
from beltsync.view.side import shown_file, side_panel
from beltsync.view.signals import composite_paths, node_at, wire_signal

__all__ = ["view_page", "view_data", "error_page", "asset", "states"]

#: The most composites whose one-at-a-time states are drawn; a diagram with more draws
#: the first ones (in file order) and says so in the page.
MAX_STATES = 64


def asset(name: str) -> str:
    """The text of a file of ``beltsync/view/assets``."""
    return resources.files("beltsync.view").joinpath("assets", name).read_text("utf-8")


def states(model: Subsystem) -> list:
    """The drawn states: (key, expanded composite paths). ``""`` none, each composite's
    path (it and the composites it is inside), ``"*"`` all."""
    paths = composite_paths(model)[:MAX_STATES]
    out = [("", frozenset())]
    for path in paths:
        parts = path.split(".")
        out.append((path, frozenset(".".join(parts[:i + 1]) for i in range(len(parts)))))
    if paths:
        out.append(("*", frozenset(composite_paths(model))))
    return out


def _b64(values: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(values, dtype="<f8").tobytes()).decode()


def _sample_text(signal, step: float) -> str:
    """A signal's sample time in words: continuous, or held between hits every Ts
    (from an offset), inherited (-1: its input's) or constant (inf: never sampled
    again), as Simulink names them."""
    words = []
    for period, offset in signal.sample_times:
        if period is None:
            words.append(f"continuous (logged every step, {step:g} s)")
        elif period == -1.0:
            words.append("inherited (held at its input's sample hits)")
        elif np.isinf(period):
            words.append("constant (set at the start, never sampled again)")
        else:
            words.append(f"held, sampled every {period:g} s"
                         + (f" from t = {offset:g} s" if offset else ""))
    return "; ".join(words)


def _signal_entry(signal, step: float) -> dict:
    """What the page knows of a wire's signal (:class:`~beltsync.view.signals.WireSignal`)."""
    return {"key": signal.key, "size": signal.size, "units": signal.units,
            "sample": _sample_text(signal, step), "logged": signal.logged,
            "columns": [list(c) if c else None for c in signal.columns],
            "pieces": [p.text for p in signal.pieces]}


def _wire_attributes(wire: dict, signal: dict) -> dict:
    """The SVG attributes of a wire: its signal, its name (``block.port`` where it
    starts), and how to reach it by keyboard and screen reader."""
    source = ".".join(p for p in wire["source"] if p)
    return {"data-signal": signal["key"], "data-name": source or wire["label"],
            "data-label": wire["label"], "tabindex": "0", "role": "button",
            "aria-label": f"wire {source} ({wire['label']})"
            + ("" if signal["logged"] else ", not logged"),
            "class": None if signal["logged"] else "unlogged"}


def _block_attributes(model: Subsystem, box: dict) -> dict:
    """The SVG attributes of a block or frame (none for the diagram's own frame)."""
    if box["parent"] is None:
        return {}
    node = node_at(model, box["key"])
    attrs = {"data-type": node.type_name, "tabindex": "0",
             "aria-label": f"{'composite' if node.is_composite else 'block'} "
                           f"{box['key']} ({node.type_name})"}
    if node.is_composite:
        attrs.update({"data-composite": "1", "role": "button",
                      "aria-expanded": "true" if box["kind"] == "frame" else "false"})
    return attrs


def _series(raw) -> dict:
    """Each logged signal as rows of float64 in base64, with its number of elements."""
    out = {}
    for label, values in raw.signals.items():
        values = np.asarray(values, dtype=float)
        size = 1 if values.ndim == 1 else values.shape[1]
        out[label] = {"size": size, "data": _b64(values.reshape(values.shape[0], size))}
    return out


def view_data(model: Subsystem, raw, live: bool = False, version: int = 0) -> tuple:
    """The page's data (a JSON-ready dict) and the SVG of each state.

    Parameters
    ----------
    model : beltsync.diagram.tree.Subsystem
        The diagram.
    raw : beltsync.sim.results.Run
        Its run.
    live, version :
        As :func:`view_page`.

    Returns
    -------
    (dict, list of (str, str))
        The data; (state key, SVG text) per state.
    """
    signals, svgs, state_rows = {}, [], []
    for key, expanded in states(model):
        drawing = scene(model, expanded, choose_bands(model, expanded))
        entries = []
        for wire in drawing["wires"]:
            signal = wire_signal(model, wire)
            entries.append(signals.setdefault(signal.key, _signal_entry(signal, raw.step)))
        svgs.append((key, scene_svg(
            drawing, lambda i, wire, entries=entries: _wire_attributes(wire, entries[i]),
            lambda box: _block_attributes(model, box), element_id=f"diagram-{len(svgs)}")))
        state_rows.append({"key": key, "expanded": sorted(expanded)})
    blocks = {}
    _blocks(model, "", blocks)
    log = {label: {"path": path.text, "leaf": f"{path.leaf}.{path.port}",
                   "units": [node_at(model, path.leaf).outputs[path.port].unit]}
           for label, path in model.log.items()}
    data = {"name": model.name, "file": shown_file(model.file), "states": state_rows,
            "signals": signals, "blocks": blocks, "log": log,
            "time": _b64(raw.time), "n_times": int(raw.time.size),
            "series": _series(raw), "stop_reason": raw.stop_reason,
            "message": raw.message, "trouble": raw.stop_reason in TROUBLE_REASONS,
            "live": live, "version": version,
            "truncated": len(composite_paths(model)) > MAX_STATES}
    return data, svgs


def _blocks(model: Subsystem, prefix: str, out: dict) -> None:
    """Per block path: its type, where it is written, its parameters as written."""
    for name, node in model.nodes.items():
        path = prefix + name
        out[path] = {"type": node.type_name, "composite": node.is_composite,
                     "where": f"{shown_file(model.file)}:{node.spec.line or '-'}",
                     "params": {k: str(v) for k, v in node.spec.params.items()}}
        if node.is_composite:
            _blocks(node.model, path + ".", out)


def _json_script(data: dict) -> str:
    # in a <script> element nothing may read as a tag or a comment ("</script>",
    # "<!--"): every "<" is written as JSON's escape \u003c
    return json.dumps(data, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")


def view_page(model: Subsystem, raw, metrics: dict, live: bool = False,
              version: int = 0) -> str:
    """The whole page (see the module docstring).

    Parameters
    ----------
    model : beltsync.diagram.tree.Subsystem
        The diagram.
    raw : beltsync.sim.results.Run
        Its run.
    metrics : dict
        :func:`beltsync.analysis.summary.run_metrics` of the run (JSON-ready).
    live : bool
        Served by ``beltsync serve``: the page asks the server for a newer run.
    version : int
        The served run's number (``live`` only).
    """
    data, svgs = view_data(model, raw, live, version)
    drawings = "\n".join(
        f'<div class="state" data-state="{escape(key)}"{"" if i == 0 else " hidden"}>'
        f"{svg}</div>" for i, (key, svg) in enumerate(svgs))
    return _shell(f"{model.name}: beltsync view", f"""
<header>
 <h1>{escape(model.name)}</h1>
 <nav id="crumbs" aria-label="where you are"></nav>
 <div class="tools">
  <button id="expand-all" type="button" title="open every composite (key a)">Open all</button>
  <button id="collapse-all" type="button" title="close every composite (key c)">Close all</button>
  <button id="print" type="button" title="print (key p)">Print</button>
 </div>
</header>
<div id="banner" role="alert" hidden></div>
<main>
 <section id="diagram-pane" aria-label="diagram">
  <div id="diagram">{drawings}</div>
  <p class="hint">Hover a wire for its signal; click it (or Tab to it and press
  Enter) to plot it; click a composite to open it, its frame's title to close it.
  Keys: Esc closes the innermost open composite, a opens all, c closes all,
  x clears the plot, p prints.</p>
 </section>
 <section id="plot-pane" aria-label="plot">
  <div class="plot-head"><h2>Signals</h2><span id="plot-note">Click a wire to plot
  its signal.</span><button id="clear" type="button">Clear</button></div>
  <div id="plot" tabindex="0" aria-label="plot: drag to zoom, wheel to zoom, Shift+drag
  or arrow keys to pan, double-click or 0 to reset"></div>
  <p class="hint">Drag to zoom, wheel to zoom about the cursor, Shift+drag or the arrow
  keys to pan, double-click (or 0) to show all.</p>
 </section>
 <aside id="side">{side_panel(model, raw, metrics)}
  <section id="block-info" hidden></section>
 </aside>
</main>
<div id="tip" role="tooltip" hidden></div>
<script type="application/json" id="beltsync-data">{_json_script(data)}</script>
<script>{asset("uPlot.iife.min.js")}</script>
<script>{asset("view.js")}</script>""", styles=asset("uPlot.min.css") + asset("view.css"))


def _shell(title: str, body: str, styles: str = "") -> str:
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f'<link rel="icon" href="data:,">'   # no request for /favicon.ico
            f"<title>{escape(title)}</title><style>{styles}</style></head>"
            f'<body class="beltsync-view">{body}\n</body></html>\n')


def error_page(message: str, file: str | None, line: int | None, text: str | None,
               version: int = 0, live: bool = True) -> str:
    """The page shown instead of the view when the diagram cannot be loaded or run:
    the one-line `message`, and the file's `text` (if any) with `line` marked.

    The served page (`live`) asks the server every second whether the file changed
    and shows the view again once it loads."""
    lines = (text or "").splitlines()
    listing = ""
    if lines:
        shown = []
        for number, content in enumerate(lines, start=1):
            mark = ' class="error-line" id="error-line"' if number == line else ""
            shown.append(f'<tr{mark}><th>{number}</th><td>{escape(content) or " "}'
                         f"</td></tr>")
            if number == line:
                shown.append(f'<tr class="error-note"><th></th><td>{escape(message)}'
                             f"</td></tr>")
        listing = f'<table class="source">{"".join(shown)}</table>'
    data = {"live": live, "version": version, "error": message}
    return _shell("beltsync view: error", f"""
<header><h1>{escape(file or "beltsync")}</h1></header>
<div id="banner" class="error" role="alert">{escape(message)}</div>
<main class="error-page">{listing}</main>
<script type="application/json" id="beltsync-data">{_json_script(data)}</script>
<script>{asset("errorpage.js")}</script>""", styles=asset("view.css"))
