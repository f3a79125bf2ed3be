"""Block diagram drawings, checked as data: the layout JSON of every shipped diagram
(collapsed and expanded) and of seeded random diagrams of 20-60 primitive blocks keeps
the promises of ``beltsync draw`` (no overlapping text, no wire through a box, wires
ending on their ports, every block and wire drawn once), and the data is the picture."""

from __future__ import annotations

import json
import random
from collections import Counter
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

from beltsync.diagram.draw import draw_model, layout_data  # noqa: E402
from beltsync.diagram.drawing.render import render  # noqa: E402
from beltsync.diagram.resolve import load_model  # noqa: E402
from cli_run import run_cli as run  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p for p in [*ROOT.glob("diagrams/*.yaml"), *ROOT.glob("diagrams/examples/*.yaml")]
                 if p.read_text().lstrip().startswith(("diagram:", "#")) and
                 "\ndiagram:" in "\n" + p.read_text())
# Figure 6 printed 16 cm wide must keep every text at 6 pt or more (issue 14)
PRINT_WIDTH_PT = 16 / 2.54 * 72


# -- what the model says must be drawn ----------------------------------------------------
def expected(model, expand: bool, prefix: str = "", key: str = ""):
    """(boxes, wires) the drawing must hold: box keys and (source, target) pairs."""
    boxes, wires = Counter([key]) if not prefix else Counter(), Counter()
    dot = f"{prefix}." if prefix else ""
    for name, node in model.nodes.items():
        boxes[dot + name] += 1
        if expand and node.is_composite:
            b, w = expected(node.model, expand, dot + name, dot + name)
            boxes += b
            wires += w
    for name, exposed in model.inputs.items():
        for node, port, _, _ in exposed.targets:
            wires[((key, name), (dot + node, port))] += 1
    for c in model.connections:
        wires[((dot + c.source, c.source_port), (dot + c.target, c.target_port))] += 1
    for name, exposed in model.outputs.items():
        wires[((dot + exposed.node, exposed.node_port), (key, name))] += 1
    return boxes, wires


def _inside(p, q, box, margin=0.5) -> bool:
    """Whether segment p-q (axis-parallel) enters the interior of `box`."""
    x0, y0, x1, y1 = box["x0"] + margin, box["y0"] + margin, box["x1"] - margin, box["y1"] - margin
    return (max(p[0], q[0]) > x0 and min(p[0], q[0]) < x1 and
            max(p[1], q[1]) > y0 and min(p[1], q[1]) < y1)


def check_drawing(data: dict, model, expand: bool) -> None:
    """Every promise of the layout, asserted."""
    boxes = {b["key"]: b for b in data["boxes"]}
    want_boxes, want_wires = expected(model, expand)
    assert Counter(b["key"] for b in data["boxes"]) == want_boxes
    drawn = Counter((tuple(w["source"]), tuple(w["target"])) for w in data["wires"])
    assert drawn == want_wires
    # texts: inside the figure, no two overlapping (touching is allowed: 0.01 pt)
    texts = data["texts"]
    for t in texts:
        assert 0 <= t["x0"] < t["x1"] <= data["width"] and 0 <= t["y0"] < t["y1"] <= data["height"]
    ordered = sorted(texts, key=lambda t: t["x0"])
    for i, a in enumerate(ordered):
        for b in ordered[i + 1:]:
            if b["x0"] >= a["x1"] - 0.01:
                break
            assert not (a["y0"] < b["y1"] - 0.01 and b["y0"] < a["y1"] - 0.01), (a, b)
    # a block's texts lie inside it; a frame's texts inside the frame
    for t in texts:
        if t["owner"] in boxes:
            b = boxes[t["owner"]]
            assert b["x0"] <= t["x0"] and t["x1"] <= b["x1"] and b["y0"] <= t["y0"] and \
                t["y1"] <= b["y1"], t
    ports = {(p["box"], p["side"], p["name"]): (p["x"], p["y"]) for p in data["ports"]}
    for w in data["wires"]:
        pts = w["points"]
        assert len(pts) >= 2
        for p, q in zip(pts, pts[1:]):
            assert abs(p[0] - q[0]) < 1e-6 or abs(p[1] - q[1]) < 1e-6, (w, p, q)   # orthogonal
        # ends on its ports: a frame's own ports are its inputs (source) / outputs
        (sb, sp), (tb, tp) = w["source"], w["target"]
        start = ports[(sb, "in" if sb == w["level"] else "out", sp)]
        end = ports[(tb, "out" if tb == w["level"] else "in", tp)]
        assert max(abs(pts[0][0] - start[0]), abs(pts[0][1] - start[1])) < 1e-6, w
        assert max(abs(pts[-1][0] - end[0]), abs(pts[-1][1] - end[1])) < 1e-6, w
        # through no box except the frames it is drawn in
        allowed, k = set(), w["level"]
        while k is not None:
            allowed.add(k)
            k = boxes[k]["parent"]
        for key, b in boxes.items():
            if key in allowed:
                continue
            for p, q in zip(pts, pts[1:]):
                assert not _inside(p, q, b), (w["source"], w["target"], key, p, q)


@pytest.mark.parametrize("expand", [False, True], ids=["collapsed", "expanded"])
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_diagrams_keep_every_promise(path, expand):
    model = load_model(path)
    check_drawing(layout_data(model, expand), model, expand)


# -- random diagrams ----------------------------------------------------------------------
def random_diagram(seed: int, n_blocks: int) -> str:
    """YAML of `n_blocks` primitives wired at random: constants feed gains, sums,
    integrators and transfer functions; a wire that runs back to an earlier block always
    leaves an integrator (no algebraic loop); some blocks are wired to diagram outputs."""
    rng = random.Random(seed)
    kinds = []
    for i in range(n_blocks):
        kinds.append("constant" if i < 3 else rng.choice(
            ["gain", "sum", "sum3", "integrator", "integrator", "transfer_function"]))
    lines = [f"diagram: random{seed}", "description: generated for the layout tests",
             "blocks:"]
    inputs = {}
    for i, kind in enumerate(kinds):
        if kind == "constant":
            lines.append(f"  b{i}: {{type: constant, value: {i + 1}}}")
            inputs[i] = []
        elif kind == "gain":
            lines.append(f"  b{i}: {{type: gain, K: 2}}")
            inputs[i] = ["u"]
        elif kind == "sum":
            lines.append(f"  b{i}: {{type: sum, signs: '+-'}}")
            inputs[i] = ["u1", "u2"]
        elif kind == "sum3":
            lines.append(f"  b{i}: {{type: sum, signs: '++-'}}")
            inputs[i] = ["u1", "u2", "u3"]
        elif kind == "integrator":
            lines.append(f"  b{i}: {{type: integrator}}")
            inputs[i] = ["u"]
        else:
            lines.append(f"  b{i}: {{type: transfer_function, num: [1], den: [1, 1]}}")
            inputs[i] = ["u"]
    integrators = [i for i, k in enumerate(kinds) if k in ("integrator", "transfer_function")]
    lines.append("wires:")
    for i, ports in inputs.items():
        for port in ports:
            back = [j for j in integrators if j >= i]
            if back and rng.random() < 0.2:
                source = rng.choice(back)
            else:
                source = rng.randrange(i)
            lines.append(f"  - b{source}.y -> b{i}.{port}")
    lines.append("outputs:")
    for k, i in enumerate(rng.sample(range(n_blocks), 3)):
        lines.append(f"  out{k}: b{i}.y")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("seed", range(6))
def test_random_diagrams_keep_every_promise(tmp_path, seed):
    n_blocks = random.Random(1000 + seed).randint(20, 60)
    path = tmp_path / f"random{seed}.yaml"
    path.write_text(random_diagram(seed, n_blocks))
    model = load_model(path)
    assert len(model.nodes) == n_blocks
    data = layout_data(model)
    check_drawing(data, model, False)
    # the wires really are laid out by signal flow: most run left to right
    forward = sum(not w["feedback"] for w in data["wires"])
    assert forward >= len(data["wires"]) / 2


# -- the data is the picture ----------------------------------------------------------------
def test_text_boxes_are_where_matplotlib_draws_the_text():
    model = load_model(ROOT / "diagrams" / "engagement.yaml")
    data = layout_data(model, expand=True)
    fig = render(data)
    fig.set_dpi(200)                      # that of the PNG files
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    scale = fig.dpi / 72.0
    drawn = fig.axes[0].texts
    assert len(drawn) == len(data["texts"])
    for artist, t in zip(drawn, data["texts"]):
        box = artist.get_window_extent(renderer)
        # 0.5 pt: glyph metrics are rounded to whole pixels at 200 dpi (0.36 pt)
        assert box.x0 / scale == pytest.approx(t["x0"], abs=0.5), t
        assert box.x1 / scale == pytest.approx(t["x1"], abs=0.5), t
        assert box.y0 / scale == pytest.approx(t["y0"], abs=0.5), t
        assert box.y1 / scale == pytest.approx(t["y1"], abs=0.5), t


def test_figure6_fits_a_page_and_its_text_prints_at_6pt_or_more():
    data = layout_data(load_model(ROOT / "diagrams" / "engagement.yaml"))
    assert data["width"] / data["height"] <= 2.0
    smallest = min(data["fonts"][t["role"]] for t in data["texts"])
    assert smallest * PRINT_WIDTH_PT / data["width"] >= 6.0


def test_feedback_wires_are_few_and_loops_stay_tight():
    """In the DC motor loop the only feedback wire is motor.y -> error.u2 (the one wire
    that closes the loop), and it runs no lower than one wire pitch below the blocks."""
    data = layout_data(load_model(ROOT / "diagrams" / "examples" / "dc_motor.yaml"))
    feedback = [w for w in data["wires"] if w["feedback"]]
    assert [(w["source"], w["target"]) for w in feedback] == [(["motor", "y"], ["error", "u2"])]
    lowest_block = min(b["y0"] for b in data["boxes"] if b["kind"] == "block")
    lowest_wire = min(y for _, y in feedback[0]["points"])
    assert lowest_block - lowest_wire < 20.0      # one gap between blocks and a wire (pt)


# -- the command ----------------------------------------------------------------------------


def test_layout_json_is_printed_and_is_the_layout():
    path = ROOT / "diagrams" / "joint_speed_loop.yaml"
    status, out, err = run("draw", path, "--layout-json", "--expand")
    assert (status, err) == (0, "")
    data = json.loads(out)
    check_drawing(data, load_model(path), True)
    # the diagram's input and outputs are ports on its frame
    frame_ports = {(p["side"], p["name"]) for p in data["ports"] if p["box"] == ""}
    assert frame_ports == {("in", "theta_dot_cmd"), ("out", "theta_dot"), ("out", "tau")}


def test_svg_output_and_the_png_size_is_the_layouts(tmp_path):
    path = ROOT / "diagrams" / "examples" / "dc_motor.yaml"
    status, out, err = run("draw", path, "-o", tmp_path / "fig.svg")
    assert status == 0 and b"<svg" in (tmp_path / "fig.svg").read_bytes()[:2000]
    model = load_model(path)
    draw_model(model, tmp_path / "fig.png", dpi=100)
    from PIL import Image
    data = layout_data(model)
    with Image.open(tmp_path / "fig.png") as im:
        # the figure is the layout's size: 100 px per 72 pt, within a pixel of rounding
        assert abs(im.size[0] - data["width"] * 100 / 72) <= 1
        assert abs(im.size[1] - data["height"] * 100 / 72) <= 1


def test_draw_needs_an_output_or_the_json():
    status, out, err = run("draw", ROOT / "diagrams" / "examples" / "dc_motor.yaml")
    assert (status, out) == (2, "")
    assert err.count("\n") == 1 and "give -o" in err


def test_hostile_text_is_drawn_literally_and_shortened(write, tmp_path):
    """A description with mathtext, as long as the loader allows (MAX_TEXT_LENGTH), and
    port names with a dollar: the drawing is written, every text is drawn as written
    (no math), and the figure stays the size of its blocks (the description is cut to
    the frame's width)."""
    from beltsync.diagram.limits import MAX_TEXT_LENGTH
    head = r"$\undefinedmacro$ costs $5 "
    text = head + " ".join(["word"] * ((MAX_TEXT_LENGTH - len(head)) // 5))
    assert len(text) <= MAX_TEXT_LENGTH
    path = write("hostile.yaml", f"""
        diagram: hostile
        description: '{text}'
        blocks:
          source: {{type: constant, value: 1}}
          k: {{type: gain, K: 2}}
        wires:
          - source.y -> k.u
        outputs:
          y: k.y
        """)
    model = load_model(path)
    data = layout_data(model)
    assert data["width"] < 400 and data["height"] < 200          # two small blocks (pt)
    header = [t["text"] for t in data["texts"] if t["role"] == "frame_type"]
    assert len(header) == 1 and header[0].startswith(r"$\undefinedmacro$ costs $")
    assert header[0].endswith("\u2026")
    fig = render(data)
    fig.canvas.draw()                          # mathtext would raise on \undefinedmacro
    assert [t.get_text() for t in fig.axes[0].texts] == [t["text"] for t in data["texts"]]
    assert all(not t._preprocess_math(t.get_text())[1] for t in fig.axes[0].texts)
    draw_model(model, tmp_path / "hostile.png")
    from PIL import Image
    with Image.open(tmp_path / "hostile.png") as im:
        assert im.size[0] < 400 * 200 / 72 + 2 and im.size[1] < 200 * 200 / 72 + 2
