"""Relative ``file`` names of blocks (``from_data``) are taken from the folder of the
YAML file that writes them, not from the working folder: a diagram reads the same data
wherever it is run from."""

from __future__ import annotations

import json
import textwrap

import pytest

import beltsync
from beltsync.cli import main
from beltsync.diagram.resolve import load_model
from beltsync.errors import DiagramError
from beltsync.sim.run import simulate

#: A series by hand: y = 2 t on [0, 1], then y = 2 - (t - 1) on [1, 2] (linear
#: interpolation between these rows gives those lines exactly up to round-off)
SERIES = "time,y\n0,0\n1,2\n2,1\n"
#: The other file of the same name, in the working folder: a run that read it would
#: give y = -5 throughout
DECOY = "time,y\n0,-5\n2,-5\n"

DIAGRAM = """
    diagram: from_file
    blocks:
      src: {type: from_data, file: series.csv}
      k: {type: gain, K: 1}
    wires: [src.y -> k.u]
    solver: {method: ode1, step: 0.25, stop_time: 2}
    log: [src.y]
    """


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text).lstrip())
    return path


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """A diagram in tmp/model/ with its series.csv, and the working folder tmp/work/
    holding a decoy series.csv."""
    diagram = write(tmp_path / "model" / "d.yaml", DIAGRAM)
    write(tmp_path / "model" / "series.csv", SERIES)
    write(tmp_path / "work" / "series.csv", DECOY)
    monkeypatch.chdir(tmp_path / "work")
    return diagram


def expected(t):
    """The series of SERIES at times `t` (s), by hand."""
    return [2 * x if x <= 1 else 2 - (x - 1) for x in t]


def test_a_relative_file_is_read_from_the_diagrams_folder(elsewhere):
    model = load_model("../model/d.yaml")
    result = simulate(model, engine="python")
    # interpolation of three rows: exact up to one rounding of (t - t_j) / (t_j+1 - t_j)
    assert result["src.y"].tolist() == pytest.approx(expected(result.time), abs=1e-15)


def test_the_command_reads_it_there_too(elsewhere, capsys):
    assert main(["simulate", "../model/d.yaml", "--engine", "python", "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out)["metrics"]["src.y"]
    # SERIES ends at 1 and peaks at 2; the decoy is -5 throughout
    assert (metrics["final"], metrics["min"], metrics["max"]) == (1.0, 0.0, 2.0)


def test_a_composites_file_is_read_from_the_composites_folder(tmp_path, monkeypatch):
    write(tmp_path / "lib" / "feeder.yaml", """
        block: feeder
        blocks:
          src: {type: from_data, file: data/series.csv}
        outputs:
          y: src.y
        """)
    write(tmp_path / "lib" / "data" / "series.csv", SERIES)
    diagram = write(tmp_path / "model" / "d.yaml", """
        diagram: uses_feeder
        blocks:
          feed: {type: feeder}
          k: {type: gain, K: 1}
        wires: [feed.y -> k.u]
        solver: {method: ode1, step: 0.25, stop_time: 2}
        log: [k.y]
        """)
    write(tmp_path / "model" / "data" / "series.csv", DECOY)     # the using file's
    monkeypatch.chdir(tmp_path)
    model = load_model(diagram, library=[tmp_path / "lib"])
    result = simulate(model, engine="python")
    assert result["k.y"].tolist() == pytest.approx(expected(result.time), abs=1e-15)


def test_a_missing_file_is_named_with_the_folder_it_was_looked_for_in(tmp_path,
                                                                      monkeypatch):
    diagram = write(tmp_path / "model" / "d.yaml", DIAGRAM)
    write(tmp_path / "series.csv", SERIES)            # in the working folder: not used
    monkeypatch.chdir(tmp_path)
    with pytest.raises(DiagramError, match=r"d\.yaml:3: blocks\.src\.file: .*"
                       + str(tmp_path / "model" / "series.csv").replace(".", r"\.")
                       + r".*cannot read it"):
        load_model(diagram)


def test_a_diagram_given_as_text_reads_from_the_working_folder(tmp_path, monkeypatch):
    write(tmp_path / "series.csv", SERIES)
    monkeypatch.chdir(tmp_path)
    model = beltsync.load(textwrap.dedent(DIAGRAM).lstrip())
    result = model.simulate(engine="python")
    assert result["src.y"].tolist() == pytest.approx(expected(result.time), abs=1e-15)


def test_an_absolute_file_is_used_as_written(tmp_path, monkeypatch):
    series = write(tmp_path / "data" / "s.csv", SERIES)
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", f"file: {series}"))
    monkeypatch.chdir(tmp_path / "model")
    result = simulate(load_model(diagram), engine="python")
    assert result["src.y"].tolist() == pytest.approx(expected(result.time), abs=1e-15)
