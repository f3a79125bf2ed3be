"""``--allow-path`` of the commands that run studies (``report``, ``reproduce``,
``capture``): a data file outside its diagram's folder is refused with the one line
every command gives (exit 2, nothing written), and allowed with ``--allow-path DIR``,
also in the worker processes a command starts."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from cli_run import run_cli

ROOT = Path(__file__).resolve().parents[1]


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text).lstrip())
    return path


@pytest.fixture
def place(tmp_path):
    """tmp/data/series.csv, and tmp/model/d.yaml reading it as ../data/series.csv."""
    write(tmp_path / "data" / "series.csv", "time,value\n0,0\n1,1\n2,4\n")
    diagram = write(tmp_path / "model" / "d.yaml", """
        diagram: from_file
        parameters: {seed: 1}
        blocks:
          src: {type: from_data, file: ../data/series.csv}
          k: {type: gain, K: 2}
        wires: [src.y -> k.u]
        solver: {method: ode1, step: 0.25, stop_time: 2}
        log: {y: k.y}
        """)
    return tmp_path, diagram


def _outside(err: str, diagram: Path, line: int) -> bool:
    return (err.count("\n") == 1 and "Traceback" not in err
            and err.startswith(f"beltsync: {diagram}:{line}: blocks.src.file: data file "
                               "'../data/series.csv' is outside the folder "
                               f"{diagram.parent} of the file that names it")
            and err.rstrip().endswith("allow its folder with --allow-path DIR (the API: "
                                      "allow_paths=[DIR])"))


def test_report_refuses_and_allows(place):
    tmp_path, diagram = place
    study = write(tmp_path / "model" / "study.yaml", """
        study: outside
        title: a diagram reading a data file outside its folder
        runs:
          - name: a
            diagram: d.yaml
        include: [diagram, signals]
        """)
    pdf = tmp_path / "r.pdf"
    status, out, err = run_cli("report", study, "-o", pdf, "--quiet")
    assert status == 2 and _outside(err, diagram, 4), err
    assert not pdf.exists()
    status, out, err = run_cli("report", study, "-o", pdf, "--quiet", "--allow-path",
                               tmp_path / "data")
    assert status == 0 and err == "", err
    assert pdf.stat().st_size > 0
    # the allowance was for that command only
    assert os.environ.get("BELTSYNC_ALLOWED_FOLDERS") is None
    status, out, err = run_cli("report", study, "-o", tmp_path / "again.pdf", "--quiet")
    assert status == 2 and _outside(err, diagram, 4), err


def test_reproduce_refuses_and_allows(place):
    tmp_path, diagram = place
    scenarios = write(tmp_path / "model" / "scenarios.yaml", """
        scenarios: outside
        diagram: d.yaml
        seed: 1
        configurations:
          - conf: 1
            parameters: {}
        """)
    status, out, err = run_cli("reproduce", "--scenarios", scenarios, "--seeds", 0,
                               "--out", tmp_path / "out")
    assert status == 2 and _outside(err, diagram, 4), err
    assert not (tmp_path / "out" / "reproduce.json").exists()
    # allowed, the data file is read and the next check speaks: this diagram is no
    # engagement (Table 3 is measured on the engagement's logged signals)
    status, out, err = run_cli("reproduce", "--scenarios", scenarios, "--seeds", 0,
                               "--allow-path", tmp_path / "data")
    assert status == 2 and err == (
        f"beltsync: {diagram}: log: reproduce measures Table 3 on the logged signals "
        "theta, theta_dot, tip_speed, range; the diagram does not log theta, theta_dot, "
        "tip_speed, range\n"), err


def test_capture_refuses_and_allows(tmp_path):
    """A capture map over a copy of the engagement that reads a data file outside its
    folder: refused at load; allowed, its sweeps carry the folder to their workers
    (local processes or Dask: ``SweepSpec.allow_paths``)."""
    pytest.importorskip("pyarrow")
    pytest.importorskip("tqdm")
    from beltsync_assembly_line import api
    write(tmp_path / "data" / "series.csv", "time,value\n0,0\n1,1\n")
    text = (ROOT / "diagrams" / "engagement.yaml").read_text()
    assert text.count("\nblocks:\n") == 1
    text = text.replace("\nblocks:\n", "\nblocks:\n  extra: {type: from_data, file: "
                        "../../data/series.csv}\n")
    diagram = write(tmp_path / "capture" / "eng" / "engagement.yaml", text)
    line = text.splitlines().index("  extra: {type: from_data, file: "
                                   "../../data/series.csv}") + 1
    write(tmp_path / "capture" / "map.yaml", """
        study: outside_map
        sweep:
          diagram:
            lhg: eng/engagement.yaml
            soft:
              file: eng/engagement.yaml
              blocks: {guidance: {type: guidance_soft, catch_range: catch_tolerance}}
          grid:
            v_Pe: [3.0]
            v_belt: [1.0]
            y_P0: [-0.5, 0.5]
            x_P0: [-0.5, 0.5]
          seeds: [1]
          metrics: [table3, engagement]
        """)
    study = write(tmp_path / "capture" / "study.yaml", """
        study: outside_capture
        guidance:
          capture:
            maps: [map.yaml]
            out: out
        """)
    status, out, err = run_cli("capture", study, "--quiet")
    assert status == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert (f"{diagram}:{line}: blocks.extra.file: data file '../../data/series.csv' "
            f"is outside the folder {diagram.parent}") in err
    assert "allow its folder with --allow-path DIR" in err
    assert not (tmp_path / "capture" / "out").exists()
    loaded = api.load_capture(study, allow_paths=[tmp_path / "data"])
    assert loaded.map_sweeps[0].allow_paths == ((tmp_path / "data").resolve(),)
    assert os.environ.get("BELTSYNC_ALLOWED_FOLDERS") is None


def test_tune_refuses_and_allows(place):
    tmp_path, diagram = place
    study = write(tmp_path / "model" / "tuning.yaml", """
        tune: outside
        diagram: d.yaml
        parameters: {k.K: {initial: 2, lower: 0.5, upper: 4}}
        objective: {integral: energy, signal: y}
        optimizer: {method: powell, max_evaluations: 4, engine: python}
        """)
    out = tmp_path / "out"
    status, _, err = run_cli("tune", study, "--out", out, "--quiet")
    assert status == 2 and "Traceback" not in err and err.count("\n") == 1, err
    assert "data file '../data/series.csv' is outside the folder" in err
    assert not out.exists()
    status, text, err = run_cli("tune", study, "--out", out, "--json", "--allow-path",
                                tmp_path / "data")
    assert status == 0, err
    import json
    data = json.loads(text)              # the energy of k times the series: less for less k
    assert data["parameters"]["k.K"] < 2 and data["objective"] < data["initial"]["objective"]
    assert (out / "responses.png").is_file()


def test_a_bad_allow_path_is_one_line(tmp_path):
    status, out, err = run_cli("report", "dc_motor", "-o", tmp_path / "x.pdf", "--quiet",
                               "--allow-path", tmp_path / "nosuch")
    assert status == 2 and err == f"beltsync: --allow-path {tmp_path / 'nosuch'}: not a " \
                                  "folder\n", err
    assert not (tmp_path / "x.pdf").exists()


def test_the_allowance_reaches_the_processes_started_meanwhile(place):
    """The worker processes a command starts (a report's engagements, a capture's
    local pool or LocalCluster) load the diagram with the command's folders."""
    from beltsync.diagram.datafiles import allowing
    tmp_path, diagram = place
    code = ("import sys; from beltsync.diagram.resolve import load_model; "
            "print(float(load_model(sys.argv[1]).params['seed']))")
    run = [sys.executable, "-c", code, str(diagram)]
    refused = subprocess.run(run, capture_output=True, text=True, timeout=120)
    assert refused.returncode != 0 and "is outside the folder" in refused.stderr
    with allowing([tmp_path / "data"]):
        allowed = subprocess.run(run, capture_output=True, text=True, timeout=120)
    assert allowed.returncode == 0 and allowed.stdout == "1.0\n", allowed.stderr
