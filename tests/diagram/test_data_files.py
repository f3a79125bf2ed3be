"""Relative ``file`` names of blocks (``from_data``) are taken from the folder of the
YAML file that writes them, not from the working folder: a diagram reads the same data
wherever it is run from."""

from __future__ import annotations

import json
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_cli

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


def test_an_absolute_file_outside_is_refused_unless_its_folder_is_allowed(tmp_path,
                                                                         monkeypatch):
    series = write(tmp_path / "data" / "s.csv", SERIES)
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", f"file: {series}"))
    monkeypatch.chdir(tmp_path / "model")
    with pytest.raises(DiagramError, match=r"d\.yaml:3: blocks\.src\.file: data file .* "
                       r"is outside the folder .*--allow-path"):
        load_model(diagram)
    model = load_model(diagram, allow_paths=[tmp_path / "data"])
    result = simulate(model, engine="python")
    assert result["src.y"].tolist() == pytest.approx(expected(result.time), abs=1e-15)
    # the API and the command take the same permission
    assert beltsync.load(diagram, allow_paths=[tmp_path / "data"]).name == "from_file"


SECRET = "daemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin-and-a-long-tail-of-secrets\n"


@pytest.mark.parametrize("name", ["../secret.csv", "../../x/../secret.csv",
                                  "sub/../../secret.csv", "link.csv"])
def test_a_name_leading_out_of_the_folder_is_refused(tmp_path, name):
    """issue 25, item 2: ``../`` and symbolic links out of the diagram's folder are
    refused before anything is read; the refusal shows none of the file."""
    write(tmp_path / "secret.csv", SECRET)
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "link.csv").symlink_to(tmp_path / "secret.csv")
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", f"file: {name!r}"))
    with pytest.raises(DiagramError, match="is outside the folder") as error:
        load_model(diagram)
    assert "daemon" not in str(error.value) and "\n" not in str(error.value)


def test_a_set_file_outside_the_working_folder_is_refused(tmp_path, monkeypatch):
    write(tmp_path / "secret.csv", SECRET)
    diagram = write(tmp_path / "model" / "d.yaml", DIAGRAM)
    write(tmp_path / "model" / "series.csv", SERIES)
    monkeypatch.chdir(tmp_path / "model")
    with pytest.raises(DiagramError, match=r"--set: src\.file: data file .* outside"):
        load_model(diagram, {"src.file": "../secret.csv"})
    assert load_model(diagram, {"src.file": "series.csv"}).name == "from_file"


def test_a_file_that_is_not_numbers_is_named_without_its_content(tmp_path):
    """issue 25, item 2: the error quoted the file's first line; now one short token."""
    write(tmp_path / "model" / "series.csv", "time,y\n" + SECRET.strip() + ",1\n")
    diagram = write(tmp_path / "model" / "d.yaml", DIAGRAM)
    with pytest.raises(DiagramError, match=r"line 2, column 1: 'daemon:x:1:1:daemon:/usr"
                       r"'\.\.\. is not a number") as error:
        load_model(diagram)
    assert "nologin" not in str(error.value)


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_a_device_is_refused_before_reading(tmp_path):
    """issue 25, item 1: /dev/zero was read to 4 GB; only regular files are read."""
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "zero.csv").symlink_to("/dev/zero")
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", "file: zero.csv"))
    started = time.perf_counter()
    with pytest.raises(DiagramError, match="is outside the folder"):
        load_model(diagram)                  # the link leads out of the folder
    with pytest.raises(DiagramError, match="is not a regular file"):
        load_model(diagram, allow_paths=["/dev"])
    assert time.perf_counter() - started < 5.0   # nothing read (it took 16 s)


def test_a_file_over_the_size_limit_is_refused_before_reading(tmp_path, monkeypatch):
    import beltsync.primitives.data as data
    monkeypatch.setattr(data, "MAX_DATA_FILE_BYTES", 100)
    write(tmp_path / "model" / "series.csv", SERIES + "3,1\n" * 30)
    diagram = write(tmp_path / "model" / "d.yaml", DIAGRAM)
    with pytest.raises(DiagramError, match=r"\d+ bytes is over the limit of 100 bytes"):
        load_model(diagram)


@pytest.mark.parametrize("content, message", [
    (b"PK\x03\x04truncated", "a damaged NPZ archive"),
    (None, "is not an NPZ archive"),                       # an .npy named .npz
    (b"\x00\xff\xfe", "is not an NPZ archive"),
])
def test_a_damaged_npz_is_one_line(tmp_path, content, message):
    """issue 25, item 5: a truncated NPZ exited 70 (BadZipFile), an .npy named .npz
    70 (TypeError)."""
    path = tmp_path / "model" / "series.npz"
    path.parent.mkdir()
    if content is None:
        np.save(tmp_path / "model" / "a.npy", np.arange(4.0))
        (tmp_path / "model" / "a.npy").rename(path)
    else:
        path.write_bytes(content)
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", "file: series.npz"))
    with pytest.raises(DiagramError, match=message):
        load_model(diagram)


def test_a_truncated_npz_from_savez_is_one_line(tmp_path):
    path = tmp_path / "model" / "series.npz"
    path.parent.mkdir()
    np.savez(path, timepts=np.arange(100.0), values=np.arange(100.0))
    path.write_bytes(path.read_bytes()[:300])
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", "file: series.npz"))
    status, out, err = run_cli("check", diagram)
    assert status == 2 and out == "" and err.count("\n") == 1
    assert "NPZ" in err


def test_a_npz_of_text_arrays_is_refused_without_them(tmp_path):
    path = tmp_path / "model" / "series.npz"
    path.parent.mkdir()
    np.savez(path, timepts=np.array(["daemon", "root"]), values=np.array([1.0, 2.0]))
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", "file: series.npz"))
    with pytest.raises(DiagramError, match="array 'timepts' holds str") as error:
        load_model(diagram)
    assert "daemon" not in str(error.value)


def test_the_command_takes_allow_path(tmp_path):
    series = write(tmp_path / "data" / "s.csv", SERIES)
    diagram = write(tmp_path / "model" / "d.yaml",
                    DIAGRAM.replace("file: series.csv", f"file: {series}"))
    status, out, err = run_cli("simulate", diagram, "--engine", "python", "--json")
    assert status == 2 and out == "" and err.count("\n") == 1
    assert "is outside the folder" in err and "--allow-path" in err
    status, out, err = run_cli("simulate", diagram, "--engine", "python", "--json",
                               "--allow-path", tmp_path / "data")
    assert status == 0, err
    metrics = json.loads(out)["metrics"]["src.y"]
    assert (metrics["final"], metrics["min"], metrics["max"]) == (1.0, 0.0, 2.0)
    status, out, err = run_cli("check", diagram, "--allow-path", tmp_path / "nope")
    assert status == 2 and "--allow-path" in err and err.count("\n") == 1
