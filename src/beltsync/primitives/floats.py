"""Block functions in Python floats, for the generated code run as Python.

A block type's ``output`` and ``update`` are loops over numpy arrays that numba
compiles to plain arithmetic; run as Python, every element they read is a numpy scalar
made for the purpose, and that is most of the time of a small block. A type may also
give ``python_kernels(p)``: the same functions for one block's parameters `p`, which
read the parameters once (as Python floats, when the block is made for a run) and the
states and inputs as lists, and do the same operations in the same order. A Python
float is an IEEE double like a numpy float64, so the results are the same to the last
bit (tests/sim/test_python_code.py runs every shipped diagram both ways and compares
the bits). :mod:`beltsync.sim.python_code` puts them in place of the block's own.

The helpers here are what those kernels share. A type whose functions only index and
slice their states and inputs (the arm's and the controller's, which work on tuples of
the two joints' values) needs no second text of them: :func:`on_lists` hands them the
states and inputs as lists, and the same code then runs on Python floats.
"""

from __future__ import annotations

import numpy as np

__all__ = ["mat_vec", "values", "on_lists"]


def mat_vec(first: list, v: list, second: list, w: list) -> list:
    """``first @ v + second @ w``, row by row: each row's sum from 0.0 over the terms
    of `v` in order, then on over those of `w` (the order of ``_mat_vec_into`` called
    for `first` and then, accumulating, for `second`).

    Parameters
    ----------
    first, second : list of list of float
        Matrices as rows, the same number of rows; `first`'s rows as long as `v`,
        `second`'s as `w`.
    v, w : list of float

    Returns
    -------
    list of float, one per row
    """
    out = []
    for row_first, row_second in zip(first, second):
        acc = 0.0
        for a, value in zip(row_first, v):
            acc += a * value
        for b, value in zip(row_second, w):
            acc += b * value
        out.append(acc)
    return out


def values(a, n: int) -> list:
    """A broadcast parameter as `n` Python floats: its one number `n` times, or its
    elements (what ``element(a, i)`` reads for ``i < n``)."""
    flat = np.asarray(a, dtype=np.float64).reshape(-1).tolist()
    return flat * n if len(flat) == 1 else flat[:n]


def on_lists(**functions) -> dict:
    """Each block function ``f(t, x, u, p, out)`` of `functions` (``output=...``,
    ``update=...``) as one that hands `f` its states `x` and inputs `u` as lists of
    Python floats (``x.tolist()``, ``u.tolist()``); `f` writes `out` as before.

    For functions that read `x` and `u` by index and slice only (no array method,
    no numpy function of them): the same operations on the same numbers."""
    def listed(function):
        def on_floats(t, x, u, p, out):
            function(t, x.tolist(), u.tolist(), p, out)
        return on_floats
    return {which: listed(function) for which, function in functions.items()}
