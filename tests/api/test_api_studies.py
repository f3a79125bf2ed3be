"""Studies from Python and the command line: names are names, packaged studies by
name, the sweep section passed through, the study schema agrees with the loader."""

import json

import pytest
import yaml

import beltsync
from beltsync.resources import data_folder

from api_helpers import ROOT, cli

STUDY = """\
study: {name}
title: A small study
runs:
  - name: nominal
    diagram: {diagram}
include: [metrics]
"""


def _study(tmp_path, name="small", extra=""):
    path = tmp_path / "s.yaml"
    diagram = data_folder("diagrams") / "examples" / "dc_motor.yaml"
    path.write_text(STUDY.format(name=name, diagram=diagram) + extra)
    return path


@pytest.mark.parametrize("name", ["/abs/path", "../../x", "a/b", "x.pdf", "'1abc'"])
def test_a_study_name_that_is_not_a_name_is_refused(tmp_path, name):
    path = _study(tmp_path, name)
    with pytest.raises(beltsync.DiagramError) as caught:
        beltsync.load_study(path)
    assert str(caught.value).startswith(f"{path}:1: study: expected a name")
    status, out, err = cli("report", path, "-o", tmp_path / "r.pdf", "--quiet")
    assert status == 2 and out == "" and err == f"beltsync: {caught.value}\n"
    assert not (tmp_path / "r.pdf").exists() and not list(tmp_path.glob("**/*.pdf"))


def test_the_sweep_section_is_passed_through(tmp_path):
    sweep = "sweep:\n  param: v_max\n  values: [12, 24]\n"
    study = beltsync.load_study(_study(tmp_path, extra=sweep))
    assert dict(study.sweep) == {"param": "v_max", "values": [12, 24]}
    assert beltsync.load_study(_study(tmp_path)).sweep is None


def test_packaged_studies_by_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert beltsync.load_study("dc_motor").name == "dc_motor_study"
    assert beltsync.load_study().file == str(data_folder("studies") / "paper.yaml")
    with pytest.raises(beltsync.DiagramError, match="no study file 'nope'"):
        beltsync.load_study("nope")


def test_a_report_from_python(tmp_path):
    pdf, pages = beltsync.make_report(_study(tmp_path), tmp_path / "small.pdf")
    assert pdf.read_bytes()[:5] == b"%PDF-" and pages >= 1
    with pytest.raises(beltsync.DiagramError, match=r"^-o x.png: expected a .pdf file"):
        beltsync.make_report("dc_motor", "x.png")


# -- the study schema ---------------------------------------------------------------------
def _schema():
    jsonschema = pytest.importorskip("jsonschema")
    from beltsync.schemas import json_schema
    return jsonschema, json_schema("study")


def test_every_shipped_study_fits_the_schema():
    jsonschema, schema = _schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    from beltsync.diagram.spec import file_kind
    for path in sorted((ROOT / "studies").glob("*.yaml")):
        if file_kind(path) != "study":       # a tuning study (tune:), docs/tuning.md
            continue
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)


@pytest.mark.parametrize("change, field", [
    ("study: ../x", "study"),
    ("bogus: 1", "bogus"),
    ("include: []", "include"),
    ("include: [nonsense]", "include[0]"),
    ("runs: {name: x}", "runs"),
])
def test_shapes_the_loader_refuses_fail_the_schema(tmp_path, change, field):
    jsonschema, schema = _schema()
    key = change.split(":")[0]
    text = STUDY.format(name="small", diagram=data_folder("diagrams") / "examples" /
                        "dc_motor.yaml")
    lines = [line for line in text.splitlines() if not line.startswith(f"{key}:")]
    if key == "runs":
        lines = [line for line in lines if not line.startswith("  ")]
    path = tmp_path / "s.yaml"
    path.write_text("\n".join(lines + [change]) + "\n")
    with pytest.raises(beltsync.DiagramError) as caught:
        beltsync.load_study(path)
    assert f": {field}:" in str(caught.value)
    assert not jsonschema.Draft202012Validator(schema).is_valid(
        yaml.safe_load(path.read_text()))


def test_the_shipped_schema_files_are_the_generated_ones():
    from beltsync.schemas import KINDS, json_schema, schema_file
    for kind in KINDS:
        try:
            schema = json_schema(kind)
        except ImportError:        # that kind's generator is not in this checkout
            continue
        assert json.loads(schema_file(kind).read_text()) == schema, (
            f"run python -m beltsync.schemas to refresh {schema_file(kind).name}")


def test_schema_command():
    status, out, err = cli("schema", "study")
    assert status == 0 and json.loads(out)["title"] == "beltsync study file"
    status, out, err = cli("schema", "nonsense")
    assert status == 2 and err.count("\n") == 1
