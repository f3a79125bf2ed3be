"""Block registration: the built-in modules found without a list kept by hand, and
block libraries installed as distributions with an entry point in ``beltsync.blocks``
(a distribution made here in a temporary folder, found by importlib.metadata)."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import beltsync.primitives as primitives
from beltsync.primitives import registry
from beltsync.primitives.base import make_block

from cli_run import run_cli

LIBRARY = '''\
"""A block library outside beltsync."""

from beltsync.primitives.base import Parameter, Primitive, Signal, register


@register
class ScaledIntegrator(Primitive):
    """Integrate a scaled input: dx/dt = k u, y = x."""

    type_name = "{name}"
    inputs = (Signal("u", 1, "m/s", "rate"),)
    outputs = (Signal("y", 1, "m", "integral of k u"),)
    states = (Signal("x", 1, "m", "integral of k u"),)
    params = (Parameter("k", 2.0, "-", "scale", "positive"),)

    @staticmethod
    def update(t, x, u, p, dx):
        dx[0] = p.k * u[0]

    @staticmethod
    def output(t, x, u, p, y):
        y[0] = x[0]
'''


def install(folder: Path, distribution: str, entry: str, module: str | None = None,
            source: str = "") -> None:
    """A distribution `distribution` in `folder` (its .dist-info, as pip leaves it)
    declaring entry point `entry` (``name = value``) in group ``beltsync.blocks``."""
    if module is not None:
        (folder / f"{module}.py").write_text(source)
    info = folder / f"{distribution}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {distribution}\n"
                                   "Version: 0.1\n")
    (info / "entry_points.txt").write_text(f"[{registry.ENTRY_POINT_GROUP}]\n{entry}\n")


@pytest.fixture
def library(tmp_path, monkeypatch):
    """An installed block library whose module registers ``library_integrator``."""
    install(tmp_path, "beltsync_test_library", "testlib = beltsync_test_blocks",
            "beltsync_test_blocks", LIBRARY.format(name="library_integrator"))
    monkeypatch.syspath_prepend(str(tmp_path))
    registry.load_libraries(rescan=True)
    yield tmp_path
    registry.unregister("library_integrator")
    registry._LOADED.pop("testlib", None)
    sys.modules.pop("beltsync_test_blocks", None)


def test_every_module_of_the_package_is_imported():
    """No list kept by hand: every public module in the folder is imported (so a new
    module's types exist), and every built-in type comes from one of them."""
    folder = Path(primitives.__file__).parent
    expected = {f"beltsync.primitives.{p.stem}" for p in folder.glob("*.py")
                if not p.stem.startswith("_")}
    assert expected <= set(sys.modules)
    # the other types come from block libraries (the paper's application's among them)
    assert {kind.__module__ for kind in registry.block_types().values()} <= expected | {
        m for m in sys.modules if not m.startswith("beltsync.")}


def test_an_installed_library_is_a_block_type_like_the_built_in_ones(library):
    assert "library_integrator" in registry.block_types()
    block = make_block("library_integrator", k=3.0)
    assert block.update(0.0, [0.0], [2.0]).tolist() == [6.0]


def test_a_diagram_uses_the_library_type_by_name(library):
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    path = library / "d.yaml"
    path.write_text(textwrap.dedent("""\
        diagram: d
        blocks:
          rate: {type: constant, value: 0.5}
          integral: {type: library_integrator, k: 4.0}
        wires:
          - rate.y -> integral.u
        solver: {method: ode5, step: 0.01, stop_time: 1.0}
        log:
          y: integral.y
        """))
    result = simulate(load_model(path), engine="python")
    # y = k * 0.5 * t exactly: a constant integrand is integrated exactly by ode5, up
    # to round-off of the summed stages (1e-12 m is a thousand times that)
    np.testing.assert_allclose(result["y"], 2.0 * result.time, rtol=0, atol=1e-12)


def test_beltsync_blocks_lists_the_library(library):
    status, out, err = run_cli("blocks")
    assert status == 0 and err == ""
    assert "library_integrator: Integrate a scaled input: dx/dt = k u, y = x." in out


def test_a_library_given_as_a_callable(tmp_path, monkeypatch):
    source = LIBRARY.format(name="callable_integrator").replace("@register\n", "") + \
        "\n\ndef blocks():\n    return [ScaledIntegrator]\n"
    install(tmp_path, "beltsync_test_callable", "testcallable = beltsync_test_call:blocks",
            "beltsync_test_call", source)
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        registry.load_libraries(rescan=True)
        assert "callable_integrator" in registry.block_types()
    finally:
        registry.unregister("callable_integrator")
        registry._LOADED.pop("testcallable", None)
        sys.modules.pop("beltsync_test_call", None)


@pytest.mark.parametrize("entry, source, expected", [
    ("broken = beltsync_test_missing_module", None,
     "ModuleNotFoundError: No module named 'beltsync_test_missing_module'"),
    ("taken = beltsync_test_taken", LIBRARY.format(name="gain"),
     "TypeError: block type 'gain' registered twice"),
], ids=["missing module", "name taken"])
def test_a_broken_library_is_one_line_exit_2(tmp_path, monkeypatch, entry, source,
                                             expected):
    module = entry.split("= ")[1] if source else None
    install(tmp_path, "beltsync_test_broken", entry, module, source or "")
    monkeypatch.syspath_prepend(str(tmp_path))
    name = entry.split(" =")[0]
    monkeypatch.setattr(registry, "_SCANNED", False)    # as a new process: list again
    try:
        for _ in range(2):              # and again: never silently missing afterwards
            status, out, err = run_cli("blocks")
            assert status == 2 and out == ""
            assert err.count("\n") == 1 and expected in err
            assert f"block library {name!r}" in err
    finally:
        registry._FAILED.pop(name, None)     # and _SCANNED back to True (monkeypatch)
        if module:
            sys.modules.pop(module, None)


def test_register_refuses_a_class_without_a_name():
    class Nameless:
        pass
    with pytest.raises(TypeError, match="has no type_name"):
        registry.register(Nameless)
