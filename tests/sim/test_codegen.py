"""Tests of beltsync.sim.codegen without numba, and of the compiled cache's fingerprint.

- The generated module's body, executed as plain Python (``njit`` the identity, the
  block kernels their Python functions), runs the very step loop of
  beltsync.sim.steploop against the generated evaluation functions; its runs must
  equal the python engine's, which evaluates blocks by its own code (PythonEngine):
  this checks the generated gathers, evaluation order and holds apart from numba.
- The fingerprint covers every module whose functions are compiled into a kernel:
  a block type that calls a helper of another module is recompiled when the helper's
  source changes (checked in a temporary copy, in two processes).
"""

import importlib
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.numerics import get_solver
from beltsync.sim import codegen, steploop
from beltsync.sim.layout import make_layout
from beltsync.sim.loops import memory_size
from beltsync.sim.run import simulate
from beltsync.numerics import is_fixed_step
from beltsync.sim.semantics import Rules, step_count
from beltsync.primitives.registry import unregister

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "diagrams" / "examples").glob("*.yaml"))


def python_kernel(qualified: str, which: str):
    """What ``kernel_of`` gives compiled code, as the plain Python function."""
    module_name, _, class_name = qualified.partition(":")
    kind = importlib.import_module(module_name)
    for part in class_name.split("."):
        kind = getattr(kind, part)
    return getattr(kind, which)


def generated_as_python(layout, stop_port):
    namespace = {"np": np, "njit": steploop.njit, "unowned": steploop.unowned,
                 "local_vector": steploop.local_vector, "prange": steploop.prange,
                 "kernel_of": python_kernel}
    exec(compile(codegen.module_body(layout, stop_port), "<generated>", "exec"),
         namespace)
    return namespace


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_the_generated_code_run_as_python_is_the_python_engine(path):
    model = load_model(path)
    step = model.solver.step
    stop_time = min(model.solver.stop_time, 300 * step)
    layout = make_layout(model, step)
    # the generated code is the fixed-step loop: a variable-step example (the
    # bouncing ball) runs it with ode5 at its step
    method = model.solver.method if is_fixed_step(model.solver.method) else "ode5"
    _, tableau = get_solver(method)
    stop_port = None
    if model.stop is not None:
        stop_port = (layout.flat.index(model.stop.signal.leaf), model.stop.signal.port)
    generated = generated_as_python(layout, stop_port)
    rules = Rules(model, layout)
    n_last, final_hit = step_count(stop_time, step)
    params = tuple(leaf.block.params for leaf in layout.flat.leaves)
    if layout.flat.loops:                 # the loop memory (beltsync.sim.loops)
        params += (np.zeros(memory_size(layout.flat)),)
    with np.errstate(all="ignore"):
        status, rows, times, table, *_ = generated["run"](
            layout.initial_state(), np.zeros(layout.n_inputs), n_last,
            n_last + 1 if final_hit else n_last, step, stop_time, params,
            *rules.loop_arguments(), *steploop.tableau_arguments(tableau))
    python = simulate(model, engine="python", stop_time=stop_time, solver=method)
    assert status == steploop.STOP_TIME and python.stop_reason == "stop_time"
    assert np.array_equal(times[:rows], python.time)
    logged = np.column_stack([python[label].reshape(rows, -1) for label in layout.log])
    # the same block functions on the same numbers in the same order: equal to the
    # round-off of summation order in the solver's stages (both loops sum alike), so
    # 1e-12 relative is ample while a stale input or a late hold shows at 1e-3
    np.testing.assert_allclose(table[:rows], logged, rtol=1e-12, atol=1e-12)
    assert np.ptp(logged, axis=0).max() > 1e-6        # something moves


def test_the_step_loop_text_is_the_module_after_its_marker():
    text = "\n".join(codegen._step_loop_text())
    assert "def run(" in text and "def all_finite(" in text and "CONDITION_IN_STEP = 2" in text
    assert "def bind(" not in text                    # the stand-ins stay out


# -- the fingerprint --------------------------------------------------------------------

HELPER = "def scaled(value, factor):\n    return {k} * factor * value\n"
BLOCK = textwrap.dedent("""\
    from beltsync.primitives.base import Parameter, Primitive, Signal, register
    from fp_helper_mod import scaled


    @register
    class Scaled(Primitive):
        type_name = "test_fp_scaled"
        inputs = (Signal("u"),)
        outputs = (Signal("y", feedthrough=("u",)),)
        params = (Parameter("factor", 1.0),)

        @staticmethod
        def output(t, x, u, p, y):
            y[0] = scaled(u[0], p.factor)
    """)
DIAGRAM = """\
diagram: fingerprint
blocks:
  one: {type: constant, value: 1.5}
  scale: {type: test_fp_scaled, factor: 2}
  total: {type: integrator}
wires:
  - one.y -> scale.u
  - scale.y -> total.u
solver: {method: ode4, step: 0.1, stop_time: 1.0}
log: [total.y]
"""


@pytest.fixture
def helper_package(tmp_path):
    folder = tmp_path / "modules"
    folder.mkdir()
    (folder / "fp_helper_mod.py").write_text(HELPER.format(k=1))
    (folder / "fp_block_mod.py").write_text(BLOCK)
    (tmp_path / "fingerprint.yaml").write_text(DIAGRAM)
    return folder


def test_kernel_modules_and_the_fingerprint_cover_a_helper(helper_package, monkeypatch):
    monkeypatch.syspath_prepend(str(helper_package))
    try:
        block = importlib.import_module("fp_block_mod")
        kinds = {block.Scaled}
        assert {"fp_block_mod", "fp_helper_mod", "beltsync.primitives.base"} <= \
            codegen.kernel_modules(kinds)
        before = codegen.fingerprint(kinds)
        (helper_package / "fp_helper_mod.py").write_text(HELPER.format(k=3))
        codegen._FINGERPRINTS.clear()           # a new process computes it afresh
        assert codegen.fingerprint(kinds) != before
    finally:
        unregister("test_fp_scaled")
        for name in ("fp_block_mod", "fp_helper_mod"):
            sys.modules.pop(name, None)
        codegen._FINGERPRINTS.clear()


def test_editing_a_helper_recompiles(helper_package, tmp_path):
    """Two processes share one cache folder; between them the helper's factor goes
    from 1 to 3. The integral of 1.5 * 2 * k from 0 to 1 (ode4: exact for a constant)
    is 3 k: 3 then 9. A stale kernel would give 3 again."""
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(helper_package)!r})
        import fp_block_mod
        from beltsync.diagram.resolve import load_model
        from beltsync.sim.run import simulate
        result = simulate(load_model({str(tmp_path / 'fingerprint.yaml')!r}), engine='compiled')
        print(result.engine, repr(float(result['total.y'][-1])))
    """)
    env = {**__import__("os").environ, "BELTSYNC_CACHE": str(tmp_path / "cache")}

    def run():
        done = subprocess.run([sys.executable, "-c", script], capture_output=True,
                              text=True, timeout=300, env=env)
        assert done.returncode == 0, done.stderr
        path, value = done.stdout.split()
        return path, float(value)

    path, first = run()
    assert path == "compiled" and abs(first - 3.0) <= 1e-12     # ten steps of round-off
    (helper_package / "fp_helper_mod.py").write_text(HELPER.format(k=3))
    path, second = run()
    assert path == "compiled" and abs(second - 9.0) <= 1e-12
    assert len(list((tmp_path / "cache").glob("bs_*.py"))) == 2   # two generated modules
