"""What a notebook shows: a Model as its drawn diagram (SVG), a Result as its summary
with a plot (HTML), and Model.view() as the interactive page in a frame."""

from __future__ import annotations

import html
import re
import xml.etree.ElementTree as ET

from beltsync.view.notebook import PLOTTED_SIGNALS

SVG = "{http://www.w3.org/2000/svg}"


def test_a_model_shows_its_diagram(loop_model):
    root = ET.fromstring(loop_model._repr_svg_())
    blocks = {g.get("data-key") for g in root.iter(f"{SVG}g")
              if (g.get("class") or "").startswith("block")}
    assert blocks == set(loop_model.resolved.nodes)          # collapsed: the top level


def test_a_result_shows_its_summary_and_a_plot(loop_result):
    text = loop_result._repr_html_()
    assert html.escape(loop_result.message) in text
    assert "<svg" in text and "<script" not in text           # static: any viewer
    # one panel (matplotlib's <g id="axes_N">) per logged signal, up to the cap
    assert len(loop_result.labels) <= PLOTTED_SIGNALS
    assert len(re.findall(r'<g id="axes_\d+"', text)) == len(loop_result.labels)
    for label in loop_result.labels:
        assert f"<th style='text-align:left;padding-right:1em'>{label}.final</th>" in text


def test_model_view_is_the_page(loop_model):
    view = loop_model.view(engine="python")
    assert view.html.startswith("<!DOCTYPE html>") and str(view) == view.html
    frame = view._repr_html_()
    source = re.search(r'srcdoc="([^"]*)"', frame).group(1)
    assert html.unescape(source) == view.html
    assert 'sandbox="allow-scripts allow-modals"' in frame
