"""Every command README.md lists runs as written, from an empty folder, with the wheel
installed into a fresh environment and an empty compile cache: what a new user types
after ``pip install .``.

The commands are read from README.md's code blocks (every line starting with
``beltsync ``), so a command added there is run here. Two stand-ins, as the README
says of them: ``my/diagram.yaml`` is the user's own diagram (here a copy of the
packaged DC motor example, written into the empty folder first), and ``beltsync
serve`` is stopped with Ctrl-C once its page answers.

This walk compiles the paper's engagement and runs the whole paper study (about 3 to 5
minutes on a 2-core machine), so ``make test`` leaves it out: it runs with
``--readme`` (``make readme``, which ``.ci/run`` calls after ``make test``).
"""

from __future__ import annotations

import json
import re
import shlex
import signal
import subprocess
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from wheel_env import ROOT, clean_env, install_wheel

pytestmark = pytest.mark.readme

#: The README's stand-in for a diagram of the user's own.
OWN_DIAGRAM = "my/diagram.yaml"


def readme_commands() -> list[list[str]]:
    """The argument lists of the README's ``beltsync ...`` lines (comments dropped)."""
    commands, in_code = [], False
    for line in (ROOT / "README.md").read_text().splitlines():
        if line.startswith("```"):
            in_code = not in_code
        elif in_code and line.startswith("beltsync "):
            commands.append(shlex.split(line, comments=True)[1:])
    return commands


def test_the_readme_lists_the_commands():
    # the walk below runs what this finds: it must find every documented command
    names = {argv[0] for argv in readme_commands()}
    assert {"blocks", "check", "simulate", "step", "bode", "reproduce", "report",
            "sweep", "tune", "serve", "view", "draw"} <= names, names


def _outputs(argv: list[str]) -> list[str]:
    """The files or folders a command is told to write (``-o``/``--out``)."""
    return [argv[i + 1] for i, word in enumerate(argv[:-1]) if word in ("-o", "--out")]


@pytest.fixture(scope="module")
def user(tmp_path_factory):
    """(the installed ``beltsync`` script, an empty folder holding only the user's own
    diagram, the environment: an empty compile cache of its own)."""
    base = tmp_path_factory.mktemp("readme")
    bin_dir, work = install_wheel(base)
    own = work / OWN_DIAGRAM
    own.parent.mkdir(parents=True)
    packaged = subprocess.run(
        [str(bin_dir / "python"), "-c", "from beltsync.resources import find_diagram; "
         "print(find_diagram('dc_motor'))"], cwd=work, env=clean_env(), check=True,
        capture_output=True, text=True).stdout.strip()
    own.write_text(Path(packaged).read_text())
    env = clean_env(BELTSYNC_CACHE=str(base / "cache"))
    return str(bin_dir / "beltsync"), work, env


def _serve(script: str, argv: list[str], work: Path, env: dict) -> None:
    """Start ``beltsync serve``, fetch its page, stop it with SIGINT: status 0."""
    process = subprocess.Popen([script, *argv], cwd=work, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        line = process.stderr.readline()
        assert line.startswith("beltsync: serving http://127.0.0.1:"), line
        url = line.split()[2]
        with urllib.request.urlopen(url, timeout=60) as response:
            assert response.status == 200 and b"<html" in response.read(2000).lower()
    finally:
        process.send_signal(signal.SIGINT)
        # it stops in well under a second alone; a loaded CI machine gets room
        _, err = process.communicate(timeout=120)
    assert process.returncode == 0 and "Traceback" not in err, err[-2000:]


def test_every_readme_command_runs_as_written(user):
    script, work, env = user
    commands = readme_commands()
    batch = [argv for argv in commands if argv[0] != "serve"]

    def run(argv):
        # the longest (the whole paper study's report) takes a few minutes alone
        return subprocess.run([script, *argv], cwd=work, env=env, capture_output=True,
                              text=True, timeout=1800)
    # two at a time: the machine's two cores; each run is a fresh process as typed
    with ThreadPoolExecutor(max_workers=2) as pool:
        done = list(zip(batch, pool.map(run, batch)))
    failed = [(shlex.join(argv), p.returncode, p.stderr[-1500:]) for argv, p in done
              if p.returncode != 0 or "Traceback" in p.stderr]
    assert not failed, failed
    for argv, process in done:
        for output in _outputs(argv):
            path = work / output
            assert path.is_file() or (path.is_dir() and any(path.iterdir())), (argv, output)
        if "--json" in argv:
            json.loads(process.stdout)          # one JSON document on stdout
        if argv[0] == "report" and "-o" not in argv:
            assert any((work / "reports").glob("*.pdf")), argv
    for argv in commands:
        if argv[0] == "serve":
            _serve(script, argv, work, env)


def test_the_readme_names_only_what_ships():
    # every packaged name the README's commands use is a packaged diagram or study
    # (a bare name: no slash, no .yaml), so the walk above exercises the lookup
    bare = {word for argv in readme_commands() if argv[0] != "schema"   # a file kind
            for word in argv[1:2] if re.fullmatch(r"[a-z_][a-z0-9_]*", word)}
    shipped = {p.stem for kind in ("diagrams", "diagrams/examples", "studies")
               for p in (ROOT / kind).glob("*.yaml")}
    assert bare <= shipped, bare - shipped
