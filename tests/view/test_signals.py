"""What the view says a drawn wire carries (beltsync.view.signals), checked against
the diagram's own declarations: sizes against the wires' element ranges, units and
sample times against the blocks, a composite's input against the wire that feeds it
one level up, and the logged columns against the diagram's log."""

from __future__ import annotations

import pytest

import beltsync
from beltsync.diagram.drawing.scene import scene
from beltsync.view.page import states
from beltsync.view.signals import composite_paths, node_at, wire_signal


@pytest.fixture(scope="module")
def engagement():
    return beltsync.load("engagement").resolved


def drawn(model):
    """(state key, wire, signal) of every wire of every state of the view."""
    out = []
    for key, expanded in states(model):
        for wire in scene(model, expanded)["wires"]:
            out.append((key, wire, wire_signal(model, wire)))
    return out


def test_sizes_units_and_logging(engagement):
    for _, wire, signal in drawn(engagement):
        start, stop = wire["elements"]
        assert signal.size == stop - start
        for piece in signal.pieces:
            if piece.leaf:
                port = node_at(engagement, piece.leaf).outputs[piece.port]
                assert piece.unit == port.unit and piece.size == port.size
        for column, piece_element in zip(signal.columns, [
                (p, k) for p in signal.pieces for k in range(p.start, p.stop)]):
            piece, k = piece_element
            if column is not None:
                label, j = column
                logged = engagement.log[label]
                assert (logged.leaf, logged.port, logged.start + j) == (piece.leaf, piece.port, k)
    # every logged signal that drives a wire is marked logged there; tip.speed and
    # catch.range drive none (only the log and the stop condition read them), so the
    # view offers them in its side panel's list of logged signals instead
    logged_labels = {c[0] for _, _, s in drawn(engagement) for c in s.columns if c}
    sources = {(c.source, c.source_port) for c in engagement.connections}
    unwired = {label for label, path in engagement.log.items()
               if "." not in path.leaf and (path.leaf, path.port) not in sources}
    assert unwired == {"tip_speed", "range"}
    assert logged_labels == set(engagement.log) - unwired


def test_a_composites_input_carries_what_feeds_it(engagement):
    """Open, a composite's frame input starts a wire; its signal is the one of the wire
    into that input with the composite closed."""
    closed = {}
    for wire in scene(engagement, False)["wires"]:
        closed[tuple(wire["target"])] = wire_signal(engagement, wire).key
    checked = set()
    for path in composite_paths(engagement):
        for wire in scene(engagement, {path})["wires"]:
            box, port = wire["source"]
            if box == path and wire["level"] == path:
                assert wire_signal(engagement, wire).key == closed[(path, port)]
                checked.add((path, port))    # an input may feed several
    assert checked == {(p, port) for p in composite_paths(engagement)
                       for port in node_at(engagement, p).inputs}


def test_sample_times_follow_the_blocks():
    model = beltsync.load("digital_speed_loop").resolved
    held = []
    for _, wire, signal in drawn(model):
        for piece in signal.pieces:
            node = node_at(model, piece.leaf) if piece.leaf else None
            if node is not None and node.block.n_held:
                assert piece.sample_time == node.block.sample_period > 0
                held.append(piece.leaf)
            else:
                assert piece.sample_time is None
    assert held                             # the diagram has sampled blocks


@pytest.mark.parametrize("sample_time, text", [
    ("0.05", "held, sampled every 0.05 s"),
    ("[0.05, 0.01]", "held, sampled every 0.05 s from t = 0.01 s"),
    ("-1", "inherited (held at its input's sample hits)"),
    ("inf", "constant (set at the start, never sampled again)"),
])
def test_sample_time_words(sample_time, text):
    """Simulink's sample-time forms, as the zero-order hold of the test diagram is
    given them (the wire from it to the diagram's output)."""
    from pathlib import Path

    from beltsync.view.page import _sample_text
    model = beltsync.load(Path(__file__).parent / "data" / "view_loop.yaml",
                          set={"sampler.sample_time": sample_time}).resolved
    wire = next(w for w in scene(model, False)["wires"] if w["source"] == ["sampler", "y"])
    assert _sample_text(wire_signal(model, wire), 0.01) == text
