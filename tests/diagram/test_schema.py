"""The JSON Schema of diagram and block files against the loader: every shipped file
validates, and files the loader refuses for their shape fail the schema too."""

import glob
from pathlib import Path

import jsonschema
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.diagram.schema import json_schema
from beltsync.diagram.spec import file_kind, load_spec
from beltsync.diagram.yamlio import load_yaml
from beltsync.errors import DiagramError

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = [Path(p) for p in sorted(glob.glob(str(ROOT / "blocks" / "*.yaml"))
                                   + glob.glob(str(ROOT / "diagrams" / "**" / "*.yaml"),
                                               recursive=True))
           if file_kind(p) in ("diagram", "block")]


def validator(kind):
    return jsonschema.Draft202012Validator(json_schema(kind))


@pytest.mark.parametrize("kind", ["diagram", "block"])
def test_the_schemas_are_valid_json_schemas(kind):
    jsonschema.Draft202012Validator.check_schema(json_schema(kind))


def test_an_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="unknown kind 'study'"):
        json_schema("study")


def test_every_shipped_file_is_found():
    # the four composites of Figure 6, the two paper diagrams and the first examples
    # (written out here, so a change to how SHIPPED is collected cannot drop them)
    names = {p.relative_to(p.parents[1]).as_posix() for p in SHIPPED}
    assert {"blocks/controller.yaml", "blocks/guidance.yaml", "blocks/manipulator.yaml",
            "blocks/moving_belt.yaml", "diagrams/engagement.yaml",
            "diagrams/joint_speed_loop.yaml", "examples/dc_motor.yaml",
            "examples/mass_spring_damper.yaml"} <= names


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_file_validates(path):
    errors = list(validator(file_kind(path)).iter_errors(load_yaml(path)))
    assert not errors, [e.message for e in errors]


GOOD = """diagram: d
description: a test
parameters: {k: 2}
blocks:
  c: {type: constant, value: 1}
  g: {type: gain, K: k}
wires: [c.y -> g.u]
solver: {method: ode4, step: 0.01, stop_time: 1}
stop: {signal: g.y, above: 3}
log: [g.y]
seed: 1
"""

# Files the loader refuses for their shape (no block types needed): (change, field)
SHAPE_ERRORS = [
    ("colour: red\n", "colour"),                                     # unknown key
    ("solver: {method: ode4, steps: 2}\n", "solver.steps"),          # unknown solver key
    ("stop: {signal: g.y, above: 3, below: 1}\n", "stop"),           # both directions
    ("stop: {above: 3}\n", "stop.signal"),                           # no signal
    ("log: [g]\n", "log[0]"),                                        # not a path
    ("log: 3\n", "log"),
    ("fail_on: g.y\n", "fail_on"),                                   # not a list
    ("wires: [c.y => g.u]\n", "wires[0]"),
    ("wires: [a.b.c -> g.u]\n", "wires[0]"),                         # one level only
    ("wires: [{from: c.y}]\n", "wires[0]"),
    ("parameters: {t: 1}\n", "parameters.t"),                        # reserved
    ("parameters: {2x: 1}\n", "parameters.2x"),
    ("description: [a]\n", "description"),
    ('diagram: "d\\n"\n', "diagram"),                                # trailing newline
    ("diagram: " + "d" * 65 + "\n", "diagram"),                      # too long
    ("outputs: {y: g}\n", "outputs.y"),
    ("inputs: {u: []}\n", "inputs.u"),
    ("blocks: {}\n", "blocks"),
    ("blocks: {c: {value: 1}}\n", "blocks.c.type"),                  # no type
    ("blocks: {c: {type: 3}}\n", "blocks.c.type"),
    ("blocks: {c: [constant]}\n", "blocks.c"),
]


def replace_key(text: str, change: str) -> str:
    key = change.split(":", 1)[0]
    lines = [line for line in text.splitlines(keepends=True)
             if not line.startswith(key + ":")]
    if key == "blocks":     # drop the block bodies too
        lines = [line for line in lines if not line.startswith("  ")]
    return "".join(lines) + change


@pytest.mark.parametrize("change, field", SHAPE_ERRORS)
def test_shape_errors_fail_both_the_loader_and_the_schema(tmp_path, change, field):
    path = tmp_path / "d.yaml"
    path.write_text(replace_key(GOOD, change))
    with pytest.raises(DiagramError) as caught:
        load_spec(path)
    assert f": {field}: " in str(caught.value)
    assert list(validator("diagram").iter_errors(load_yaml(path)))


def test_the_good_file_passes_both(tmp_path):
    path = tmp_path / "d.yaml"
    path.write_text(GOOD)
    load_model(path)
    assert not list(validator("diagram").iter_errors(load_yaml(path)))


def test_a_block_file_may_not_have_run_settings(tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text(GOOD.replace("diagram: d", "block: b"))
    with pytest.raises(DiagramError, match="unknown key 'solver'"):
        load_spec(path, kind="block")
    assert list(validator("block").iter_errors(load_yaml(path)))


def test_a_primitive_takes_only_its_parameters_in_the_schema(tmp_path):
    """Each built-in block type's entry: its parameter names pass, a misspelt one fails
    (as the loader refuses it); a composite's type is not constrained."""
    body = ("diagram: d\nblocks:\n  wave: {type: sine_wave, %s: 2.0}\n"
            "log: [wave.y]\n")
    good, bad = tmp_path / "good.yaml", tmp_path / "bad.yaml"
    good.write_text(body % "amplitude")
    bad.write_text(body % "amplitdue")
    load_model(good)
    assert not list(validator("diagram").iter_errors(load_yaml(good)))
    with pytest.raises(DiagramError, match="unknown parameter 'amplitdue'"):
        load_model(bad)
    errors = list(validator("diagram").iter_errors(load_yaml(bad)))
    assert any("amplitdue" in error.message for error in errors)
    composite = {"diagram": "d", "blocks": {"m": {"type": "my_composite", "anything": 1}}}
    assert not list(validator("diagram").iter_errors(composite))


def test_every_built_in_type_has_an_entry():
    """The toolbox's types and the paper's application's (a block library of the same
    distribution) have entries; the application's are among them."""
    from beltsync.diagram.schema import block_type_entries
    from beltsync.primitives.base import block_types
    named = {e["if"]["properties"]["type"]["const"] for e in block_type_entries()}
    assert named == {n for n, k in block_types().items()
                     if k.__module__.split(".")[0] in ("beltsync", "beltsync_assembly_line")}
    assert {"two_link_arm", "belt", "lhg_guidance", "computed_torque_pi"} <= named
