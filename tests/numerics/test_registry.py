"""Tests of beltsync.numerics.registry: solvers by name, and the layer's imports."""

import ast
import subprocess
import sys

import pytest

from beltsync.errors import SimulationError
from beltsync.numerics import SOLVERS, get_solver, is_fixed_step
from beltsync.numerics.tableaus import DormandPrince


def test_registry():
    assert set(SOLVERS) == {"ode1", "ode2", "ode3", "ode4", "ode5", "RK45", "DOP853",
                            "LSODA"}
    assert get_solver("Ode5") == ("ode5", DormandPrince)
    assert get_solver(" lsoda ")[0] == "LSODA"
    assert is_fixed_step("ode3") and not is_fixed_step("LSODA")


@pytest.mark.parametrize("name, suggestion", [
    ("ode45", "RK45"), ("rk54", "RK45"), ("ode6", None), ("dop835", "DOP853"),
])
def test_unknown_solver_suggests_the_closest(name, suggestion):
    with pytest.raises(SimulationError) as error:
        get_solver(name)
    text = str(error.value)
    assert repr(name) in text and "expected one of" in text
    if suggestion is not None:
        assert f"did you mean {suggestion!r}" in text
    else:
        assert "did you mean 'ode" in text


@pytest.mark.parametrize("name", ["euler-maruyama", 5])
def test_unknown_solver_without_a_close_name(name):
    with pytest.raises(SimulationError) as error:
        is_fixed_step(name)
    assert "did you mean" not in str(error.value) and "ode5" in str(error.value)


def test_numerics_imports_nothing_of_the_layers_above():
    """numerics sits below the diagram layer: importing it loads no other part of
    beltsync than beltsync.errors (checked in a fresh interpreter)."""
    script = ("import sys, beltsync.numerics; print(sorted(m for m in sys.modules "
              "if m.startswith('beltsync')))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    loaded = set(ast.literal_eval(done.stdout))
    assert loaded <= {"beltsync", "beltsync.version", "beltsync.errors", "beltsync.numerics",
                      "beltsync.numerics.registry", "beltsync.numerics.rk",
                      "beltsync.numerics.tableaus"}, loaded
