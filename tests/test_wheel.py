"""The wheel works anywhere: built from this checkout, installed into a fresh virtual
environment (:func:`wheel_env.install_wheel`), every command runs from a folder that is
not the checkout. (tests/test_readme_commands.py runs the README's commands as written
in the same kind of environment: ``make readme``.)
"""

from __future__ import annotations

import json
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from wheel_env import clean_env as _env
from wheel_env import install_wheel

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(bin folder, working folder) of a fresh environment holding the built wheel."""
    return install_wheel(tmp_path_factory.mktemp("wheel"))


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


def test_the_wheel_holds_the_application_and_registers_it(installed):
    """The paper's application (beltsync_assembly_line) ships in the wheel and is
    found through the wheel's own entry points: its block types, its commands, its
    study keys, its sweep value source, its result figures and its bench kernel, each
    from the installed files (not the checkout's)."""
    bin_dir, work = installed
    code = ("import importlib.metadata as m, beltsync_assembly_line as a; "
            "from beltsync.primitives.registry import get_type; "
            "from beltsync.extensions import GROUPS, entries; "
            "print(a.__file__); print(get_type('two_link_arm').__module__); "
            "import sys; print(sys.modules[get_type('lhg_guidance').__module__].__file__); "
            "print({g: sorted(entries(g)) for g in GROUPS}); "
            "print(sorted(e.value for e in m.entry_points(group='beltsync.blocks')))")
    out = subprocess.run([str(bin_dir / "python"), "-c", code], cwd=work, env=_env(),
                         check=True, capture_output=True, text=True).stdout.splitlines()
    venv_root = bin_dir.parent
    assert Path(out[0]).is_relative_to(venv_root), out[0]
    assert out[1] == "beltsync_assembly_line.blocks.arm"
    assert Path(out[2]).is_relative_to(venv_root), out[2]
    assert out[3] == str({"beltsync.commands": ["capture", "reproduce"],
                          "beltsync.studies": ["guidance", "paper"],
                          "beltsync.sweep_values": ["scenarios"],
                          "beltsync.result_files": ["engagement"],
                          "beltsync.bench": ["engagement"]})
    assert out[4] == "['beltsync_assembly_line.blocks']"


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
