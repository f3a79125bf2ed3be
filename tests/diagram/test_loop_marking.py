"""``algebraic_loops:`` at load: the form, the tearing on the flat graph (composites
included), and every bad input as one line with exit status 2 from the command line."""

import json

import jsonschema
import pytest
import yaml

from beltsync.diagram.flatten import flatten
from beltsync.diagram.loops import LoopGroup
from beltsync.diagram.resolve import load_model
from beltsync.diagram.schema import json_schema
from cli_run import run_cli

# y = u - k y: a sum and a gain in a loop (lines: 7 is `- signal: s.y`)
LOOP = """\
diagram: d
blocks:
  u: {type: constant, value: 2}
  s: {type: sum, signs: "+-"}
  g: {type: gain, K: 3}
algebraic_loops:
  - signal: s.y
wires:
  - u.y -> s.u1
  - s.y -> g.u
  - g.y -> s.u2
log: [s.y]
"""


def test_a_marked_loop_is_one_group_of_the_order(write):
    flat = flatten(load_model(write("d.yaml", LOOP)))
    (group,) = flat.loops
    assert isinstance(group, LoopGroup)
    # u first (the loop reads it), then the loop: g reads the guess of s.y, s gives F
    assert flat.order[0] == (0, ("y",)) and flat.order[1] is group
    assert group.members == ((2, ("y",)), (1, ("y",)))
    assert group.torn == ((1, "y"),)
    assert (group.tolerance, group.max_iterations) == (1e-12, 50)
    assert group.blocks == ("g", "s")
    assert list(flat.steps()) == [(0, ("y",)), (2, ("y",)), (1, ("y",))]


def test_the_loop_may_pass_through_a_composite(write):
    write("lag_gain.yaml", """\
        block: lag_gain
        parameters: {K: 3}
        inputs: {u: [inner.u]}
        outputs: {y: inner.y}
        blocks:
          inner: {type: gain, K: K}
        """)
    path = write("d.yaml", LOOP.replace("g: {type: gain, K: 3}", "g: {type: lag_gain}")
                 .replace("- signal: s.y", "- signal: g.y"))
    flat = flatten(load_model(path))
    (group,) = flat.loops
    assert group.blocks == ("g.inner", "s")
    assert group.torn == ((flat.index("g.inner"), "y"),)
    assert group.text == "g.y"


def test_settings_and_a_list_of_signals(write):
    text = LOOP.replace("  - signal: s.y", "  - signal: [s.y]\n    tolerance: 2e-10\n"
                        "    max_iterations: '2*10'")
    (group,) = flatten(load_model(write("d.yaml", text))).loops
    assert (group.tolerance, group.max_iterations) == (2e-10, 20)


def test_check_prints_the_loop_in_the_order(write):
    status, out, err = run_cli("check", write("d.yaml", LOOP))
    assert status == 0 and err == ""
    assert ("algebraic loop torn at s.y (blocks g, s), solved (tolerance 1e-12, at most "
            "50 iterations):") in out


def _refused(write, text, expected):
    path = write("d.yaml", text)
    status, out, err = run_cli("check", path)
    assert status == 2, err
    assert out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"beltsync: {path}:"), err
    assert expected in err, err
    return err


@pytest.mark.parametrize("replacement, expected", [
    ("- signal: s.z", "7: algebraic_loops[0].signal: s.z: block 's' has no output 'z'"),
    ("- signal: q.y", "7: algebraic_loops[0].signal: q.y: no block 'q'"),
    ("- signal: u.y", "7: algebraic_loops[0].signal: u.y is on no algebraic loop"),
    ("- signal: [s.y, u.y]", "7: algebraic_loops[0].signal[1]: u.y is on no algebraic"),
    ("- signal: s.y[0]", "7: algebraic_loops[0].signal: s.y[0]: a loop is torn at a "
                         "whole port; write s.y"),
    ("- signal: [s.y, s.y]", "algebraic_loops[0].signal[1]: s.y: listed twice"),
    ("- signal: s.y\n    tolerance: 0", "8: algebraic_loops[0].tolerance: expected a "
                                        "tolerance with 1e-15 <= tolerance < 1, got 0"),
    ("- signal: s.y\n    tolerance: 1e-20", "algebraic_loops[0].tolerance: expected a "
                                            "tolerance"),
    ("- signal: s.y\n    tolerance: nope", "8: algebraic_loops[0].tolerance:"),
    ("- signal: s.y\n    max_iterations: 0", "8: algebraic_loops[0].max_iterations: "
                                             "expected a whole number of iterations from "
                                             "1 to 10,000, got 0"),
    ("- signal: s.y\n    max_iterations: 2.5", "algebraic_loops[0].max_iterations: "
                                               "expected a whole number"),
    ("- signal: s.y\n    max_iterations: 1e6", "algebraic_loops[0].max_iterations:"),
    ("- signal: s.y\n    tolerence: 1e-9", "8: algebraic_loops[0].tolerence: unknown key "
                                           "'tolerence'; did you mean 'tolerance'?"),
    ("- tolerance: 1e-9", "7: algebraic_loops[0].signal: missing 'signal:'"),
    ("- s.y", "7: algebraic_loops[0]: expected a mapping with 'signal:'"),
    ("- signal: s.y\n  - signal: g.y", "algebraic_loops[0] and [1] tear the same loop; "
                                       "list its signals in one entry"),
])
def test_bad_entries_are_one_line(write, replacement, expected):
    _refused(write, LOOP.replace("- signal: s.y", replacement), expected)


def test_not_a_list(write):
    _refused(write, LOOP.replace("  - signal: s.y", "  signal: s.y"),
             "6: algebraic_loops: expected a list of loops like '- signal: sum1.y'")


def test_a_loop_left_unbroken_is_the_loop_error(write):
    # a second, unmarked loop: h feeds back on itself through a second sum
    text = LOOP.replace("  g: {type: gain, K: 3}\n", "  g: {type: gain, K: 3}\n"
                        "  s2: {type: sum, signs: '+-'}\n  h: {type: gain, K: 2}\n")
    text = text.replace("log: [s.y]", "  - u.y -> s2.u1\n  - s2.y -> h.u\n"
                        "  - h.y -> s2.u2\nlog: [s.y]")
    err = _refused(write, text, "algebraic loop through h, s2: ")
    assert "blocks.h" in err or "blocks.s2" in err
    # and with neither marked, the first loop is refused as it always was
    unmarked = text.replace("algebraic_loops:\n  - signal: s.y\n", "")
    _refused(write, unmarked, "algebraic loop through")


def test_a_tear_that_leaves_a_cycle_is_the_loop_error(write):
    # two loops through s: s.y -> g -> s.u2 and s.y -> h -> s.u3; tearing g.y leaves
    # the loop through h
    text = (LOOP.replace('signs: "+-"', 'signs: "+--"')
            .replace("  g: {type: gain, K: 3}\n", "  g: {type: gain, K: 3}\n"
                     "  h: {type: gain, K: 1}\n")
            .replace("- signal: s.y", "- signal: g.y")
            .replace("log: [s.y]", "  - s.y -> h.u\n  - h.y -> s.u3\nlog: [s.y]"))
    _refused(write, text, "algebraic loop through h, s: ")


def test_the_schema_takes_the_section():
    schema = json_schema("diagram")
    good = yaml.safe_load(LOOP)
    jsonschema.validate(good, schema)
    good["algebraic_loops"] = [{"signal": ["s.y", "a.b.c"], "tolerance": 1e-9,
                                "max_iterations": 10}]
    jsonschema.validate(good, schema)
    for bad in ({"signal": "s"}, {"tolerance": 1e-9}, {"signal": "s.y", "tolerance": 0},
                {"signal": "s.y", "max_iterations": 0}, {"signal": "s.y", "other": 1}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(dict(good, algebraic_loops=[bad]), schema)
    # the shipped schema file is the generated one
    from importlib.resources import files
    shipped = json.loads(files("beltsync.schemas").joinpath("diagram.schema.json")
                         .read_text())
    assert shipped["$defs"]["algebraic_loops"] == schema["$defs"]["algebraic_loops"]
