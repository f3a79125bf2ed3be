"""The wheel works anywhere: built from this checkout, installed into a fresh virtual
environment, every command runs from a folder that is not the checkout.

Offline: the wheel is built without build isolation (setuptools from the test
environment, the ``test`` extra) and installed with ``--no-index --no-deps``; its
dependencies are the test environment's own packages, seen through a ``.pth`` file (a
plain path entry: the test environment's own ``.pth`` files, such as an editable
install of beltsync, are not run, so only the wheel's beltsync is importable).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("pyproject.toml", "setup.py", "README.md", "src", "blocks", "diagrams",
           "studies")


def _env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "BELTSYNC_LIBRARY")}
    env.update(MPLBACKEND="Agg", PYTHONNOUSERSITE="1", **extra)
    return env


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(bin folder, working folder) of a fresh environment holding the built wheel."""
    base = tmp_path_factory.mktemp("wheel")
    source = base / "source"
    source.mkdir()
    for name in SHIPPED:
        item = ROOT / name
        if item.is_dir():
            shutil.copytree(item, source / name, ignore=shutil.ignore_patterns(
                "__pycache__", "*.egg-info", "*.pyc"))
        else:
            shutil.copy2(item, source / name)
    dist = base / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-build-isolation",
                    "--no-deps", "--no-index", "--wheel-dir", str(dist), str(source)],
                   check=True, env=_env(), capture_output=True, text=True)
    (wheel,) = dist.glob("beltsync-*.whl")
    target = base / "venv"
    venv.EnvBuilder(with_pip=False).create(target)
    python = target / ("Scripts" if os.name == "nt" else "bin") / "python"
    site = Path(subprocess.run([str(python), "-c",
                                "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               check=True, capture_output=True, text=True).stdout.strip())
    ours = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
    (site / "test-environment.pth").write_text("".join(f"{p}\n" for p in sorted(ours)))
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                    "--quiet", "--no-index", "--no-deps", str(wheel)],
                   check=True, env=_env(), capture_output=True, text=True)
    work = base / "elsewhere"
    work.mkdir()
    return python.parent, work


def _short_scenarios(bin_dir: Path, work: Path) -> Path:
    """The packaged scenario file cut to configuration 1, its diagram the packaged
    engagement (found by the installed beltsync)."""
    code = ("import yaml; from beltsync.resources import data_folder as d; "
            "f = d('diagrams'); s = yaml.safe_load((f / 'scenarios.yaml').read_text()); "
            "s['configurations'] = s['configurations'][:1]; "
            "s['diagram'] = str(f / s['diagram']); print(yaml.safe_dump(s))")
    text = subprocess.run([str(bin_dir / "python"), "-c", code], cwd=work, env=_env(),
                          check=True, capture_output=True, text=True).stdout
    path = work / "short.yaml"
    path.write_text(text)
    return path


def test_the_wheel_holds_the_data_and_imports_from_itself(installed):
    bin_dir, work = installed
    code = ("import beltsync, beltsync.resources as r; print(beltsync.__file__); "
            "print(r.data_folder('blocks')); print(r.packaged_names('studies')); "
            "import beltsync.schemas as s; print(s.schema_file('study').is_file())")
    out = subprocess.run([str(bin_dir / "python"), "-c", code], cwd=work, env=_env(),
                         check=True, capture_output=True, text=True).stdout.splitlines()
    venv_root = bin_dir.parent
    assert Path(out[0]).is_relative_to(venv_root), out[0]       # not the checkout's
    assert Path(out[1]).is_relative_to(venv_root) and Path(out[1]).parts[-2:] == (
        "_data", "blocks")
    # every study of the checkout ships, by name
    assert out[2] == str(sorted(p.stem for p in (ROOT / "studies").glob("*.yaml")))
    assert "paper" in out[2]
    assert out[3] == "True"                                      # the study schema ships


def test_every_command_runs_from_another_folder(installed):
    bin_dir, work = installed
    script = str(bin_dir / "beltsync")
    short = _short_scenarios(bin_dir, work)
    commands = {
        "blocks": ["blocks"],
        "check": ["check", "engagement"],
        # the python engine: no compile; 0.05 s of the engagement exercises every block
        "simulate": ["simulate", "engagement", "--engine", "python", "--stop-time",
                     "0.05", "--json", "--out", "sim"],
        "step": ["step", "joint_speed_loop", "--set", "controller.feedforward=false",
                 "--no-overlay", "--json"],
        # the short form: configuration 1 of the packaged scenarios, no noise seeds
        "reproduce": ["reproduce", "--scenarios", str(short), "--seeds", "0", "--json"],
        "report": ["report", "dc_motor", "-o", "dc.pdf", "--quiet"],
    }

    def run(argv):
        return subprocess.run([script, *argv], cwd=work, env=_env(),
                              capture_output=True, text=True, timeout=600)
    with ThreadPoolExecutor(max_workers=len(commands)) as pool:
        done = dict(zip(commands, pool.map(run, commands.values())))
    for name, process in done.items():
        assert process.returncode == 0, (name, process.stderr[-2000:])
    assert "two_link_arm" in done["blocks"].stdout
    assert "diagram engagement" in done["check"].stdout
    simulated = json.loads(done["simulate"].stdout)
    assert simulated["diagram"] == "engagement" and simulated["stop_reason"] == "stop_time"
    assert (work / "sim" / "engagement.csv").is_file()
    step = json.loads(done["step"].stdout)
    assert step["settings"][0]["feedforward"] is False
    (conf1,) = json.loads(done["reproduce"].stdout)["configurations"]
    # configuration 1's catch at 0.2424 s (README, 4 digits: half a unit of the last)
    assert conf1["caught"] and abs(conf1["stop_time"] - 0.2424) < 5e-5
    assert (work / "dc.pdf").read_bytes()[:5] == b"%PDF-"
