"""A diagram without inputs whose blocks are all linear on the reference engine (issue
25, item 6): python-control made such an interconnection linear at once and its
StateSpace refused states without inputs (exit 70, ControlDimension)."""

from __future__ import annotations

import math

import pytest
from cli_run import run_cli

LOOP = """diagram: loop
blocks:
  k: {type: gain, K: GAIN}
  x: {type: integrator, initial: 1}
wires: [x.y -> k.u, k.y -> x.u]
solver: {method: ode1, step: 0.1, stop_time: STOP}
log: [x.y]
"""


def diagram(tmp_path, gain, stop):
    path = tmp_path / "loop.yaml"
    path.write_text(LOOP.replace("GAIN", str(gain)).replace("STOP", str(stop)))
    return path


@pytest.mark.parametrize("engine", ["reference", "python"])
def test_a_loop_without_inputs_runs_on_the_reference_engine(tmp_path, engine):
    import json
    status, out, err = run_cli("simulate", diagram(tmp_path, -1, 0.5), "--engine", engine,
                               "--json")
    assert status == 0, err
    final = json.loads(out)["metrics"]["x.y"]["final"]
    # Euler on dx/dt = -x, step 0.1, five steps: 0.9**5 (hand-stepped), to round-off
    assert final == pytest.approx(0.9 ** 5, rel=1e-12)


def test_a_diverging_loop_without_inputs_ends_with_status_3(tmp_path):
    status, out, err = run_cli("simulate", diagram(tmp_path, 2000, 50), "--engine",
                               "reference")
    # Euler: x_n = (1 + 0.1 * 2000)**n = 201**n, and k's output 2000 x_n passes the
    # largest float (1.797e308) first at n = 133 (2000 * 201**n > 1.797e308 for
    # n > log(8.99e304) / log(201) = 132.4): t = 13.3 s
    assert status == 3 and err.count("\n") == 1 and "nonfinite" in err
    assert "at t = 13.3 s" in err
    assert math.log(1.797e308 / 2000) / math.log(201) == pytest.approx(132.4, abs=0.05)
