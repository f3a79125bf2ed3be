"""``beltsync view`` and ``beltsync serve`` on the command line: what they write and
print, their exit statuses, and each kind of bad input as one line with status 2."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

from cli_run import run_cli

DATA = Path(__file__).parent / "data"      # the test diagram and its composites

BLOW_UP = ("diagram: blow_up\nblocks:\n  i: {type: integrator, initial: 1}\n"
           "  m: {type: math_function, function: square}\n"
           "wires: [i.y -> m.u, m.y -> i.u]\n"
           "solver: {method: ode4, step: 0.01, stop_time: 2}\nlog: [i.y]\n")


def one_line(err: str) -> str:
    assert err.endswith("\n") and err.count("\n") == 1, repr(err)
    return err


def test_view_writes_the_page(tmp_path):
    out = tmp_path / "sub" / "loop.html"
    status, stdout, err = run_cli("view", DATA / "view_loop.yaml", "--engine", "python",
                                  "--set", "target=2", "-o", out)
    assert (status, err) == (0, "")
    assert stdout == f"wrote {out}: reached the stop time t = 2 s\n"
    page = out.read_text()
    assert page.startswith("<!DOCTYPE html>") and "view_loop" in page
    assert "<th>target</th><td>2</td>" in page            # the override was applied


def test_view_of_a_run_in_trouble_writes_it_and_exits_3(tmp_path):
    path = tmp_path / "blow_up.yaml"
    path.write_text(BLOW_UP)
    out = tmp_path / "blow_up.html"
    status, stdout, err = run_cli("view", path, "--engine", "python", "-o", out)
    assert status == 3
    assert one_line(err).startswith(f"beltsync: {path}: the run ended with nonfinite")
    assert out.exists() and '"trouble":true' in out.read_text()


@pytest.mark.parametrize("argv, message", [
    (["view", "{dir}/view_loop.yaml", "-o", "{tmp}/v.png"], "-o {tmp}/v.png: expected an "
     ".html file"),
    (["view", "{tmp}/bad.yaml", "-o", "{tmp}/v.html"], "{tmp}/bad.yaml:3: parameters.k:"),
    (["view", "{tmp}/missing.yaml", "-o", "{tmp}/v.html"], "{tmp}/missing.yaml"),
    (["view", "{dir}/view_loop.yaml", "--set", "k", "-o", "{tmp}/v.html"], "--set 'k'"),
    (["serve", "{dir}/view_loop.yaml", "--host", "0.0.0.0"], "--host '0.0.0.0': beltsync "
     "serve answers this computer only"),
    (["serve", "{dir}/view_loop.yaml", "--host", "example.com"], "--host 'example.com'"),
    (["serve", "{dir}/view_loop.yaml", "--port", "70000"], "--port 70000: expected"),
    (["serve", "{tmp}/missing.yaml"], "{tmp}/missing.yaml: no such file"),
])
def test_bad_input_is_one_line_and_status_2(tmp_path, argv, message):
    (tmp_path / "bad.yaml").write_text("diagram: bad\nparameters:\n  k: no_such + 1\n"
                                       "blocks:\n  c: {type: constant, value: k}\n")
    fill = {"dir": DATA, "tmp": tmp_path}
    status, stdout, err = run_cli(*[a.format(**fill) for a in argv])
    assert status == 2 and stdout == ""
    assert one_line(err).startswith("beltsync: ") and message.format(**fill) in err
    assert not (tmp_path / "v.html").exists() and not (tmp_path / "v.png").exists()


def _interruptible() -> None:
    """The server's process as a shell starts it: SIGINT delivered and not ignored.
    A test process may have it blocked or ignored after earlier tests in the same
    worker (a Dask cluster's threads, a process pool's workers), and a child inherits
    both; the server would then never see the Ctrl-C this test sends."""
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_serve_serves_until_interrupted(tmp_path):
    for name in ("view_loop.yaml", "view_plant.yaml", "view_actuator.yaml"):
        shutil.copy(DATA / name, tmp_path / name)
    env = {**os.environ, "MPLBACKEND": "Agg"}
    process = subprocess.Popen(
        [sys.executable, "-m", "beltsync.cli", "serve", "view_loop.yaml", "--port", "0",
         "--engine", "python"], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, preexec_fn=_interruptible)
    try:
        line = process.stderr.readline()
        assert line.startswith("beltsync: serving http://127.0.0.1:"), line
        url = line.split()[2]
        with urllib.request.urlopen(url + "status", timeout=10) as response:
            assert json.loads(response.read()) == {"version": 1, "error": None}
        with urllib.request.urlopen(url, timeout=10) as response:
            page = response.read().decode()
        assert '"live":true' in page and "view_loop.yaml:16" in page   # relative paths
    finally:
        process.send_signal(signal.SIGINT)
        # it stops in under a second alone; 60 s leaves room for a loaded CI machine
        # (20 s once ran out in a parallel suite beside other work)
        out, err = process.communicate(timeout=60)
    assert process.returncode == 0 and "Traceback" not in err
