"""Drawings wrapped into bands (``beltsync draw --page/--max-aspect/--bands``): the
promises of every drawing (tests/diagram/test_draw.py's ``check_drawing``) hold for
banded drawings of every shipped diagram and of seeded random diagrams; a banded
drawing holds every wire of the unbanded one once, keeps within the aspect bound asked
for, and a drawing that is not banded is exactly the drawing made before banding
existed."""

from __future__ import annotations

import gzip
import json
import random
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from beltsync.diagram.draw import layout_data
from beltsync.diagram.drawing.fitting import parse_page, print_scale
from beltsync.diagram.resolve import load_model
from cli_run import run_cli as run
from test_draw import ROOT, SHIPPED, check_drawing, random_diagram

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "drawings_unbanded.json.gz"
ENGAGEMENT = ROOT / "diagrams" / "engagement.yaml"


def _random_model(tmp_path, seed):
    n_blocks = random.Random(1000 + seed).randint(20, 60)       # as test_draw does
    path = tmp_path / f"random{seed}.yaml"
    path.write_text(random_diagram(seed, n_blocks))
    return load_model(path)


def _chain(tmp_path, n_blocks: int):
    """A long chain of first-order lags with a feedback from its end to its start: a
    drawing far wider than tall."""
    lines = ["diagram: chain", "description: a long chain", "blocks:",
             "  u: {type: constant, value: 1}",
             "  e: {type: sum, signs: '+-'}"]
    lines += [f"  g{i}: {{type: transfer_function, num: [1], den: [1, 1]}}"
              for i in range(n_blocks)]
    lines += ["wires:", "  - u.y -> e.u1", "  - e.y -> g0.u",
              f"  - g{n_blocks - 1}.y -> e.u2"]
    lines += [f"  - g{i}.y -> g{i + 1}.u" for i in range(n_blocks - 1)]
    lines += ["outputs:", f"  y: g{n_blocks - 1}.y"]
    path = tmp_path / "chain.yaml"
    path.write_text("\n".join(lines) + "\n")
    return load_model(path)


def _wires(data) -> Counter:
    return Counter((tuple(w["source"]), tuple(w["target"]), w["feedback"], w["level"])
                   for w in data["wires"])


def _runs_apart(data) -> None:
    """Wires of different signals never run on top of one another (each has its own
    tracks), no wire crosses a text (but its own label), and every wire enters its
    target port from the left."""
    segments = []
    for w in data["wires"]:
        net = tuple(w["source"])
        for p, q in zip(w["points"], w["points"][1:]):
            segments.append((net, p, q))
    for i, (net, p, q) in enumerate(segments):
        for other, a, b in segments[i + 1:]:
            if other == net:
                continue
            if abs(p[1] - q[1]) < 1e-6 and abs(a[1] - b[1]) < 1e-6 and abs(p[1] - a[1]) < 0.5:
                overlap = min(max(p[0], q[0]), max(a[0], b[0])) - max(min(p[0], q[0]),
                                                                      min(a[0], b[0]))
                assert overlap <= 0.5, (net, other, p, q, a, b)    # a touch: 0.5 pt
            if abs(p[0] - q[0]) < 1e-6 and abs(a[0] - b[0]) < 1e-6 and abs(p[0] - a[0]) < 0.5:
                overlap = min(max(p[1], q[1]), max(a[1], b[1])) - max(min(p[1], q[1]),
                                                                      min(a[1], b[1]))
                assert overlap <= 0.5, (net, other, p, q, a, b)
    # touching a text is allowed: 0.3 pt, less than a text box's own padding
    boxes = np.array([[t["x0"] + 0.3, t["y0"] + 0.3, t["x1"] - 0.3, t["y1"] - 0.3]
                      for t in data["texts"]])
    owners = np.array([t["owner"] for t in data["texts"]])
    for i, w in enumerate(data["wires"]):
        for p, q in zip(w["points"], w["points"][1:]):
            hit = ((max(p[0], q[0]) > boxes[:, 0]) & (min(p[0], q[0]) < boxes[:, 2]) &
                   (max(p[1], q[1]) > boxes[:, 1]) & (min(p[1], q[1]) < boxes[:, 3]) &
                   (owners != f"wire{i}"))
            assert not hit.any(), (w["source"], p, q, owners[hit])
    for w in data["wires"]:
        (x0, y0), (x1, y1) = w["points"][-2:]
        if w["target"][0] != w["level"]:             # into a block's (or frame's) input
            assert x0 < x1 and abs(y0 - y1) < 1e-6, w


# -- no regression --------------------------------------------------------------------------
#: The stored layouts were measured with this matplotlib's text metrics (DejaVu Sans as
#: it ships them); another release may size texts differently by a fraction of a point,
#: which is not a regression of the layout.
REFERENCE_MATPLOTLIB = "3.11."


def _reference() -> dict:
    import matplotlib
    if not matplotlib.__version__.startswith(REFERENCE_MATPLOTLIB):
        pytest.skip(f"layouts stored with matplotlib {REFERENCE_MATPLOTLIB}x text metrics, "
                    f"this is {matplotlib.__version__}")
    return json.loads(gzip.decompress(REFERENCE.read_bytes()))


def _close(a, b, path="") -> None:
    """`a` (now) equals `b` (stored, rounded to 0.001 pt) key by key."""
    if isinstance(b, dict):
        assert isinstance(a, dict) and set(b) <= set(a), path
        for k in b:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(b, list):
        assert isinstance(a, (list, tuple)) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(b, float):
        # the reference is rounded to 0.001 pt (half of it either way) + float noise
        assert a == pytest.approx(b, abs=6e-4), path
    else:
        assert a == b, path


def test_drawings_that_are_not_banded_are_drawn_as_before():
    """Every shipped diagram, collapsed and expanded, drawn with the default options
    (the expanded engagement: with banding off), and the six random diagrams, equal the
    layout JSON made before banding existed (tests/data/README.md)."""
    reference = _reference()
    # the diagrams stored at e1700fd; diagrams shipped later have no "before"
    stored = [path for path in SHIPPED if f"{path.relative_to(ROOT)}:collapsed" in reference]
    assert len(stored) == 7                     # the seven shipped then
    for path in stored:
        model = load_model(path)
        for expand in (False, True):
            key = f"{path.relative_to(ROOT)}:{'expanded' if expand else 'collapsed'}"
            data = layout_data(model, expand)
            if data["bands"]:
                assert key == "diagrams/engagement.yaml:expanded"   # the one wide diagram
                data = layout_data(model, expand, bands=1)
            assert data["bands"] == {}
            _close(data, reference[key], key)
    assert sum(k.startswith("random") for k in reference) == 6


def test_random_diagrams_unbanded_are_drawn_as_before(tmp_path):
    reference = _reference()
    for seed in range(6):
        data = layout_data(_random_model(tmp_path, seed))
        assert data["bands"] == {}          # tall drawings: never banded by default
        _close(data, reference[f"random{seed}:collapsed"], f"random{seed}")


# -- the promises, banded -----------------------------------------------------------------
@pytest.mark.parametrize("bands", [2, 3])
@pytest.mark.parametrize("expand", [False, True], ids=["collapsed", "expanded"])
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_banded_shipped_diagrams_keep_every_promise(path, expand, bands):
    model = load_model(path)
    data = layout_data(model, expand, bands=bands)
    check_drawing(data, model, expand)
    _runs_apart(data)
    assert _wires(data) == _wires(layout_data(model, expand, bands=1))
    assert data["bands"].get("", 1) <= bands


@pytest.mark.parametrize("bands", [2, 3, 4])
@pytest.mark.parametrize("seed", range(6))
def test_banded_random_diagrams_keep_every_promise(tmp_path, seed, bands):
    model = _random_model(tmp_path, seed)
    data = layout_data(model, bands=bands)
    assert data["bands"] == {"": bands}     # 20-60 blocks: enough layers for 4 bands
    check_drawing(data, model, False)
    _runs_apart(data)
    # every wire of the unbanded drawing, once, with the same feedback marks
    assert _wires(data) == _wires(layout_data(model, bands=1))


def test_unbanded_drawings_keep_their_wires_apart():
    for path in SHIPPED:
        for expand in (False, True):
            _runs_apart(layout_data(load_model(path), expand, bands=1))


# -- how wide ---------------------------------------------------------------------------
@pytest.mark.parametrize("bound", [2.0, 1.5, 1.0])
def test_banded_drawings_keep_within_the_aspect_bound(tmp_path, bound):
    chain = _chain(tmp_path, 24)
    unbanded = layout_data(chain, bands=1)
    assert unbanded["width"] / unbanded["height"] > 8 * bound    # far too wide
    data = layout_data(chain, max_aspect=bound)
    assert data["width"] / data["height"] <= bound
    check_drawing(data, chain, False)
    _runs_apart(data)
    # the fewest bands that do it: one band fewer is too wide
    n = data["bands"][""]
    if n > 2:
        fewer = layout_data(chain, bands=n - 1)
        assert fewer["width"] / fewer["height"] > bound


def test_engagement_expanded_is_banded_by_default_and_prints_larger():
    """Expanded, the engagement is wider than 2:1 and does not fit A4 landscape, so it
    is banded; banded it prints larger on that page than unbanded, and its aspect keeps
    within --max-aspect 2."""
    model = load_model(ENGAGEMENT)
    area = parse_page("a4-landscape")
    plain = layout_data(model, True, bands=1)
    assert plain["width"] / plain["height"] > 2.0
    assert print_scale(plain["width"], plain["height"], area) < 1.0
    banded = layout_data(model, True)
    assert banded["bands"] == {"": 2}
    check_drawing(banded, model, True)
    _runs_apart(banded)
    assert print_scale(banded["width"], banded["height"], area) > \
        1.05 * print_scale(plain["width"], plain["height"], area)
    # on A3 landscape every text of the banded drawing prints at 7 pt or more
    smallest = min(banded["fonts"][t["role"]] for t in banded["texts"])
    assert smallest * print_scale(banded["width"], banded["height"],
                                  parse_page("a3-landscape")) >= 7.0
    bounded = layout_data(model, True, max_aspect=2.0)
    assert bounded["width"] / bounded["height"] <= 2.0
    # the feedback wire tau closes its loop in the left margin, left of every block
    tau = [w for w in banded["wires"] if w["source"] == ["controller", "tau"]
           and w["target"] == ["manipulator", "tau"]]
    assert len(tau) == 1 and tau[0]["feedback"]
    lefts = min(b["x0"] for b in banded["boxes"] if b["parent"] == "")
    assert min(x for x, _ in tau[0]["points"]) < lefts


def test_page_sizes():
    mm = 72 / 25.4
    assert parse_page("a4-landscape") == pytest.approx((277 * mm, 190 * mm))
    assert parse_page("A3") == pytest.approx((277 * mm, 400 * mm))
    assert parse_page("160x230") == pytest.approx((160 * mm, 230 * mm))
    for bad in ("a5", "0x10", "10x", "-3x4"):
        with pytest.raises(ValueError):
            parse_page(bad)


# -- the command ----------------------------------------------------------------------------
def test_draw_bands_from_the_command_line(tmp_path):
    status, out, err = run("draw", ENGAGEMENT, "--expand", "--layout-json", "--bands", "3")
    assert (status, err) == (0, "")
    data = json.loads(out)
    assert data["bands"] == {"": 3}
    check_drawing(data, load_model(ENGAGEMENT), True)
    status, out, err = run("draw", ENGAGEMENT, "--expand", "--layout-json",
                           "--page", "a3-landscape")
    assert status == 0 and json.loads(out)["bands"] == {"": 2}


@pytest.mark.parametrize("option", [["--page", "a5"], ["--max-aspect", "0"],
                                    ["--max-aspect", "wide"], ["--max-aspect", "inf"],
                                    ["--bands", "0"], ["--bands", "2.5"]])
def test_bad_band_options_are_one_line_and_write_nothing(tmp_path, option):
    target = tmp_path / "fig.png"
    status, out, err = run("draw", ENGAGEMENT, "-o", target, *option)
    assert (status, out) == (2, "")
    assert err.count("\n") == 1 and option[0] in err
    assert not target.exists()
