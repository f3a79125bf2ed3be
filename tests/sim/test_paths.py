"""Two paths, one answer: the compiled, python and reference engines agree on every diagram.

Every diagram in ``diagrams/`` and ``diagrams/examples/`` (globbed, so new diagrams are
covered) runs with its noise on (the diagrams' defaults; checked), and diagrams with
inputs get a constant, non-zero input vector. The joint-speed loop also runs with held
controller gains (``gain_update_period`` of 5 steps), the third kind of held state.

- ``reference`` (python-control's interconnection, ~3 ms per right-hand side on the
  engagement) runs ``REFERENCE_STEPS`` steps: enough for noise hits, the start-up ramp
  and the controller; ``python`` and ``compiled`` run the same and are compared with it.
- ``compiled`` and ``python`` also run up to ``LONG_STEPS`` steps (the whole run of the
  smaller examples).

The bound, ``|a - b| <= 1e-9 * max(1, |a|)`` on every logged signal at every step: the
engines evaluate the same formulas in different orders and groupings (numba's compiled
arithmetic, python-control's interconnection), so they differ by round-off, ~1e-16
relative per operation; the closed loops and the noise-driven arm amplify such
differences over the run (measured worst: ~1e-13 on the mass-spring-damper's force,
~2e-15 on the engagement's accelerations), and 1e-9 leaves room for that growth while
any modelling difference (a stale input, a held value one step late) shows at 1e-3 or
more.

The first run of a new diagram structure compiles it with numba (10-60 s); the machine
code is cached on disk (``BELTSYNC_CACHE`` or ``~/.cache/beltsync``), and the last test
checks that a second process finds it there instead of compiling again.
"""

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

from beltsync.diagram.resolve import load_model
from beltsync.numerics import is_fixed_step
from beltsync.sim.run import simulate

ROOT = Path(__file__).resolve().parents[2]
YAML_FILES = sorted((ROOT / "diagrams").glob("*.yaml")) + sorted(
    (ROOT / "diagrams" / "examples").glob("*.yaml"))


def top_keys(path: Path) -> set:
    data = yaml.safe_load(path.read_text())
    return set(data) if isinstance(data, dict) else set()


# The folders also hold scenario files (lists of parameter sets for a diagram, key
# `scenarios:`); every other file is a diagram, and a file that is neither fails below.
DIAGRAMS = [path for path in YAML_FILES if "scenarios" not in top_keys(path)]
REFERENCE_STEPS = 300
LONG_STEPS = 5000
RELATIVE = 1e-9          # see the module docstring

CASES = [pytest.param(path, {}, id=path.stem) for path in DIAGRAMS] + [
    pytest.param(ROOT / "diagrams" / "joint_speed_loop.yaml",
                 {"controller.gain_update_period": "5e-4"}, id="joint_speed_loop-held_gains"),
]


def test_the_diagrams_are_found():
    names = {path.stem for path in DIAGRAMS}
    assert {"engagement", "joint_speed_loop", "dc_motor", "mass_spring_damper",
            "parallel_paths"} <= names
    for path in DIAGRAMS:
        assert "diagram" in top_keys(path), f"{path}: neither a diagram nor scenarios"


def fixed_step(model) -> str:
    """The diagram's solver, or ode5 for a variable-step example (the bouncing ball):
    what is compared here is the fixed-step engines."""
    method = model.solver.method
    return method if is_fixed_step(method) else "ode5"


def inputs_of(model) -> np.ndarray | None:
    """A constant, non-zero input of alternating sign for each input element."""
    n = sum(port.port.size for port in model.inputs.values())
    return 0.5 * (-0.6) ** np.arange(n) if n else None


def check_noise_is_on(model) -> None:
    for path, block in model.leaves():
        if block.type.type_name == "uniform_noise":
            assert np.all(block.params.high > block.params.low), path


def assert_agree(a, b, what: str) -> None:
    """Same times, same signals within RELATIVE (see the module docstring)."""
    assert (a.stop_reason, a.time.size) == (b.stop_reason, b.time.size), what
    # whole steps n * step are the same numbers; a stop located inside a step is a root
    # of signals that differ by round-off: that time within the same bound
    grid = a.time.size - 1 if a.stop_reason == "condition" else a.time.size
    assert np.array_equal(a.time[:grid], b.time[:grid]), what
    assert abs(a.stop_time - b.stop_time) <= RELATIVE * max(1.0, a.stop_time), what
    assert np.allclose(a.time, b.time, rtol=RELATIVE, atol=RELATIVE), what
    assert a.signals.keys() == b.signals.keys()
    for label, x in a.signals.items():
        y = b.signals[label]
        excess = np.abs(x - y) - RELATIVE * np.maximum(1.0, np.abs(x))
        if np.any(excess > 0):
            row = int(np.argwhere(excess > 0)[0][0])
            pytest.fail(f"{what}: {label} differs first at t = {a.time[row]:.6g} s: "
                        f"{x[row]} vs {y[row]}")


def assert_not_trivial(result) -> None:
    """Some logged signal moves, so agreement means something."""
    spread = max(float(np.ptp(values)) for values in result.signals.values())
    assert spread > 1e-6


@pytest.mark.parametrize("path, overrides", CASES)
def test_reference_python_and_compiled_agree(path, overrides):
    model = load_model(path, overrides)
    check_noise_is_on(model)
    stop_time = min(model.solver.stop_time, REFERENCE_STEPS * model.solver.step)
    u = inputs_of(model)
    # a diagram with marked algebraic loops too: the reference engine solves them from
    # z = 0 at every evaluation, the others from their last solution, each within the
    # loop's tolerance 1e-12 (1 + |z|) of the root, well inside the bound
    runs = {engine: simulate(model, engine=engine, stop_time=stop_time, inputs=u,
                             solver=fixed_step(model))
            for engine in ("reference", "python", "compiled")}
    assert [r.path for r in runs.values()] == ["reference", "python", "compiled"]
    assert_not_trivial(runs["reference"])
    assert_agree(runs["reference"], runs["python"], f"{path.name}: reference vs python")
    assert_agree(runs["reference"], runs["compiled"], f"{path.name}: reference vs compiled")


@pytest.mark.parametrize("path, overrides", CASES)
def test_compiled_and_python_agree_over_the_run(path, overrides):
    model = load_model(path, overrides)
    stop_time = min(model.solver.stop_time, LONG_STEPS * model.solver.step)
    u = inputs_of(model)
    compiled = simulate(model, engine="compiled", stop_time=stop_time, inputs=u,
                        solver=fixed_step(model))
    python = simulate(model, engine="python", stop_time=stop_time, inputs=u,
                      solver=fixed_step(model))
    assert compiled.path == "compiled"          # not a silent fall-back to python
    assert_not_trivial(compiled)
    assert_agree(compiled, python, f"{path.name}: compiled vs python")
    assert np.array_equal(compiled.final_state.shape, python.final_state.shape)


def test_held_gains_change_the_run():
    """The held-gain variant is a different model (so its agreement is a separate check)."""
    path = ROOT / "diagrams" / "joint_speed_loop.yaml"
    plain, held = load_model(path), load_model(path, {"controller.gain_update_period": "5e-4"})
    u = inputs_of(plain)
    a = simulate(plain, engine="compiled", stop_time=0.05, inputs=u)
    b = simulate(held, engine="compiled", stop_time=0.05, inputs=u)
    assert np.max(np.abs(a["theta_dot"] - b["theta_dot"])) > 1e-9


def test_a_second_process_loads_the_compiled_code_from_the_cache():
    path = ROOT / "diagrams" / "examples" / "parallel_paths.yaml"
    simulate(load_model(path), stop_time=0.01, engine="compiled")        # compiled (or loaded) here
    script = textwrap.dedent(f"""
        import sys
        from beltsync.diagram.resolve import load_model
        from beltsync.sim.compiled import compiled_engine
        from beltsync.sim.layout import make_layout
        model = load_model({str(path)!r})
        runner = compiled_engine(model, make_layout(model, model.solver.step), "ode5")
        stats = runner.module.run_into.stats     # the run loop compiled_engine loads
        print(len(stats.cache_hits), len(stats.cache_misses))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    hits, misses = map(int, done.stdout.split())
    assert (hits, misses) == (1, 0)
