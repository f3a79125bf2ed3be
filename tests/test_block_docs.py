"""docs/blocks.md: its examples run and are right (the pendulum block type registered
and used, its Jacobian, the python_function snippet), and its block reference is what
``beltsync blocks --markdown`` prints for the built-in types."""

import importlib
import math
import re
import sys
from pathlib import Path

import control as ct
import numpy as np
import pytest

from beltsync.api.catalog import block_reference
from beltsync.primitives.base import make_block
from beltsync.primitives.registry import unregister

BLOCKS = Path(__file__).resolve().parents[1] / "docs" / "blocks.md"
MARKER = "## Block reference\n\n"


def code(kind: str) -> list:
    return re.findall(rf"```{kind}\n(.*?)```", BLOCKS.read_text(), re.DOTALL)


@pytest.fixture
def pendulum(tmp_path, monkeypatch):
    """The example as a user has it: a module of their own, imported."""
    (tmp_path / "pendulum_example.py").write_text(code("python")[0])
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("pendulum_example")
    yield module.Pendulum
    unregister("pendulum")
    sys.modules.pop("pendulum_example", None)


def test_the_reference_is_current():
    """Regenerate with: beltsync blocks --markdown (the built-in types) after the
    marker line of docs/blocks.md."""
    text = BLOCKS.read_text()
    assert MARKER in text
    assert text.split(MARKER, 1)[1] == block_reference(builtin_only=True) + "\n"


def test_the_jacobian_is_exact_and_the_differences_agree(pendulum):
    block = make_block("pendulum", length=0.5)
    A, B, C, D = block.jacobian(0.0, [0.0, 0.0], [0.0])
    # the doc's numbers: -g / L = -19.62, -c = -0.1
    np.testing.assert_allclose(A, [[0.0, 1.0], [-19.62, -0.1]], rtol=1e-15)
    x, u = np.array([0.7, -0.3]), np.array([0.2])
    exact = block.jacobian(0.0, x, u)
    linear = ct.linearize(block.system(), x, u)       # python-control's differences
    # forward differences of step 1e-6 on a function with second derivative
    # g / L ~ 20: error about 20 * 1e-6 / 2 = 1e-5
    for ours, theirs in zip(exact, (linear.A, linear.B, linear.C, linear.D)):
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=2e-5)
    assert block.type.linearization() == "jacobian"


def test_the_diagram_swings_and_linearizes_as_documented(pendulum, tmp_path):
    import beltsync
    path = tmp_path / "swing.yaml"
    path.write_text(code("yaml")[0])
    model = beltsync.load(str(path))
    linear = model.linearize()
    np.testing.assert_allclose(linear.A, [[0.0, 1.0], [-19.62, 0.0]], atol=1e-5)
    omega = math.sqrt(9.81 / 0.5)
    assert omega == pytest.approx(4.43, abs=5e-3)         # the doc's poles, rounded
    result = model.simulate(engine="python")
    # a swing of 0.01 rad: sin(theta) = theta (1 - theta^2 / 6) changes the frequency
    # by about theta0^2 / 16 = 6e-6 relative, a phase error under 1e-4 rad over 2 s,
    # so |theta - theta0 cos(omega t)| < 0.01 * 1e-4 plus ode5's error (~1e-12)
    np.testing.assert_allclose(result["theta"].ravel(), 0.01 * np.cos(omega * result.time),
                               rtol=0, atol=2e-6)


def test_the_python_function_snippet_runs():
    namespace = {}
    exec(code("python")[1], namespace)
    result = namespace["result"]
    stretch = 0.1 * np.sin(2.0 * result.time)
    np.testing.assert_allclose(result["force.y"].ravel(),
                               -4.0 * stretch - 0.3 * stretch ** 3, rtol=0, atol=1e-15)


def test_blocks_markdown_prints_the_reference():
    from cli_run import run_cli
    status, out, err = run_cli("blocks", "--markdown")
    assert status == 0 and err == ""
    assert out == block_reference() + "\n"
    assert "### `python_function`" in out and "### `zero_pole`" in out
