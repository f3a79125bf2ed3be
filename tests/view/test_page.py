"""The view's page without a browser: self-contained, the run's data bit for bit, a
state per composite, the side panel's facts, and the error page."""

from __future__ import annotations

import base64
import json
import re
from html import escape
from html.parser import HTMLParser

import numpy as np
import pytest

import beltsync
from beltsync.view.page import error_page, states

#: The only addresses a page may hold: SVG's namespace, and uPlot's home in its
#: licence banner (a comment); nothing is loaded from them.
ALLOWED_URLS = {"http://www.w3.org/2000/svg", "https://github.com/leeoniya/uPlot"}


class _Elements(HTMLParser):
    def __init__(self):
        super().__init__()
        self.found, self.scripts, self._in_data = [], [], False

    def handle_starttag(self, tag, attrs):
        self.found.append((tag, dict(attrs)))
        self._in_data = dict(attrs).get("id") == "beltsync-data"

    def handle_data(self, data):
        if self._in_data:
            self.scripts.append(data)
            self._in_data = False


def parsed(html: str) -> _Elements:
    parser = _Elements()
    parser.feed(html)
    return parser


def page_data(html: str) -> dict:
    return json.loads(parsed(html).scripts[0])


def test_nothing_is_loaded_from_outside(loop_result):
    html = loop_result.view().html
    assert set(re.findall(r"https?://[^\s\"')<>]+", html)) <= ALLOWED_URLS
    for tag, attrs in parsed(html).found:
        assert "src" not in attrs, tag                   # every script is inline
        if "href" in attrs:
            assert attrs["href"].startswith("data:"), (tag, attrs)
    assert "@import" not in html and "url(http" not in html


def test_the_runs_data_bit_for_bit(loop_result):
    data = page_data(loop_result.view().html)
    time = np.frombuffer(base64.b64decode(data["time"]), "<f8")
    assert np.array_equal(time, loop_result.time) and data["n_times"] == time.size
    for label in loop_result.labels:
        values = np.frombuffer(base64.b64decode(data["series"][label]["data"]), "<f8")
        assert np.array_equal(values.reshape(loop_result[label].shape), loop_result[label])


def test_a_state_per_composite(loop_model, loop_result):
    html = loop_result.view().html
    keys = [attrs["data-state"] for tag, attrs in parsed(html).found
            if tag == "div" and "data-state" in attrs]
    assert keys == ["", "plant", "plant.actuator", "*"]
    assert [k for k, _ in states(loop_model.resolved)] == keys
    # each state's drawing holds the blocks of the composites open in it
    chunks = dict(zip(keys, re.split(r'<div class="state" data-state="[^"]*"[^>]*>', html)[1:]))
    assert 'data-key="plant.lag"' not in chunks[""]
    assert 'data-key="plant.lag"' in chunks["plant"]
    assert 'data-key="plant.actuator.limit"' not in chunks["plant"]
    assert 'data-key="plant.actuator.limit"' in chunks["plant.actuator"]
    assert 'data-key="plant.actuator.limit"' in chunks["*"]


def test_side_panel(loop_model, loop_result):
    html = loop_result.view().html
    assert loop_result.message in html
    for name in ("kp", "ki", "target"):
        assert f"<th>{name}</th>" in html
    # every wire with its line, as `beltsync check` gives them, and the file of the
    # composite it is written in
    files = {"": "view_loop.yaml", "plant": "view_plant.yaml",
             "plant.actuator": "view_actuator.yaml"}
    check = loop_model.connections()
    found = re.findall(r"^\s+(\S+ -> (\S+))\s+\(line (\d+)\)$", check, re.M)
    assert len(found) == 7
    for text, target, number in found:
        level = target.rsplit(".", 2)[0] if target.count(".") > 1 else ""
        assert f"{files[level]}:{number}</th><td>{escape(text)}</td>" in html
    for label in loop_result.labels:
        assert f"data-log='{label}'" in html


def test_a_run_in_trouble_is_shown(tmp_path):
    path = tmp_path / "blow_up.yaml"
    # x' = x^2, x(0) = 1 leaves every float before t = 1 s (x = 1 / (1 - t))
    path.write_text("diagram: blow_up\nblocks:\n  i: {type: integrator, initial: 1}\n"
                    "  m: {type: math_function, function: square}\n"
                    "wires: [i.y -> m.u, m.y -> i.u]\n"
                    "solver: {method: ode4, step: 0.01, stop_time: 2}\nlog: [i.y]\n")
    result = beltsync.load(path).simulate(engine="python")
    assert not result.ok
    data = page_data(result.view().html)
    assert data["trouble"] and data["stop_reason"] == "nonfinite"
    assert data["message"] == result.message


def test_the_error_page_marks_the_line():
    text = "diagram: d\nparameters:\n  k: <script>alert(1)</script>\n"
    html = error_page("d.yaml:3: parameters.k: bad", "d.yaml", 3, text, version=4)
    marked = re.search(r'<tr class="error-line" id="error-line"><th>(\d+)</th>', html)
    assert marked and marked.group(1) == "3"
    assert "<script>alert" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert page_data(html) == {"live": True, "version": 4,
                               "error": "d.yaml:3: parameters.k: bad"}


def test_view_refuses_a_file_that_is_not_html(loop_result, tmp_path):
    with pytest.raises(beltsync.DiagramError, match=r"expected an \.html file"):
        loop_result.view().save(tmp_path / "view.png")
    assert list(tmp_path.iterdir()) == []


def test_text_in_the_data_cannot_end_its_script():
    message = "d.yaml:1: k: '</script><!-- <script>' is not a number"
    html = error_page(message, "d.yaml", 1, "k: x\n")
    assert html.count("</script>") == 2            # the data's and errorpage.js's own
    assert page_data(html)["error"] == message


def test_more_composites_than_drawn_states(loop_model, loop_result, monkeypatch):
    """Past MAX_STATES composites, the first ones get a state each, Open all shows
    every one, and the page says so."""
    import beltsync.view.page as page
    monkeypatch.setattr(page, "MAX_STATES", 1)
    assert [k for k, _ in page.states(loop_model.resolved)] == ["", "plant", "*"]
    data, svgs = page.view_data(loop_model.resolved, loop_result)
    assert data["truncated"] and [k for k, _ in svgs] == ["", "plant", "*"]
    assert 'data-key="plant.actuator.limit"' in svgs[2][1]
