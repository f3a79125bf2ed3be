"""The SVG of a scene (beltsync.diagram.drawing.svg) draws exactly the scene's data:
every box, wire and text where the scene puts it, addressable by its data- keys."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

import beltsync
from beltsync.diagram.draw import layout_data
from beltsync.diagram.drawing.svg import scene_svg

NS = {"svg": "http://www.w3.org/2000/svg"}


@pytest.fixture(scope="module")
def drawing():
    return layout_data(beltsync.load("engagement").resolved, expand=True)


def test_every_box_wire_and_text_is_where_the_scene_puts_it(drawing):
    root = ET.fromstring(scene_svg(drawing, element_id="d"))
    height = drawing["height"]
    box = [float(v) for v in root.get("viewBox").split()]
    assert box == pytest.approx([0, 0, drawing["width"], height], abs=0.006)  # 0.01 pt
    groups = {g.get("data-key"): g for g in root.iter("{%s}g" % NS["svg"])
              if g.get("data-key") is not None}
    assert set(groups) == {b["key"] for b in drawing["boxes"]}
    for box in drawing["boxes"]:
        rect = groups[box["key"]].find("svg:rect", NS)
        # SVG's y points down: the scene's top (y1) is height - y1 from the top;
        # coordinates are written to 0.01 pt
        assert float(rect.get("x")) == pytest.approx(box["x0"], abs=0.006)
        assert float(rect.get("y")) == pytest.approx(height - box["y1"], abs=0.006)
        assert float(rect.get("width")) == pytest.approx(box["x1"] - box["x0"], abs=0.006)
        assert float(rect.get("height")) == pytest.approx(box["y1"] - box["y0"], abs=0.006)
        assert groups[box["key"]].get("class").split()[0] == box["kind"]
    wires = [g for g in root.iter("{%s}g" % NS["svg"]) if g.get("data-wire") is not None]
    assert len(wires) == len(drawing["wires"])
    for g in wires:
        wire = drawing["wires"][int(g.get("data-wire"))]
        points = [tuple(map(float, p.split(","))) for p in
                  g.find("svg:polyline", NS).get("points").split()]
        assert len(points) == len(wire["points"])
        for (x, y), (sx, sy) in zip(points, wire["points"]):
            assert x == pytest.approx(sx, abs=0.006)
            assert y == pytest.approx(height - sy, abs=0.006)
        assert g.get("data-source") == ".".join(p for p in wire["source"] if p)
        assert ("feedback" in g.get("class").split()) == wire["feedback"]
    texts = [t.text for t in root.iter("{%s}text" % NS["svg"])]
    assert sorted(texts) == sorted(t["text"] for t in drawing["texts"])


def test_text_is_escaped_and_attributes_added():
    drawing = {"width": 100.0, "height": 50.0, "boxes": [
        {"key": "", "kind": "frame", "parent": None, "x0": 0, "y0": 0, "x1": 100, "y1": 50},
        {"key": "a<b", "kind": "block", "parent": "", "x0": 10, "y0": 10, "x1": 40,
         "y1": 30}], "texts": [{"text": "x < y & \"z\"", "role": "title", "owner": "a<b",
                                "x0": 12, "y0": 12, "x1": 38, "y1": 20}],
        "wires": [{"source": ["a<b", "y"], "target": ["", "out"], "feedback": False,
                   "points": [(40, 20), (100, 20)], "level": ""}], "ports": []}
    text = scene_svg(drawing, lambda i, w: {"data-signal": "s&1"},
                     lambda b: {"tabindex": "0"})
    root = ET.fromstring(text)                 # well-formed despite <, & and quotes
    assert [t.text for t in root.iter("{%s}text" % NS["svg"])] == ['x < y & "z"']
    wire = next(g for g in root.iter("{%s}g" % NS["svg"]) if g.get("data-wire"))
    assert wire.get("data-signal") == "s&1" and wire.get("data-source") == "a<b.y"
    block = next(g for g in root.iter("{%s}g" % NS["svg"]) if g.get("data-key") == "a<b")
    assert block.get("tabindex") == "0"
