"""The machinery of the compiled fast path (beltsync.sim.compiled and
beltsync.sim.numba_support) on its own.

The path as a whole is checked against the python and reference engines on every
diagram in test_paths.py; these tests pin the pieces whose failure would be silent
there only by luck: the unowned views, the dispatch shortcut and its type key.
"""

from collections import namedtuple

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from beltsync.sim.numba_support import FastCall, type_key, unowned  # noqa: E402

Params = namedtuple("Params", "gain name offsets")


@numba.njit
def _write_through(values, p):
    """Scale values[1:3] through an unowned view; read the string and array of `p`."""
    view, q = unowned(values), unowned(p)
    part = view[1:3]
    for i in range(part.size):
        part[i] = part[i] * q.gain + q.offsets[i]
    return len(q.name) + view.size


def test_unowned_views_share_the_memory_and_read_the_same_values():
    values = np.arange(5.0)
    p = Params(10.0, "paper", np.array([0.5, -0.5]))
    assert _write_through(values, p) == 5 + 5
    assert values.tolist() == [0.0, 10.5, 19.5, 3.0, 4.0]


def test_unowned_leaves_the_owners_reference_counts_alone():
    """If the view took or dropped references, the owner would be freed early or
    leak; many calls must leave the arrays usable and unchanged in their counts."""
    import sys
    values = np.ones(4)
    offsets = np.zeros(2)
    p = Params(1.0, "x", offsets)
    before = sys.getrefcount(values), sys.getrefcount(offsets)
    for _ in range(1000):
        _write_through(values, p)
    assert (sys.getrefcount(values), sys.getrefcount(offsets)) == before
    assert values.tolist() == [1.0, 1.0, 1.0, 1.0]


@numba.njit
def _total(x, p):
    return x.sum() * p.gain + p.offsets.sum()


def test_fast_call_goes_to_the_compiled_entry_point_of_each_signature():
    call = FastCall(_total)
    p = Params(2.0, "a", np.array([1.0, 2.0]))
    x = np.arange(3.0)
    key = type_key((x, p))
    assert call(key, x, p) == 9.0                 # through the dispatcher, compiles
    assert key in call._entries
    assert call(key, x, p) == 9.0                 # straight to the entry point
    # another type (a 2-d offsets array) gets its own entry and the right answer
    q = Params(2.0, "a", np.array([[1.0], [2.0]]))
    other = type_key((x, q))
    assert other != key
    assert call(other, x, q) == 9.0 and other in call._entries
    assert call(other, x, q) == 9.0


def test_type_key_tells_apart_what_numba_compiles_apart():
    scalar, vector = np.array(1.0), np.array([1.0])
    frozen = np.array([1.0])
    frozen.setflags(write=False)
    keys = {type_key(v) for v in (scalar, vector, frozen, np.array([1]), 1.0, 1, "s",
                                  True, Params(1.0, "a", vector))}
    assert len(keys) == 9
    assert type_key(Params(1.0, "a", vector)) == type_key(Params(3.0, "bb", np.zeros(4)))


# -- a block numba cannot compile ---------------------------------------------------------
from fractions import Fraction  # noqa: E402

from beltsync.diagram.resolve import load_model  # noqa: E402
from beltsync.primitives.base import Parameter, Primitive, Signal, register  # noqa: E402
from beltsync.sim.run import simulate  # noqa: E402
from beltsync.primitives.registry import unregister  # noqa: E402


class _FractionGain(Primitive):
    """y = k u with k taken through fractions.Fraction: Python only (numba has no
    Fraction), as a user's block might be."""

    type_name = "test_fraction_gain"
    inputs = (Signal("u"),)
    outputs = (Signal("y", feedthrough=("u",)),)
    params = (Parameter("k", 2.0),)

    @staticmethod
    def output(t, x, u, p, y):
        y[0] = float(Fraction(p.k)) * u[0]


PYTHON_ONLY = """\
diagram: python_only
blocks:
  one: {type: constant, value: 1.5}
  gain: {type: test_fraction_gain, k: 2}
  total: {type: integrator}
wires:
  - one.y -> gain.u
  - gain.y -> total.u
solver: {method: ode5, step: 1.0e-2, stop_time: 1.0}
log:
  total: total.y
"""


@pytest.fixture
def fraction_gain():
    """The block type registered for one test only (the registry is global)."""
    register(_FractionGain)
    yield _FractionGain
    unregister(_FractionGain.type_name)


def test_a_block_numba_cannot_compile_runs_uncompiled_with_a_warning(tmp_path, fraction_gain):
    path = tmp_path / "python_only.yaml"
    path.write_text(PYTHON_ONLY)
    model = load_model(path)
    with pytest.warns(RuntimeWarning, match="cannot compile"):
        result = simulate(model, engine="compiled")
    assert result.engine == "python"
    # integral of 2 * 1.5 from 0: 3 t, which ODE5 integrates exactly (to round-off)
    np.testing.assert_allclose(result["total"], 3.0 * result.time, rtol=0, atol=1e-12)


CHAIN = """\
diagram: chain_for_the_notice
blocks:
  source: {type: constant, value: 2.0}
  first: {type: integrator}
  second: {type: integrator}
  third: {type: integrator}
wires:
  - source.y -> first.u
  - first.y -> second.u
  - second.y -> third.u
solver: {method: ode4, step: 0.1, stop_time: 1.0}
log:
  third: third.y
"""


def test_compiling_a_new_structure_is_announced_once(tmp_path, monkeypatch):
    """A structure no test compiles elsewhere (so nothing in this process or the disk
    cache has it): the first run says it compiles, the second does not."""
    monkeypatch.setenv("BELTSYNC_CACHE", str(tmp_path / "cache"))
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN)
    model = load_model(path)
    said = []
    first = simulate(model, engine="compiled", progress=said.append)
    assert len(said) == 1 and "compiling the fast path" in said[0]
    assert str(tmp_path / "cache") in said[0]
    second = simulate(model, engine="compiled", progress=said.append)
    assert len(said) == 1
    # 2 t^3 / 6 = t^3 / 3; RK4 integrates a cubic exactly
    np.testing.assert_allclose(first["third"], first.time ** 3 / 3, rtol=0, atol=1e-12)
    assert np.array_equal(first["third"], second["third"])


def test_a_block_type_defined_inside_a_function_runs_uncompiled(tmp_path):
    """Generated code imports block types by name; one defined in a function cannot
    be imported, so the run falls back to the python engine and says why."""

    class LocalGain(_FractionGain):
        type_name = "test_local_gain"

        @staticmethod
        def output(t, x, u, p, y):
            y[0] = p.k * u[0]

    register(LocalGain)
    try:
        path = tmp_path / "local.yaml"
        path.write_text(PYTHON_ONLY.replace("test_fraction_gain", "test_local_gain"))
        with pytest.warns(RuntimeWarning, match="cannot import by name"):
            result = simulate(load_model(path), engine="compiled")
    finally:
        unregister("test_local_gain")
    assert result.engine == "python"
    np.testing.assert_allclose(result["total"], 3.0 * result.time, rtol=0, atol=1e-12)


def test_read_only_inputs_get_their_own_compiled_signature(tmp_path):
    """numba compiles a read-only array as another type; FastCall's key must see it,
    or the entry point of the writeable signature would be called with it."""
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN.replace("chain_for_the_notice", "chain_read_only"))
    model = load_model(path)
    writeable = simulate(model, engine="compiled")
    from beltsync.sim.compiled import compiled_engine
    from beltsync.sim.run import make_layout
    layout = make_layout(model, model.solver.step)
    runner = compiled_engine(model, layout, "ode4")
    frozen = np.zeros(layout.n_inputs)
    frozen.setflags(write=False)
    again = runner.run("ode4", model.solver.step, model.solver.stop_time, frozen)
    assert np.array_equal(again["third"], writeable["third"])
    engine = runner.engine()
    state = layout.initial_state()
    state.setflags(write=False)
    assert np.array_equal(engine.signals(0.3, state, frozen),
                          engine.signals(0.3, state.copy(), frozen.copy()))


def test_a_models_layout_and_runner_are_built_once_and_leave_the_model_alone(tmp_path):
    import gc
    import pickle
    import weakref

    from beltsync.sim import run
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN.replace("chain_for_the_notice", "chain_cached"))
    model = load_model(path)
    attributes = set(vars(model))
    first = simulate(model, engine="compiled")
    assert set(vars(model)) == attributes           # nothing stored on the model
    runner = run._cache_of(model)["compiled", 0.1, "ode4"]
    second = simulate(model, engine="compiled")
    assert run._cache_of(model)["compiled", 0.1, "ode4"] is runner    # built once
    assert np.array_equal(first["third"], second["third"])
    # a pickled (or copied) model is another model, with a cache of its own
    clone = pickle.loads(pickle.dumps(model))
    assert run._cache_of(clone) == {}
    assert np.array_equal(simulate(clone, engine="compiled")["third"], first["third"])
    # the cache goes with the model: nothing in it refers back to the model
    alive, key = weakref.ref(model), id(model)
    del model, runner, clone
    gc.collect()
    assert alive() is None
    assert key not in run._CACHES                   # released with it
