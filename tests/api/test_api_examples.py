"""Every script in examples/ runs headless and writes what it says (each asserts its
own comparisons: the linearization against control.tf, the simulation against the
linear step)."""

import os
import subprocess
import sys

import pytest

from api_helpers import ROOT

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
WRITES = {"engagement_figures.py": [f"figure{n}.png" for n in range(9, 14)],
          "new_diagram.py": ["spring_mass.yaml"],
          "study_report.py": ["dc_motor.pdf"]}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES) == sorted(WRITES)


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(script), str(tmp_path / "out")],
                          cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    for name in WRITES[script.name]:
        assert (tmp_path / "out" / name).stat().st_size > 0, name
