"""The examples in the docs run and are right: the block type of docs/develop.md
(uncompiled and compiled), the worked diagram of docs/diagrams.md, each against its
analytic answer, and the composite shown there is the file shipped in blocks/."""

import importlib
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import beltsync.primitives.base as base
from beltsync.primitives.base import make_block

DEVELOP = Path(__file__).resolve().parents[1] / "docs" / "develop.md"


@pytest.fixture
def example_block_type(tmp_path, monkeypatch):
    """The example as a user has it: a module of their own, imported."""
    code = re.findall(r"```python\n(.*?)```", DEVELOP.read_text(), re.DOTALL)
    assert len(code) == 1, "docs/develop.md should hold one python example"
    (tmp_path / "develop_example.py").write_text(code[0])
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("develop_example")
    yield module.RateLimitedLag
    del base._REGISTRY["rate_limited_lag"]
    sys.modules.pop("develop_example", None)


def test_the_block_type_example_works_as_documented(example_block_type, tmp_path):
    block = make_block("rate_limited_lag", tau=0.2)
    assert block.update(0.0, [0.0], [1.0]).tolist() == [1.0]      # as the docs say
    assert block.update(0.0, [0.9], [1.0]).tolist() == pytest.approx([0.5])
    assert block.output(0.0, [0.3], [1.0]).tolist() == [0.3]


def test_the_block_type_example_runs_compiled(example_block_type, tmp_path):
    """A rate-limited lag from 0 to a unit target with tau = 0.2 s and rate 1 m/s: the
    rate limit holds until (1 - x) / tau = 1, at x = 0.8, t = 0.8 s; then
    x = 1 - 0.2 exp(-(t - 0.8) / 0.2)."""
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    path = tmp_path / "lag.yaml"
    path.write_text("""\
diagram: lag
blocks:
  target: {type: constant, value: 1.0}
  lag: {type: rate_limited_lag, tau: 0.2, rate: 1.0}
wires:
  - target.y -> lag.u
solver: {method: ode5, step: 1.0e-3, stop_time: 1.5}
log:
  y: lag.y
""")
    result = simulate(load_model(path), engine="compiled")
    assert result.path == "compiled"
    t = result.time
    exact = np.where(t <= 0.8, t, 1.0 - 0.2 * np.exp(-(t - 0.8) / 0.2))
    # the limit releases at t = 0.8 s, a step boundary at 1e-3 s, so what is left is
    # round-off (about 1e-15 m measured); 1e-6 m also covers a release inside a step,
    # where the jump of 5 m/s^2 in d2x/dt2 costs one local error of order
    # 5 h^3 = 5e-9 m
    np.testing.assert_allclose(result["y"], exact, rtol=0, atol=1e-6)


DIAGRAMS = DEVELOP.parent / "diagrams.md"


def yaml_blocks(path):
    return re.findall(r"```yaml\n(.*?)```", path.read_text(), re.DOTALL)


def test_the_worked_diagram_example_runs_and_is_right(tmp_path):
    """docs/diagrams.md's lag loop: dx/dt = k (1 - x / tau) from 0, so
    x = tau (1 - exp(-k t / tau)) and the error 1 - x / tau = exp(-k t / tau)."""
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    path = tmp_path / "lag_loop.yaml"
    path.write_text(yaml_blocks(DIAGRAMS)[0])
    result = simulate(load_model(path))
    k, tau = 2.0, 0.5
    x = tau * (1.0 - np.exp(-k * result.time / tau))
    # ODE5 at 1e-3 s on a time constant of 0.25 s: relative error per step
    # ~ (h / T)^6 / 6! ~ 1e-17, so round-off sets the bound
    np.testing.assert_allclose(result["plant.y"], x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(result["err.y"], 1.0 - x / tau, rtol=0, atol=1e-12)


def test_the_composite_example_is_the_shipped_file():
    import yaml
    shown = yaml.safe_load(yaml_blocks(DIAGRAMS)[1])
    shipped = yaml.safe_load((DEVELOP.parents[1] / "blocks" / "moving_belt.yaml").read_text())
    for key, value in shown.items():
        assert shipped[key] == value, key
