"""The toolbox's extension points (beltsync.extensions), on extensions of the test's own
and on the paper's application, which adds itself through them only.

Each test isolates what it adds (the added objects and the loaded entry points are
reset around it), so nothing leaks into the other tests of the worker.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import pytest
from cli_run import run_cli

from beltsync import extensions
from beltsync.errors import DiagramError

ROOT = Path(__file__).resolve().parents[1]
DC_MOTOR = ROOT / "diagrams" / "examples" / "dc_motor.yaml"


@pytest.fixture
def isolated(monkeypatch):
    """Extension points as if freshly started: nothing added, entry points read again."""
    monkeypatch.setattr(extensions, "_ADDED", {})
    monkeypatch.setattr(extensions, "_LOADED", {})
    return monkeypatch


def test_the_application_is_found_through_the_distributions_entry_points():
    """What pyproject.toml declares for beltsync_assembly_line, each loaded from it."""
    assert sorted(extensions.entries("beltsync.commands")) == ["capture", "reproduce"]
    assert sorted(extensions.entries("beltsync.studies")) == ["guidance", "paper"]
    assert sorted(extensions.entries("beltsync.sweep_values")) == ["scenarios"]
    assert sorted(extensions.entries("beltsync.result_files")) == ["engagement"]
    assert sorted(extensions.entries("beltsync.bench")) == ["engagement"]
    for group in extensions.GROUPS:          # each from the application's modules
        for point in importlib.metadata.entry_points(group=group):
            assert point.value.startswith("beltsync_assembly_line."), point
    from beltsync.primitives.registry import get_type
    assert get_type("two_link_arm").__module__ == "beltsync_assembly_line.blocks.arm"
    points = importlib.metadata.entry_points(group="beltsync.blocks")
    assert [p.value for p in points if p.dist.name == "beltsync"] == [
        "beltsync_assembly_line.blocks"]


def test_an_unknown_group_is_refused():
    with pytest.raises(ValueError, match="no extension point 'beltsync.nothing'"):
        extensions.entries("beltsync.nothing")
    with pytest.raises(ValueError, match="no extension point"):
        extensions.add("beltsync.nothing", "x", object())


class _Broken:
    """An entry point whose module does not import."""

    name, value, group = "broken", "no_such_module_of_beltsync:thing", "beltsync.commands"

    def load(self):
        raise ModuleNotFoundError("No module named 'no_such_module_of_beltsync'")


def test_an_entry_point_that_does_not_load_is_one_line_and_exit_2(isolated):
    isolated.setattr(extensions.importlib.metadata, "entry_points",
                     lambda group: [_Broken()] if group == "beltsync.commands" else [])
    with pytest.raises(extensions.ExtensionError) as caught:
        extensions.entries("beltsync.commands")
    text = str(caught.value)
    assert "\n" not in text and "'broken'" in text and "beltsync.commands" in text
    status, out, err = run_cli("blocks")
    assert status == 2 and out == "" and len(err.splitlines()) == 1
    assert err.startswith("beltsync: extension 'broken'")


class _Hello:
    """A command of the test's own: ``beltsync hello``."""

    @staticmethod
    def add_command(subparsers):
        parser = subparsers.add_parser("hello", help="say hello")
        parser.set_defaults(run=lambda args: print("hello from an extension") or 0)


def test_a_programs_own_command_is_added_beside_the_toolboxs(isolated):
    extensions.add("beltsync.commands", "hello", _Hello)
    status, out, err = run_cli("hello")
    assert (status, out, err) == (0, "hello from an extension\n", "")
    status, out, _ = run_cli("--help")
    assert status == 0 and "hello" in out and "reproduce" in out


def _note_extension():
    """A study key ``note:`` (a text) with a section 'note' after 'parameters'."""
    from beltsync.report.extensions import Section, StudyExtension

    def parse(value, base, file, study_name):
        if not isinstance(value, str):
            raise DiagramError("expected a text", file=file, field="note")
        return value.strip()

    def write(doc, outcome):
        doc.paragraph(outcome.study.extensions["note"])

    return StudyExtension(key="note", parse=parse, schema=lambda: {"type": "string"},
                          sections=(Section("note", write, 45),))


def _study(tmp_path, text: str) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(f"study: s\ntitle: t\nruns:\n  - {{name: a, diagram: {DC_MOTOR}}}\n"
                    + text)
    return path


def test_a_study_extension_adds_a_key_and_a_section_in_its_place(isolated, tmp_path):
    from beltsync.report.study import load_study, sections
    from beltsync.report.study_schema import study_schema
    extensions.add("beltsync.studies", "note", _note_extension())
    study = load_study(_study(tmp_path, "note: read this first\n"
                                        "include: [metrics, note, parameters]\n"))
    assert study.extensions["note"] == "read this first"
    assert study.include == ("parameters", "note", "metrics")      # the report's order
    assert list(sections())[:5] == ["diagram", "composites", "table1", "table2",
                                    "parameters"]
    assert study_schema()["properties"]["note"] == {"type": "string"}
    assert "note" in study_schema()["properties"]["include"]["items"]["enum"]
    with pytest.raises(DiagramError) as caught:          # the section without its key
        load_study(_study(tmp_path, "include: [note]\n"))
    assert "section 'note' needs 'note:'" in str(caught.value)
    with pytest.raises(DiagramError) as caught:          # its own check, at its line
        load_study(_study(tmp_path, "note: [1, 2]\ninclude: [note]\n"))
    assert str(caught.value).endswith(":5: note: expected a text")


def test_without_the_applications_study_keys_the_toolbox_reads_its_own(isolated,
                                                                         tmp_path):
    """The toolbox alone (no study extensions): a study of its own loads, the paper's
    key is an unknown key, one line."""
    from beltsync.report.study import load_study
    isolated.setattr(extensions.importlib.metadata, "entry_points", lambda group: [])
    assert load_study(ROOT / "studies" / "dc_motor.yaml").extensions == {}
    with pytest.raises(DiagramError) as caught:
        load_study(ROOT / "studies" / "paper.yaml")
    assert "unknown key 'paper'" in str(caught.value)


def test_a_sweep_value_source_gives_a_grids_values(isolated):
    from beltsync.diagram.yamlio import LineDict
    from beltsync.sweep.values import ValueSource, grid_values, value_forms

    def powers(spec, file, base, where):
        return tuple(float(2 ** k) for k in range(spec["powers_of_two"]))

    source = ValueSource(powers, {"type": "object"}, "{powers_of_two: N}")
    extensions.add("beltsync.sweep_values", "powers_of_two", source)
    spec = LineDict({"powers_of_two": 4})
    assert grid_values(spec, "s.yaml", Path("."), "sweep.grid.k") == (1.0, 2.0, 4.0, 8.0)
    assert value_forms().endswith(", {scenarios: FILE} or {powers_of_two: N}") or \
        value_forms().endswith(", {powers_of_two: N} or {scenarios: FILE}")


def test_the_bench_says_when_no_kernel_is_installed(isolated):
    from beltsync.bench.run import fused_kernel
    from beltsync.errors import BeltsyncError
    isolated.setattr(extensions.importlib.metadata, "entry_points", lambda group: [])
    with pytest.raises(BeltsyncError, match="no hand-fused kernel for the case "
                                            "'engagement'"):
        fused_kernel(None)


def test_a_choice_without_a_diagram_names_the_keys_that_give_one(isolated, tmp_path):
    """A ``choices:`` entry's ``param:`` needs a diagram: from ``diagram:``, a study
    extension that gives a default one (the paper's ``paper:``), or ``runs:``."""
    from beltsync.report.study import load_study
    path = tmp_path / "study.yaml"
    path.write_text("study: s\ntitle: t\nchoices:\n  - {choice: c, param: x, why: w}\n"
                    "include: [choices]\n")
    with pytest.raises(DiagramError) as caught:
        load_study(path)
    assert str(caught.value).endswith(
        ":4: choices[0].param: 'param:' needs a diagram: give 'diagram:', 'paper:' or "
        "'runs:'")
    isolated.setattr(extensions.importlib.metadata, "entry_points", lambda group: [])
    isolated.setattr(extensions, "_LOADED", {})          # read again: none installed
    with pytest.raises(DiagramError) as caught:
        load_study(path)
    assert str(caught.value).endswith("'param:' needs a diagram: give 'diagram:' or "
                                      "'runs:'")
