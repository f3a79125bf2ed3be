"""The elementary functions blocks call give the same bits on every engine.

The python engine runs a block's functions in CPython, the compiled engine the same
functions compiled by numba: a function whose CPython form is another algorithm than
numba's gives a diagram other last bits on one engine than on the other, and so a
first run on the python engine (``engine="auto"`` before a structure is compiled) other
numbers than the next, compiled, run. ``math.hypot`` is such a function (CPython's own
algorithm against the C library's): blocks call :func:`beltsync.primitives.math.hypot`.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from beltsync.primitives.math import hypot

ROOT = Path(__file__).resolve().parents[2]
#: The modules of block types: beltsync's and the paper's application's.
BLOCK_FOLDERS = (ROOT / "src" / "beltsync" / "primitives",
                 ROOT / "src" / "beltsync_assembly_line" / "blocks")


def _arguments(count: int = 20000) -> list:
    """Pairs over many magnitudes, signs, zeros, subnormals, infinities and NaN."""
    rng = np.random.default_rng(12)
    a = rng.normal(size=count) * 10.0 ** rng.integers(-300, 300, size=count)
    b = rng.normal(size=count) * 10.0 ** rng.integers(-5, 5, size=count)
    special = [0.0, -0.0, 5e-324, -5e-324, 1e308, np.inf, -np.inf, np.nan, 1.0, -3.0]
    pairs = list(zip(a.tolist(), b.tolist()))
    pairs += [(x, y) for x in special for y in special]
    return pairs


def _same_bits(x: float, y: float) -> bool:
    return np.float64(x).tobytes() == np.float64(y).tobytes() or (x != x and y != y)


def test_hypot_is_the_same_in_python_and_compiled():
    numba = pytest.importorskip("numba")
    compiled = numba.njit(hypot)
    pairs = _arguments()
    assert all(_same_bits(hypot(a, b), compiled(a, b)) for a, b in pairs)
    # the reason for the function: CPython's math.hypot gives other last bits on some
    # of these (about 0.2 % of ordinary arguments), so the check above can fail
    assert any(not _same_bits(math.hypot(a, b), compiled(a, b)) for a, b in pairs)


def test_hypot_is_the_c_librarys_and_exact_where_that_is_known():
    assert hypot(3.0, 4.0) == 5.0 and hypot(-5.0, 12.0) == 13.0
    # no overflow in the squares; 1e-15: the C library's hypot and sqrt(2) * 1e300 are
    # each within an ulp (1.1e-16 relative) of the exact value, a few ulps apart at most
    assert hypot(1e300, 1e300) == pytest.approx(math.sqrt(2.0) * 1e300, rel=1e-15)
    assert hypot(np.inf, np.nan) == np.inf and math.isnan(hypot(np.nan, 1.0))
    assert hypot(5e-324, 0.0) == 5e-324
    assert all(_same_bits(hypot(a, b), float(np.hypot(a, b))) for a, b in _arguments(2000))


def test_no_block_module_calls_math_hypot():
    calls = []
    for folder in BLOCK_FOLDERS:
        for path in sorted(folder.glob("*.py")):
            for function in ast.walk(ast.parse(path.read_text())):
                if not isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    continue
                for node in ast.walk(function):
                    if (isinstance(node, ast.Attribute) and node.attr == "hypot"
                            and isinstance(node.value, ast.Name) and node.value.id == "math"):
                        calls.append((path.name, function.name))
    # inverse_kinematics (arm_model.py) runs only in Python, before a run (the initial
    # joint angles, the same for every engine): allowed
    assert set(calls) <= {("arm_model.py", "inverse_kinematics")}, calls
