"""One regression test per class of bad input that used to pass ``check`` or crash the
loader: each must now end in one line ``FILE:LINE: FIELD: message`` from the loader
(and exit status 2 from ``beltsync check``), before anything large is allocated."""

import os
import resource
import subprocess
import sys
import time

import pytest

from beltsync.diagram.check import connection_table
from beltsync.diagram.limits import (MAX_FILE_BYTES, MAX_SIGNAL_SIZE, MAX_TF_ORDER,
                                     MAX_YAML_NODES)
from beltsync.diagram.resolve import load_model
from beltsync.errors import BeltsyncError, DiagramError, brief

HEAD = """diagram: t
blocks:
  src: {type: constant, value: 1}
  g: {type: gain, K: 2}
  i: {type: integrator}
wires: [src.y -> g.u, g.y -> i.u]
"""
COMPLEX = '"(-1)**0.5"'
#: Growth of the process's peak memory (MiB) a refused case may cause: the cases below
#: took gigabytes before the limits; parsing a 1 MB file costs a few tens of MiB.
MEMORY_MARGIN_MIB = 200


def peak_mib() -> float:
    """The process's peak resident memory so far (MiB; Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def refused_cheaply(path, pattern):
    """Load `path`, expecting a DiagramError matching `pattern`, within 5 s (a loaded
    2-core machine; the refusal itself takes milliseconds) and without raising the
    peak memory by more than MEMORY_MARGIN_MIB."""
    before, started = peak_mib(), time.perf_counter()
    with pytest.raises(DiagramError, match=pattern):
        load_model(path)
    assert time.perf_counter() - started < 5
    assert peak_mib() - before < MEMORY_MARGIN_MIB

# (extra lines after HEAD, line, field, a piece of the message)
BAD_RUN_SETTINGS = [
    (f"solver: {{step: {COMPLEX}}}", 7, "solver.step", "complex"),
    (f"solver: {{stop_time: {COMPLEX}}}", 7, "solver.stop_time", "complex"),
    (f"solver: {{rtol: {COMPLEX}}}", 7, "solver.rtol", "complex"),
    (f"stop: {{signal: i.y, below: {COMPLEX}}}", 7, "stop.below", "complex"),
    (f"stop: {{signal: i.y, below: 1, after: {COMPLEX}}}", 7, "stop.after", "complex"),
    ("solver: {step: true}", 7, "solver.step", "expected a number"),
    ('solver: {step: "true"}', 7, "solver.step", "expected a number"),
    ("solver: {step: .nan}", 7, "solver.step", "finite"),
    ('solver: {stop_time: "inf - inf"}', 7, "solver.stop_time", "NaN"),
    ("solver: {step: 1e-18}", 7, "solver.stop_time", "over the limit"),
    ("seed: 1.5", 7, "seed", "whole number"),
    ("seed: -7", 7, "seed", "whole number"),
    ("seed: word", 7, "seed", "whole number"),
    ("seed: [1, 2]", 7, "seed", "whole number"),
    ("seed: 1e300", 7, "seed", "over the limit"),
    ("seed: .nan", 7, "seed", "whole number"),
    ("seed: .inf", 7, "seed", "whole number"),
    ("seed: true", 7, "seed", "whole number"),
    (f"seed: {COMPLEX}", 7, "parameters.seed", "complex"),
]


@pytest.mark.parametrize("extra, line, field, message", BAD_RUN_SETTINGS)
def test_bad_run_settings_are_refused_at_load(write, extra, line, field, message):
    path = write("t.yaml", HEAD + extra + "\n")
    with pytest.raises(DiagramError) as caught:
        load_model(path)
    text = str(caught.value)
    assert text.startswith(f"{path}:{line}: {field}: "), text
    assert message in text and "\n" not in text


def test_a_seed_in_range_is_accepted(write):
    model = load_model(write("t.yaml", HEAD + "seed: 9007199254740991\n"))
    assert model.params["seed"] == 2 ** 53 - 1


def test_a_seed_from_the_command_line_is_checked_too(write):
    path = write("t.yaml", HEAD + "seed: 1\n")
    with pytest.raises(DiagramError, match=r"^--set: seed: expected a whole number"):
        load_model(path, {"seed": "0.5"})


def test_a_flag_of_several_elements_is_refused(write):
    path = write("t.yaml", HEAD.replace("value: 1}", "value: [1, 2, 3]}").replace(
        "K: 2}", "K: 2, size: 3}").replace("{type: integrator}", "{type: integrator, size: 3}")
        + "fail_on: [g.y]\n")
    with pytest.raises(DiagramError, match=r":7: fail_on\[0\]: g.y: a flag is one element; "
                                           r"this signal has 3"):
        load_model(path)


@pytest.mark.parametrize("period", ["1.5e-4", "1e-300", "5e-5"])
def test_a_sample_time_off_the_step_grid_is_refused(write, period):
    path = write("z.yaml", f"""
        diagram: z
        blocks:
          c: {{type: constant}}
          z: {{type: zero_order_hold, sample_time: {period}}}
        wires: [c.y -> z.u]
        solver: {{step: 1e-4}}
        """)
    with pytest.raises(DiagramError, match=r"z.yaml:4: blocks.z.sample_time: .* not a whole "
                                           r"number of solver steps"):
        load_model(path)


def test_a_sample_time_of_whole_steps_is_accepted(write):
    path = write("z.yaml", """
        diagram: z
        blocks:
          c: {type: constant}
          z: {type: zero_order_hold, sample_time: 3e-4}
        wires: [c.y -> z.u]
        solver: {step: 1e-4}
        """)
    assert load_model(path).solver.step == 1e-4


def discrete_diagram(write, sample_time, offset):
    """A unit delay sampled at `sample_time` (line 6) with `offset` (line 7), step
    1e-4 s (line 9)."""
    return write("dz.yaml", f"""
        diagram: dz
        blocks:
          c: {{type: constant}}
          z:
            type: unit_delay
            sample_time: {sample_time}
            offset: {offset}
        wires: [c.y -> z.u]
        solver: {{step: 1e-4}}
        """)


@pytest.mark.parametrize("sample_time, offset, field, line, what", [
    # Ts = 2.5 steps: the sample time is to blame (line 6)
    ("2.5e-4", "0", "sample_time", 6, "0.00025 s"),
    # Ts = 5 steps, offset 1.5 steps: the offset is to blame (line 7)
    ("5e-4", "1.5e-4", "offset", 7, "offset 0.00015 s"),
    # Ts below one step
    ("5e-5", "0", "sample_time", 6, "5e-05 s"),
    # the offset as the pair's second element: the sample time's line
    ("[5e-4, 1.5e-4]", "0", "sample_time", 6, "offset 0.00015 s"),
])
def test_a_discrete_blocks_hits_off_the_step_grid_are_refused(write, sample_time, offset,
                                                              field, line, what):
    path = discrete_diagram(write, sample_time, offset)
    with pytest.raises(DiagramError, match=rf"dz.yaml:{line}: blocks.z.{field}: {what} is "
                       r"not a whole number of solver steps of 0.0001 s \(solver.step, "
                       r"line 9\)"):
        load_model(path)


def test_a_discrete_block_with_whole_step_sample_time_and_offset_is_accepted(write):
    # Ts = 6 steps, offset 4 steps: hits at steps 4, 10, 16, ...
    model = load_model(discrete_diagram(write, "6e-4", "4e-4"))
    block = dict(model.leaves())[("z",)]
    assert round(block.sample_period / model.solver.step, 9) == 6
    assert round(block.sample_offset / model.solver.step, 9) == 4


@pytest.mark.parametrize("den, message", [
    ("[1e-320, 1]", "below 2.23e-308"),
    ("[0, 1, 1]", "non-zero"),
    (f"[{', '.join(['1'] * (MAX_TF_ORDER + 2))}]", f"order {MAX_TF_ORDER + 1} is over"),
])
def test_transfer_functions_that_cannot_be_normalised(write, den, message):
    path = write("f.yaml", f"""
        diagram: f
        blocks:
          c: {{type: constant}}
          f: {{type: transfer_function, num: [1], den: {den}}}
        wires: [c.y -> f.u]
        """)
    with pytest.raises(DiagramError, match=rf"f.yaml:4: blocks.f.den: .*{message}"):
        load_model(path)


@pytest.mark.parametrize("size", [MAX_SIGNAL_SIZE + 1, 100000, 1000000000, "1e300"])
def test_sizes_over_the_limit_are_refused_before_allocating(write, size):
    path = write("s.yaml", HEAD.replace("K: 2}", f"K: 2, size: {size}}}"))
    refused_cheaply(path, r"s.yaml:4: blocks.g.size: .*over the limit of "
                          f"{MAX_SIGNAL_SIZE:,}")


def test_composites_cannot_multiply_primitives_past_the_limit(write):
    # each level uses the one below ten times: 10**5 gains at the fifth level
    write("l0.yaml", "block: l0\nblocks: {g: {type: gain}}\ninputs: {u: g.u}\n"
                     "outputs: {y: g.y}\n")
    for level in range(1, 6):
        blocks = "\n".join(f"  b{k}: {{type: l{level - 1}}}" for k in range(10))
        wires = "\n".join(f"  - b{k}.y -> b{k + 1}.u" for k in range(9))
        write(f"l{level}.yaml", f"block: l{level}\nblocks:\n{blocks}\nwires:\n{wires}\n"
                                "inputs: {u: b0.u}\noutputs: {y: b9.y}\n")
    path = write("top.yaml", "diagram: top\nblocks:\n  c: {type: constant}\n"
                             "  l: {type: l5}\nwires: [c.y -> l.u]\n")
    started = time.perf_counter()
    with pytest.raises(DiagramError, match="primitive blocks, counted up to this block, "
                                           "10,001 is over the limit of 10,000"):
        load_model(path)
    assert time.perf_counter() - started < 30   # 10**4 gains made, not 10**5


@pytest.mark.parametrize("text, field, message", [
    ('diagram: "t\\n"', "diagram", "expected a name"),
    ("diagram: " + "a" * 65, "diagram", "length 65 is over the limit of 64"),
    ("diagram: on", "diagram", "the boolean true"),
])
def test_names(write, text, field, message):
    path = write("n.yaml", text + "\nblocks:\n  c: {type: constant}\n")
    with pytest.raises(DiagramError) as caught:
        load_model(path)
    assert str(caught.value).startswith(f"{path}:1: {field}: ") and message in str(caught.value)


def test_a_yaml_boolean_key_is_named(write):
    path = write("b.yaml", "diagram: b\nblocks:\n  on: {type: constant}\n")
    with pytest.raises(DiagramError, match=r"b.yaml:3: on: the key 'on' is read by YAML as "
                                           r"the boolean true; quote it"):
        load_model(path)
    quoted = write("q.yaml", "diagram: q\nblocks:\n  'on': {type: constant}\n")
    assert list(load_model(quoted).nodes) == ["on"]


def test_merge_keys_are_supported_and_own_keys_win(write):
    path = write("m.yaml", """
        diagram: m
        blocks:
          a: &gain {type: gain, K: 2}
          b: {<<: *gain, K: 5}
          c: {type: constant}
        wires: [c.y -> a.u, a.y -> b.u]
        """)
    model = load_model(path)
    assert model.nodes["b"].block.params.K == 5.0 and model.nodes["b"].type_name == "gain"


def test_an_alias_bomb_ends_at_once(write):
    levels = ["  a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"] + [
        f"  a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 9)}]" for k in range(1, 9)]
    path = write("bomb.yaml", "diagram: bomb\nparameters:\n" + "\n".join(levels)
                 + "\nblocks:\n  c: {type: constant}\n")
    # 9**9 values, never built
    refused_cheaply(path, f"more than {MAX_YAML_NODES:,} values with its aliases expanded")


def test_a_block_parameter_alias_bomb_ends_at_once(write):
    levels = ["x0: &x0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"] + [
        f"x{k}: &x{k} [{', '.join([f'*x{k - 1}'] * 10)}]" for k in range(1, 8)]
    path = write("bomb.yaml", "\n".join(levels) + "\ndiagram: bomb\nblocks:\n"
                 "  c: {type: constant, value: *x7}\n")
    refused_cheaply(path, "aliases expanded")


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_an_endless_file_ends_at_once():
    refused_cheaply("/dev/zero", f"larger than the limit of {MAX_FILE_BYTES:,}")


def test_the_library_must_be_folders(write, tmp_path):
    path = write("t.yaml", HEAD)
    with pytest.raises(DiagramError, match=r"^--library: .*: no such folder"):
        load_model(path, library=[tmp_path / "missing"])
    with pytest.raises(DiagramError, match=r"^--library: .*: is a file, not a folder"):
        load_model(path, library=[path])


def test_a_list_of_booleans_is_not_a_vector(write):
    path = write("v.yaml", HEAD.replace("value: 1}", "value: [true, 1]}"))
    with pytest.raises(DiagramError, match=r"v.yaml:3: blocks.src.value: a list must hold "
                                           "numbers"):
        load_model(path)


def test_brief_shortens_values():
    assert brief([1.0] * 100).endswith("...") and len(brief([1.0] * 100)) == 60
    assert brief("a\nb") == "'a\\nb'"


# -- the real command ----------------------------------------------------------------
CASES = [HEAD + "seed: 1.5\n", HEAD + f"solver: {{step: {COMPLEX}}}\n",
         HEAD.replace("K: 2}", "K: 2, size: 1000000000}"),
         HEAD + "fail_on: [nowhere.y]\n"]


@pytest.mark.parametrize("text", CASES)
def test_beltsync_check_exits_2_with_one_line(tmp_path, text):
    path = tmp_path / "case.yaml"
    path.write_text(text)
    done = subprocess.run([sys.executable, "-m", "beltsync.cli", "check", str(path)],
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and "Traceback" not in done.stderr
    assert done.stdout == ""


def test_check_prints_the_table_of_a_good_diagram(write):
    # the table is what check prints; a valid diagram goes through it without error
    table = connection_table(load_model(write("t.yaml", HEAD + "seed: 3\n")))
    assert table.startswith("diagram t (") and "3 primitive blocks, 1 states" in table
    with pytest.raises(BeltsyncError):
        load_model(write("u.yaml", HEAD + "seed: 3.5\n"))
