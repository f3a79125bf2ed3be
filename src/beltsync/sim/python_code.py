"""The python engine's fixed-step functions as generated straight-line Python.

The fast path's generated module (:func:`beltsync.sim.codegen.module_body`) is plain
Python as well: run uncompiled, with the blocks' own Python functions as its kernels,
it evaluates the flat model without the per-block dispatch of
:class:`beltsync.sim.engines.PythonEngine` (no plan to walk, no index arrays, no output
buffers copied into the signal vector: each input is one element copy, each block one
call). :func:`loop_functions` gives its functions in the shape
:func:`beltsync.sim.steploop.bind` takes, so the python engine's fixed-step runs go
through the same loop text as before, and give the same numbers to the last digit
(the same block functions on the same numbers in the same order; tests/sim/
test_python_code.py checks every shipped diagram bit for bit against the block-object
evaluation).

Where a block type gives them (``python_kernels``, :mod:`beltsync.primitives.floats`),
its functions in Python floats take the place of its own in the module's namespace
(:func:`python_floats`): the same operations on the same numbers without a numpy
scalar for each element, so the same results.

Two things differ from the text numba compiles:

- each local vector (``y_i = local_vector(n)``, a block's outputs or inputs in one
  function) becomes one array of zeros made when the module is run, instead of a new
  one at every call: a block writes all its outputs at every call, so what a block
  reads is what it would read in a fresh vector, without the cost of making one. The
  one read of a value not yet computed in this call is a block's input that does not
  feed through (a state-space block with ``D = 0`` gathers it before the block that
  computes it, and multiplies it by zero): it reads the value of the previous call,
  as the block-object evaluation reads the signal vector's previous value, and
  compiled code a zero; each finite, each product zero;
- a block function that fails on arithmetic raises here (``ZeroDivisionError``, a math
  domain error) instead of giving NaN or Inf: :func:`beltsync.sim.run.run_engine` then
  runs the whole run again on the block objects, which turn such a failure into NaN
  (:mod:`beltsync.sim.engines`), so a failing run ends exactly as it did.

The text is compiled to a code object once per structure (and tableau and stop
signal) per process; each run executes it into a namespace of its own (its own local
vectors), so runs on different threads do not share memory.
"""

from __future__ import annotations

import importlib
import re
import threading

import numpy as np

from beltsync.sim import codegen, steploop
from beltsync.sim.layout import Layout

__all__ = ["loop_functions", "python_kernel", "FUNCTIONS"]

#: The generated functions the step loop calls (``derivative_into`` replaces
#: ``stage_signals_into``, see :func:`beltsync.sim.steploop.bind`).
FUNCTIONS = ("hold_into", "signals_into", "updates_into", "derivative_into",
             "stop_signal_into")

#: ``    name = local_vector(n)`` in a function body: a local vector of `n` elements.
_LOCAL_VECTOR = re.compile(r"^(\s+)(\w+) = local_vector\((\d+)\)$")

#: Structures' code objects by their text (at most :data:`_KEEP`, oldest dropped).
_CODE: dict = {}
_KEEP = 64
_LOCK = threading.Lock()


def python_kernel(qualified: str, which: str):
    """``kernel_of`` for Python: the plain ``which`` function (``output``, ``update``,
    ``hold``) of the block type ``module:Class``."""
    module_name, _, class_name = qualified.partition(":")
    kind = importlib.import_module(module_name)
    for part in class_name.split("."):
        kind = getattr(kind, part)
    return getattr(kind, which)


#: An empty slice handed to a block function (``x[3:3]``: the states of a block that
#: has none).
_EMPTY_SLICE = re.compile(r"(?<=[(\s])\w+\[(\d+):\1\](?=[,)])")


def _hoisted(text: str) -> str:
    """`text` with each local vector made once, at module level, as
    ``_LV<k> = _vector(n)``, and its line in the function body ``name = _LV<k>``;
    each empty slice handed to a block function one empty array made once
    (``_NONE``: nothing is read from it or written to it, and a slice costs as much
    as a small block's arithmetic)."""
    text = _EMPTY_SLICE.sub("_NONE", text)
    head, body = ["_NONE = np.zeros(0)"], []
    for line in text.splitlines():
        match = _LOCAL_VECTOR.match(line)
        if match is None:
            body.append(line)
            continue
        indent, name, size = match.groups()
        slot = f"_LV{len(head) - 1}"
        head.append(f"{slot} = _vector({int(size)})")
        body.append(f"{indent}{name} = {slot}")
    return "\n".join(head + body) + "\n"


def _vector(size: int) -> np.ndarray:
    """A local vector: zeros, at least one element (as compiled code makes it)."""
    return np.zeros(max(size, 1))


def _code(layout: Layout, stop_port):
    """The code object of the structure's generated module, compiled once."""
    text = _hoisted(codegen.module_body(layout, stop_port))
    with _LOCK:
        code = _CODE.get(text)
        if code is None:
            code = compile(text, "<beltsync generated, run as Python>", "exec")
            if len(_CODE) >= _KEEP:
                del _CODE[next(iter(_CODE))]
            _CODE[text] = code
    return code


def loop_functions(layout: Layout, stop_port=None) -> tuple[dict, int]:
    """The generated functions of :data:`FUNCTIONS` for one run, and the size of
    their work vector (``n_work`` of :func:`beltsync.sim.steploop.bind`).

    Parameters
    ----------
    layout : Layout
        The flat model's layout.
    stop_port : tuple, optional
        ``(leaf index, output port)`` of the stop signal, if any.

    Returns
    -------
    functions : dict
        ``name -> function``; each takes ``P``, the tuple of the leaves' parameters
        (then the loop memory, for a diagram with algebraic loops).
    n_work : int
    """
    # the layout's own block types first: one defined inside a function (no importable
    # name) runs here all the same; any other name is imported as the compiled path does
    kinds = {f"{leaf.block.type.__module__}:{leaf.block.type.__qualname__}":
             leaf.block.type for leaf in layout.flat.leaves}

    def kernel_of(qualified: str, which: str):
        kind = kinds.get(qualified)
        return getattr(kind, which) if kind is not None else python_kernel(qualified, which)

    namespace = {"np": np, "njit": steploop.njit, "prange": steploop.prange,
                 "unowned": steploop.unowned, "local_vector": _vector,
                 "_vector": _vector, "kernel_of": kernel_of}
    exec(_code(layout, stop_port), namespace)
    for i, leaf in enumerate(layout.flat.leaves):
        for which, function in python_floats(leaf.block).items():
            namespace[f"{_KERNEL_NAMES[which]}_{i}"] = function
    return {name: namespace[name] for name in FUNCTIONS}, int(namespace["N_WORK"])


#: The generated module's name of each leaf's kernel, by what it computes
#: (``OUT_<i>``, ``UPD_<i>``, ``HOLD_<i>`` of :func:`beltsync.sim.codegen.module_body`).
_KERNEL_NAMES = {"output": "OUT", "update": "UPD", "hold": "HOLD"}


def python_floats(block) -> dict:
    """The block's functions in Python floats (``python_kernels`` of its type, see
    :mod:`beltsync.primitives.floats`) by what they compute: only a type's own (a
    subclass that does not define them, whose ``output`` or ``update`` may differ,
    runs its own functions); empty for the others."""
    kind = block.type
    make = vars(kind).get("python_kernels")
    if make is None:
        return {}
    return make.__func__(kind, block.params)
