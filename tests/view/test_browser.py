"""The view in a real browser (headless Chromium, see conftest.py): it loads without
a console message, a clicked wire plots its logged signal (every point, the run's
values bit for bit), composites open in place, keys work, a bad address is named,
and a served page follows its file."""

from __future__ import annotations

import http.client
import shutil
from pathlib import Path
import threading

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"      # the test diagram and its composites

# the middle of a wire's longest segment, in the page's pixels: where a click lands
# on the wire itself (a wire's box centre may be off it, or on a block)
WIRE_POINT = """(selector) => {
  const g = document.querySelector(selector);
  if (!g) return null;
  const line = g.querySelector("polyline.line"), pts = line.points;
  let best = null, length = -1;
  for (let i = 0; i + 1 < pts.numberOfItems; i++) {
    const a = pts.getItem(i), b = pts.getItem(i + 1);
    const d = Math.abs(a.x - b.x) + Math.abs(a.y - b.y);
    if (d > length) { length = d; best = [(a.x + b.x) / 2, (a.y + b.y) / 2]; }
  }
  const p = new DOMPoint(best[0], best[1]).matrixTransform(line.getScreenCTM());
  return [p.x, p.y];
}"""


def visible(name: str) -> str:
    return f'.state:not([hidden]) g.wire[data-name="{name}"]'


def click_wire(tab, name: str) -> None:
    point = tab.evaluate(WIRE_POINT, visible(name))
    assert point is not None, f"no wire {name} drawn"
    tab.mouse.click(*point)


def plotted(tab) -> dict:
    return tab.evaluate("""() => {
      const u = window.beltsyncView.plot();
      return u ? {labels: u.series.map((s) => s.label), data: u.data} : null; }""")


def test_loads_without_console_messages(loop_page, browser_page):
    tab = browser_page.tab
    tab.goto(loop_page.as_uri())
    tab.wait_for_function("window.beltsyncView !== undefined")
    assert tab.locator(".state:not([hidden])").count() == 1
    assert tab.locator(".state:not([hidden]) g.block").count() == 5   # the five blocks
    assert tab.title() == "view_loop: beltsync view"
    # the print view: no buttons or hints, the drawing, plot and side panel kept
    tab.emulate_media(media="print")
    assert not tab.locator("#expand-all").is_visible()
    assert not tab.locator(".hint").first.is_visible()
    assert tab.locator(".state:not([hidden]) svg").is_visible()
    assert tab.locator("#side").is_visible()
    tab.emulate_media(media="screen")
    assert tab.locator("#expand-all").is_visible()
    assert browser_page.problems == []


def test_clicking_a_wire_plots_its_logged_signal(loop_page, loop_result, browser_page):
    tab = browser_page.tab
    tab.goto(loop_page.as_uri())
    click_wire(tab, "pi.y")
    shown = plotted(tab)
    command = loop_result["command"][:, 0]
    assert shown["labels"][1] == "pi.y (-)"
    assert len(shown["data"][1]) == loop_result.time.size == 201
    # float64 carried in base64: the page's numbers are the run's, bit for bit
    assert shown["data"][1][-1] == command[-1]
    assert np.array_equal(np.array(shown["data"][0]), loop_result.time)
    assert "201 points" in tab.locator("#plot-note").inner_text()
    # a second wire is overlaid; clicking the first again takes it away
    click_wire(tab, "sampler.y")
    assert len(plotted(tab)["data"]) == 3
    click_wire(tab, "pi.y")
    assert plotted(tab)["labels"][1].startswith("sampler.y")
    assert "#plot=" in tab.url
    assert browser_page.problems == []


def test_hover_and_unlogged_wires(loop_page, browser_page):
    tab = browser_page.tab
    tab.goto(loop_page.as_uri())
    tab.mouse.move(*tab.evaluate(WIRE_POINT, visible("sampler.y")))
    tip = tab.locator("#tip").inner_text()
    assert "sample time: held, sampled every 0.05 s" in tip
    assert "size: 1 element" in tip and "units: -" in tip and "logged: as held" in tip
    assert tab.locator(".state:not([hidden]) g.wire.unlogged[data-name='error.y']").count() == 1
    click_wire(tab, "error.y")
    assert plotted(tab) is None
    assert "error.y is not logged" in tab.locator("#plot-note").inner_text()


def test_composites_open_in_place(loop_page, browser_page):
    tab = browser_page.tab
    tab.goto(loop_page.as_uri())
    tab.locator('.state:not([hidden]) g.block[data-key="plant"] rect').click()
    shown = tab.locator(".state:not([hidden])")
    assert shown.get_attribute("data-state") == "plant"
    keys = {shown.locator("g.block").nth(i).get_attribute("data-key")
            for i in range(shown.locator("g.block").count())}
    assert {"plant.actuator", "plant.lag", "pi", "sampler"} <= keys
    assert tab.locator("#crumbs").inner_text().split() == ["view_loop", "\u203a", "plant"]
    tab.locator('.state:not([hidden]) g.block[data-key="plant.actuator"] rect').click()
    shown = tab.locator(".state:not([hidden])")
    assert shown.locator('g.block[data-key="plant.actuator.limit"]').count() == 1
    # inside the open composite, its input's wire carries what drives it: pi.y
    frame_wire = shown.locator('g.wire[data-source="plant.actuator.u"]')
    assert frame_wire.get_attribute("data-signal") == "pi.y"
    tab.keyboard.press("Escape")                      # closes the innermost
    assert tab.locator(".state:not([hidden])").get_attribute("data-state") == "plant"
    # a click on an open composite's frame closes it only at its title's height
    frame = '.state:not([hidden]) g.frame[data-key="plant"]'
    title = tab.locator(frame + " text.frame").bounding_box()
    outer = tab.locator(frame + " > rect").bounding_box()
    tab.mouse.click(outer["x"] + 3, outer["y"] + outer["height"] - 3)     # its corner
    assert tab.locator(".state:not([hidden])").get_attribute("data-state") == "plant"
    tab.mouse.click(title["x"] + title["width"] / 2, title["y"] + title["height"] / 2)
    assert tab.locator(".state:not([hidden])").get_attribute("data-state") == ""
    tab.locator('.state:not([hidden]) g.block[data-key="plant"] rect').click()
    tab.locator("#crumbs button").first.click()       # the breadcrumb's root
    assert tab.locator(".state:not([hidden])").get_attribute("data-state") == ""
    assert browser_page.problems == []


def test_keyboard(loop_page, loop_result, browser_page):
    tab = browser_page.tab
    tab.goto(loop_page.as_uri())
    tab.locator(visible("plant.y")).first.focus()
    tab.keyboard.press("Enter")
    assert plotted(tab)["data"][1][-1] == loop_result["output"][-1, 0]
    tab.locator('.state:not([hidden]) g.block[data-key="plant"]').focus()
    tab.keyboard.press("Enter")
    assert tab.locator(".state:not([hidden])").get_attribute("data-state") == "plant"
    tab.keyboard.press("a")
    assert tab.locator(".state:not([hidden])").get_attribute("data-state") == "*"
    tab.keyboard.press("x")
    assert plotted(tab) is None


def test_address_names_signals_and_unknown_ones(loop_page, loop_result, browser_page):
    tab = browser_page.tab
    tab.goto(loop_page.as_uri() + "#state=plant&plot=held,nope")
    assert tab.locator(".state:not([hidden])").get_attribute("data-state") == "plant"
    assert plotted(tab)["data"][1][-1] == loop_result["held"][-1, 0]
    banner = tab.locator("#banner")
    assert banner.is_visible()
    assert 'unknown signal "nope"' in banner.inner_text()
    assert browser_page.problems == []          # said in the page, not the console


def _serve(path, poll=0.1):
    from beltsync.api.serving import served_build
    from beltsync.view.server import ViewServer
    server = ViewServer(served_build(path, engine="python"), port=0, poll=poll)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    return server, thread


@pytest.fixture
def served(tmp_path):
    for name in ("view_loop.yaml", "view_plant.yaml", "view_actuator.yaml"):
        shutil.copy(DATA / name, tmp_path / name)
    path = tmp_path / "view_loop.yaml"
    server, thread = _serve(path)
    yield server, path
    server.shutdown()
    thread.join(5)


def test_served_page_follows_the_file(served, browser_page):
    import beltsync
    server, path = served
    tab = browser_page.tab
    tab.goto(server.url + "#plot=output")
    first = plotted(tab)["data"][1][-1]
    path.write_text(path.read_text().replace("target: 1", "target: 2.5"))
    tab.wait_for_function("document.getElementById('plot-note') && "
                          "window.beltsyncView && window.beltsyncView.data.version >= 2",
                          timeout=20000)
    expected = beltsync.load(path).simulate(engine="python")["output"][-1, 0]
    now = plotted(tab)["data"][1][-1]
    assert now == expected and now != first
    # a bad edit: its one line at its line, in the page, no restart
    text = path.read_text()
    path.write_text(text.replace("kp: 2", "kp: no_such_name * 2"))
    tab.wait_for_selector("tr.error-line", timeout=20000)
    assert "view_loop.yaml:" in tab.locator("#banner").inner_text()
    assert tab.locator("tr.error-line th").inner_text() == str(
        text.splitlines().index("  kp: 2") + 1)
    path.write_text(text)
    tab.wait_for_selector(".state", timeout=20000)
    # the file goes away while served
    path.unlink()
    tab.wait_for_selector("#banner.error", timeout=20000)
    assert "the file is gone" in tab.locator("#banner").inner_text()
    assert browser_page.problems == []


def test_server_refuses_other_hosts(served):
    server, _ = served
    for host, status in (("evil.example", 403), (f"127.0.0.1:{server.port}", 200),
                         (f"localhost:{server.port}", 200), ("10.0.0.1", 403)):
        connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
        connection.putrequest("GET", "/status", skip_host=True)
        connection.putheader("Host", host)
        connection.endheaders()
        response = connection.getresponse()
        body = response.read().decode()
        assert response.status == status, (host, body)
        if status == 403:
            assert "refused" in body and "\n" == body[-1] and body.count("\n") == 1
        connection.close()


def test_plot_zoom_pan_and_readout(loop_page, loop_result, browser_page):
    tab = browser_page.tab
    tab.goto(loop_page.as_uri() + "#plot=output")
    scale = "() => [window.beltsyncView.plot().scales.x.min, window.beltsyncView.plot().scales.x.max]"
    assert tab.evaluate(scale) == [0.0, 2.0]
    tab.locator("#plot").focus()
    tab.keyboard.press("+")                         # zoom in about the middle, by 0.8
    low, high = tab.evaluate(scale)
    assert (low, high) == pytest.approx((0.2, 1.8))
    tab.keyboard.press("ArrowRight")                # pan by a tenth of the range
    assert tab.evaluate(scale) == pytest.approx((0.36, 1.96))
    box = tab.locator("#plot .u-over").bounding_box()
    tab.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    at = tab.evaluate("() => window.beltsyncView.plot().posToVal("
                      "window.beltsyncView.plot().cursor.left, 'x')")
    tab.mouse.wheel(0, -100)                        # wheel: zoom in about the cursor
    low, high = tab.evaluate(scale)
    assert high - low == pytest.approx(1.6 * 0.8)
    # the time under the cursor stays where it was, to a pixel or two of the plot's
    # ~900 px (the wheel event's offsetX and uPlot's cursor position round apart)
    assert (at - low) / (high - low) == pytest.approx((at - 0.36) / 1.6, abs=2.5e-3)
    # the cursor readout: the legend shows the value at the cursor's time
    readout = tab.evaluate("""() => { const u = window.beltsyncView.plot();
      return [u.cursor.idx, document.querySelectorAll('.u-legend .u-value')[1].textContent]; }""")
    index, text = readout
    assert float(text) == pytest.approx(loop_result["output"][index, 0], rel=1e-5)  # 6 digits
    tab.keyboard.press("0")
    assert tab.evaluate(scale) == [0.0, 2.0]
    tab.keyboard.press("+")                         # 0.2 .. 1.8 again, then
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    tab.keyboard.down("Shift")                      # Shift+drag a tenth of the width
    tab.mouse.move(x, y)
    tab.mouse.down()
    tab.mouse.move(x - box["width"] / 10, y, steps=4)
    tab.mouse.up()
    tab.keyboard.up("Shift")
    low, high = tab.evaluate(scale)
    # a tenth of the plot's width is a tenth of the 1.6 s shown, to a pixel
    assert high - low == pytest.approx(1.6) and low == pytest.approx(0.36, abs=0.005)
    assert browser_page.problems == []


def test_in_a_notebooks_frame(loop_model, loop_result, browser_page, tmp_path):
    """Model.view()'s notebook display: the page in a sandboxed frame (no address of
    its own) works as on its own."""
    frame = loop_model.view(engine="python")._repr_html_()
    path = tmp_path / "notebook.html"
    path.write_text(f"<!DOCTYPE html><html><body>{frame}</body></html>")
    tab = browser_page.tab
    tab.goto(path.as_uri())
    inner = tab.frame_locator("iframe")
    inner.locator(visible("pi.y")).first.focus()
    inner.locator(visible("pi.y")).first.press("Enter")
    assert "201 points" in inner.locator("#plot-note").inner_text()
    inner.locator('.state:not([hidden]) g.block[data-key="plant"] rect').click()
    assert inner.locator(".state:not([hidden])").get_attribute("data-state") == "plant"
    assert browser_page.problems == []
