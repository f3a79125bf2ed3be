"""The examples in the docs run and are right: the block type of docs/develop.md
(uncompiled and compiled), the worked diagram of docs/diagrams.md, each against its
analytic answer, and the composite shown there is the file shipped in blocks/."""

import importlib
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from beltsync.primitives.base import make_block
from beltsync.primitives.registry import unregister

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
    unregister("rate_limited_lag")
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
    assert result.engine == "compiled"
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


# -- docs/api.md: every name it documents exists --------------------------------------
API = Path(__file__).resolve().parents[1] / "docs" / "api.md"

LAG = """\
diagram: lag
blocks:
  plant: {type: integrator}
  fb: {type: gain, K: 2}
  err: {type: sum, signs: "+-"}
inputs:
  u: [err.u1]
outputs:
  y: plant.y
wires:
  - err.y -> plant.u
  - plant.y -> fb.u
  - fb.y -> err.u2
solver: {method: ode5, step: 1.0e-3, stop_time: 0.05}
log:
  y: plant.y
"""


def _section(title: str) -> str:
    text = API.read_text()
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end > 0 else None]


def _members(text: str) -> list[tuple[str, list[str]]]:
    """``(name, [argument names])`` of each backticked ``name`` or ``name(args)``."""
    out = []
    for code in re.findall(r"`([^`]+)`", text):
        found = re.fullmatch(r"([A-Za-z_]\w*)(?:\((.*)\))?(?:\[\w*\])*", code.strip())
        if not found:
            continue
        args = []
        for arg in (found.group(2) or "").split(","):
            name = arg.strip().lstrip("*").split("=")[0].strip()
            if name:
                args.append(name)
        out.append((found.group(1), args))
    return out


def _check(obj, members, where):
    import inspect
    for name, args in members:
        assert hasattr(obj, name), f"docs/api.md, {where}: no {name!r}"
        member = getattr(obj, name)
        if args and callable(member):
            params = inspect.signature(member).parameters
            missing = [a for a in args if a not in params]
            assert not missing, f"docs/api.md, {where}: {name}() has no {missing}"


def _table_names(section: str) -> list[tuple[str, list[str]]]:
    """The members named in the first column of a section's table."""
    rows = [line.split("|")[1] for line in _section(section).splitlines()
            if line.startswith("| `")]
    return [m for row in rows for m in _members(row)]


def test_every_beltsync_name_in_docs_api_exists():
    import beltsync
    import beltsync_assembly_line.api
    names = set(re.findall(r"\bbeltsync\.([A-Za-z_]\w*)", API.read_text()))
    assert {"load", "Diagram", "DiagramError", "block_types"} <= names
    for name in sorted(names):
        if not hasattr(beltsync, name):
            importlib.import_module(f"beltsync.{name}")   # a documented module
    # the paper's application, beside the toolbox
    names = set(re.findall(r"\bbeltsync_assembly_line\.([A-Za-z_]\w*)", API.read_text()))
    assert {"reproduce", "api"} <= names
    for name in sorted(names - {"api"}):
        assert hasattr(beltsync_assembly_line.api, name), name


def test_every_member_in_docs_api_exists():
    """The Model, Result, StepAnalysis and Diagram members the docs name, with the
    keyword arguments they show, on real objects (a first-order loop)."""
    import beltsync
    import beltsync.schemas
    model = beltsync.load(LAG)
    _check(model, _table_names("Model"), "Model")
    _check(model.simulate(engine="python"), [m for m in _table_names("Result")
                                             if m[0] != "result"], "Result")
    # the StepAnalysis paragraph: every backticked word but the command and the
    # indices of step_metrics[i][j]
    words = [m for m in _members(_section("StepAnalysis"))
             if m[0] not in ("i", "j", "None", "files", "series")]
    _check(model.step(stop_time=0.05), words, "StepAnalysis")
    methods = _section("Building a diagram in Python").split("Methods:")[1]
    _check(beltsync.Diagram("d"), _members(methods.split("Nothing is checked")[0]),
           "Diagram")
    assert beltsync.schemas.schema_file("study").exists()


# -- docs/tuning.md: its study is a valid tuning study ---------------------------------
TUNING = Path(__file__).resolve().parents[1] / "docs" / "tuning.md"


def test_the_tuning_study_of_the_docs_loads():
    """The YAML example of docs/tuning.md is checked as a study file is (the diagram
    named relative to the docs' studies/ folder)."""
    import re

    import yaml

    from beltsync.tune import Tuning, tuning_from_dict
    text = TUNING.read_text()
    block = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
    spec = tuning_from_dict(yaml.safe_load(block), file="docs/tuning.md",
                            base=TUNING.parents[1] / "studies")
    assert [p.name for p in spec.parameters] == ["kp", "ki"]
    assert [c.name for c in spec.constraints] == ["overshoot(speed)",
                                                  "phase_margin(motor.y)"]
    assert len(spec.scenarios) == 3 and spec.combine == "worst"
    Tuning(spec)                       # the parameters exist and the signals are logged
