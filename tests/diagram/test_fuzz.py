"""Deterministic fuzzing of the YAML layer: broken files give one clear error, never a crash.

Every diagram in ``diagrams/`` and ``diagrams/examples/`` and every composite in
``blocks/`` is mutated at random (seeded: the same mutations on every run) - a line
deleted, duplicated or swapped, a character changed, a number replaced by a hostile
token, an indentation changed, the file truncated - and loaded with ``load_model`` and
``flatten``. Each outcome must be a model or a :class:`beltsync.errors.BeltsyncError`
whose message is one line starting with ``FILE:`` (a file of the model: the mutated one,
the diagram using it, or a composite it includes) or with ``--set``. Anything else (a
``KeyError``, ``TypeError``, a traceback from PyYAML or numpy...) fails, showing the
mutated text. The same for random ``--set`` overrides of the unmutated diagrams.
"""

import difflib
import random
import re
from pathlib import Path

import pytest

from beltsync.diagram.spec import file_kind

from beltsync.diagram.flatten import flatten
from beltsync.diagram.resolve import default_library, load_model
from beltsync.errors import BeltsyncError

ROOT = Path(__file__).resolve().parents[2]
DIAGRAMS = [p for p in sorted((ROOT / "diagrams").glob("*.yaml")) + sorted(
    (ROOT / "diagrams" / "examples").glob("*.yaml")) if file_kind(p) == "diagram"]
COMPOSITES = sorted((ROOT / "blocks").glob("*.yaml"))
# A diagram that uses every composite in blocks/, to load mutated composites through.
USES_COMPOSITES = ROOT / "diagrams" / "engagement.yaml"

TOKENS = ["x", "-1", "0", "1e999", "-1e999", "[1,2]", "[[1, 2], [3]]", "[]", "{}", "pi/0",
          "1 % 0", "log(0)", "sqrt(-1)", "2**99999", "__import__", "__import__('os')",
          "().__class__", "!!python/object:os.system", "!!python/name:os.system", "!tag",
          "null", "~", "''", "'a': b", "nan", "inf", "true", "&a", "*a", "x.y", "1e-320"]
CHARACTERS = " :-[]{},.#'\"!&*|>%@`\tax0_\\\x01\x7f"   # with two control characters
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?(?![\w.])")
MUTATIONS_PER_FILE = 45          # 9 files: ~400 mutations, a few seconds
OVERRIDES_PER_DIAGRAM = 12


def mutate(text: str, rng: random.Random) -> str:
    """One random mutation of `text`."""
    lines = text.split("\n")
    kind = rng.choice(["delete", "duplicate", "swap", "character", "number", "number",
                       "indent", "truncate"])
    if kind == "delete" and len(lines) > 1:
        del lines[rng.randrange(len(lines))]
    elif kind == "duplicate":
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
    elif kind == "swap":
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "character" and text:
        i = rng.randrange(len(text))
        return text[:i] + rng.choice(CHARACTERS) + text[i + 1:]
    elif kind == "number":
        numbers = list(NUMBER.finditer(text))
        if numbers:
            match = rng.choice(numbers)
            return text[:match.start()] + rng.choice(TOKENS) + text[match.end():]
    elif kind == "indent":
        i = rng.randrange(len(lines))
        if rng.random() < 0.5:
            lines[i] = "  " + lines[i]
        else:
            lines[i] = lines[i][2:] if lines[i].startswith("  ") else lines[i][1:]
    elif kind == "truncate" and text:
        return text[:rng.randrange(len(text))]
    return "\n".join(lines)


def model_files(folder: Path) -> list[str]:
    """Files an error may name: the ones in `folder` and the library's composites."""
    files = [str(p) for p in folder.glob("*.yaml")]
    for library in default_library():
        files += [str(p) for p in library.glob("*.yaml")]
    return files


def check_outcome(diagram: Path, files: list[str], overrides: dict, shown: str) -> str:
    """Load and flatten; return "ok" or "error", fail on anything else."""
    try:
        flatten(load_model(diagram, overrides))
        return "ok"
    except BeltsyncError as error:
        message = str(error)
        assert "\n" not in message, f"message on several lines: {message!r}\n{shown}"
        assert message.startswith("--set") or any(
            message.startswith(f + ":") for f in files), \
            f"message does not start with a file of the model: {message!r}\n{shown}"
        return "error"
    except Exception as error:  # noqa: BLE001 - the point of the test
        pytest.fail(f"{type(error).__name__}: {error}\n{shown}")


def shown_text(original: str, mutated: str, label: str) -> str:
    diff = "\n".join(difflib.unified_diff(original.split("\n"), mutated.split("\n"),
                                          "original", "mutated", lineterm="", n=1))
    return f"--- mutation of {label} ---\n{diff}\n--- mutated text ---\n{mutated}"


@pytest.mark.parametrize("source", DIAGRAMS + COMPOSITES,
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_mutated_files_load_or_fail_cleanly(source, tmp_path):
    # One generator per file, seeded from the file's name: adding a file does not
    # change the mutations of the others.
    rng = random.Random(f"1234:{source.parent.name}/{source.name}")
    original = source.read_text()
    if source in COMPOSITES:
        # a mutated composite next to a copy of a diagram that uses it: the folder of
        # the using file comes first on the library path
        target = tmp_path / source.name
        diagram = tmp_path / USES_COMPOSITES.name
        diagram.write_text(USES_COMPOSITES.read_text())
    else:
        target = diagram = tmp_path / source.name
    target.write_text(original)
    files = model_files(tmp_path)
    outcomes = []
    for _ in range(MUTATIONS_PER_FILE):
        mutated = mutate(original, rng)
        if rng.random() < 0.3:
            mutated = mutate(mutated, rng)
        target.write_text(mutated)
        outcomes.append(check_outcome(diagram, files, {},
                                      shown_text(original, mutated, source.name)))
    # The mutations must reach the checks: most break the file (some are harmless: a
    # changed comment, two wires swapped). Fewer than a third failing would mean the
    # mutator no longer mutates.
    assert outcomes.count("error") >= MUTATIONS_PER_FILE // 3


def _override_keys(path: Path) -> list[str]:
    """Every name --set can reach in the diagram: its parameters, the parameters of
    every primitive (at any depth) and of every composite."""
    model = load_model(path)
    keys = list(model.params)

    def walk(m, prefix):
        for name, node in m.nodes.items():
            if node.is_composite:
                keys.extend(".".join(prefix + (name, p)) for p in node.model.params)
                walk(node.model, prefix + (name,))
            else:
                keys.extend(".".join(prefix + (name, p)) for p in node.block.params._fields)
    walk(model, ())
    return keys + ["nope", "nope.x", "manipulator.nope.x", "a..b", ".x"]


@pytest.mark.parametrize("source", DIAGRAMS, ids=lambda p: p.stem)
def test_random_overrides_load_or_fail_cleanly(source):
    rng = random.Random(f"1234:--set:{source.name}")
    keys = _override_keys(source)
    files = model_files(source.parent)
    for _ in range(OVERRIDES_PER_DIAGRAM):
        overrides = {rng.choice(keys): rng.choice(TOKENS + ["1", "2*pi", "-0.5"])
                     for _ in range(rng.randint(1, 2))}
        check_outcome(source, files, overrides, f"--- {source.name} with --set {overrides}")


# Inputs that crashed the loader before (each fixed in src/beltsync/diagram/), as
# mutations of the DC-motor example: (old text, new text).
DC_MOTOR = ROOT / "diagrams" / "examples" / "dc_motor.yaml"
HOSTILE = [
    ("J: 0.01", "J: 0.01\x01"),                        # PyYAML's reader: control character
    ("J: 0.01", "J: !!float abc"),                     # standard tags whose constructors
    ("J: 0.01", "J: !!bool maybe"),                    # fail with plain Python errors
    ("J: 0.01", "J: !!timestamp 2001-13-45"),
    ("J: 0.01", "J: !!seq {a: 1}"),
    ("J: 0.01", "J: " + "[" * 1200 + "]" * 1200),      # nesting beyond the recursion
    #                                                    limit (no line: PyYAML gives none)
    ("J: 0.01", "J: " + "1" + " + 1" * 900),           # an expression nested as deeply
    ("A: [[-b/J, K/J]", "A: [[-1e999, K/J]"),          # numpy prints the matrix on 2 lines
]


@pytest.mark.parametrize("old, new", HOSTILE, ids=range(len(HOSTILE)))
def test_hostile_inputs_fail_cleanly(tmp_path, old, new):
    original = DC_MOTOR.read_text()
    assert old in original
    path = tmp_path / DC_MOTOR.name
    path.write_text(original.replace(old, new, 1))
    line = original[:original.index(old)].count("\n") + 1
    with pytest.raises(BeltsyncError) as info:
        load_model(path)
    message = str(info.value)
    assert "\n" not in message
    if "nested too deeply" in message and "expression" not in message:
        assert message.startswith(f"{path}: YAML nested too deeply"), message
    else:
        assert message.startswith(f"{path}:{line}:"), message


def test_values_passed_into_composites_are_blamed_where_written(tmp_path):
    engagement = (ROOT / "diagrams" / "engagement.yaml").read_text()
    path = tmp_path / "engagement.yaml"

    def first_error(old, new):
        assert old in engagement
        path.write_text(engagement.replace(old, new, 1))
        with pytest.raises(BeltsyncError) as info:
            load_model(path)
        return str(info.value)

    def line_of(text):
        return engagement[:engagement.index(text)].count("\n") + 1
    # a misspelt name passed to a composite is an unknown name at the use site, not a
    # word that fails inside blocks/moving_belt.yaml
    message = first_error("speed: v_belt}", "speed: v_blet}")
    assert message.startswith(f"{path}:{line_of('belt: {type: moving_belt')}: "
                              "blocks.belt.speed: expression 'v_blet': unknown name"), message
    # a value out of its domain, passed down two levels (diagram -> guidance -> startup
    # ramp), is reported where the diagram passes it, naming the block that refused it
    message = first_error("v_Pe: v_Pe}", "v_Pe: -1}")
    assert message.startswith(f"{path}:{line_of('guidance: {type: guidance')}: "
                              "blocks.guidance.v_Pe: block 'startup': parameter 'v_Pe' "
                              "must be positive"), message
    assert "blocks/guidance.yaml:" in message       # and where it was used
    # a word given as the seed: refused at the diagram's seed key, before any composite
    message = first_error("seed: 1\n", "seed: x\n")
    assert message.startswith(f"{path}:{line_of('seed: 1')}: seed: expected a whole "
                              "number 0 <= seed < 2**53, got 'x'"), message
    # a word given where a composite takes a number: blamed where the word was written
    message = first_error("v_belt: 0.5", "v_belt: x")
    assert message.startswith(f"{path}:{line_of('v_belt: 0.5')}: parameters.v_belt: 'x' is "
                              "a word, but parameter 'speed' of composite 'moving_belt'"), \
        message
