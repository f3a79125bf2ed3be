"""``python_function``: a block whose functions are Python callables of the user's.

The block's output (and, if given, the derivative of its continuous states and the
update of its held states at sample hits) are callables ``f(t, x, u)`` returning a
sequence of numbers: ``t`` the time (s), ``x`` the states (continuous, then held;
shape ``(states + held,)``), ``u`` the inputs (shape ``(inputs,)``). Sizes, direct
feedthrough and the sample time are declared as parameters, as python-control's
``nlsys`` takes them.

Naming code, never running it by loading
----------------------------------------
From Python a callable is passed directly (``make_block("python_function",
output=f)``, ``Diagram.add(..., output=f)``): :func:`beltsync.primitives.callables.callable_name` records it in this process under
a name ``module:qualname`` and the parameter holds that name. A diagram
file names a function ``module:function``; importing a module runs its code, so a
name not recorded in this process is imported only while allowed
(:func:`beltsync.primitives.callables.allowed`; ``beltsync.load(..., allow_python=True)``, ``beltsync simulate
--allow-python``) and refused otherwise: loading a diagram never runs code by itself.

Engines
-------
Every engine calls the callables. On the python and reference engines a call that
raises, or returns the wrong number of values, ends the run with
:class:`~beltsync.primitives.callables.CallableError` (one line naming the block, the time and the callable's error;
the command's exit status 3). The compiled path compiles the callables with numba
where it can (plain numeric code on numpy arrays and floats); a callable numba cannot
compile keeps the diagram on the python engine (``fast_path_refusal`` says why). A
compiled call that fails raises inside the compiled loop, and the run is repeated on
the python engine to name the block and the time.

Each block gets a block type of its own (:meth:`PythonFunction.specialize`): a
subclass whose ``output``/``update``/``hold`` call that block's callables, kept as an
attribute of this module so that generated code finds it by name.
"""

from __future__ import annotations

import hashlib

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.callables import CallableError, resolve_callable
from beltsync.primitives.math import BroadcastParameter

__all__ = ["PythonFunction"]

_FUNCTIONS = ("output", "update", "hold")


@register
class PythonFunction(Primitive):
    """A block whose output (and state derivative, held-state update) are Python
    callables f(t, x, u) of declared sizes.

    ``output`` is required; ``update`` (needs ``states`` > 0) gives dx/dt of the
    continuous states, ``hold`` (needs ``held`` > 0 and ``sample_time``) the held
    states' new values at the hits ``k * sample_time``. ``feedthrough: true`` says the
    output reads ``u`` directly (the algebraic-loop check relies on it). Linearized by
    python-control's forward differences of the callables (an approximation of step
    1e-6, see beltsync.analysis.linearize).
    """

    type_name = "python_function"
    inputs = (Signal("u", "inputs", description="inputs of the callables"),)
    outputs = (Signal("y", "outputs", description="what output(t, x, u) returns"),)
    states = (Signal("x", "states", description="continuous states (update gives dx/dt)",
                     initial="initial_state"),)
    held_states = (Signal("held", "held", description="held states (hold gives them at "
                          "hits)", initial="initial_held_state"),)
    params = (
        Parameter("output", None, description="y = output(t, x, u): a callable, or "
                  "'module:function' in a file", domain="callable"),
        Parameter("update", "", description="dx/dt = update(t, x, u) (empty: none)",
                  domain="callable"),
        Parameter("hold", "", description="held = hold(t, x, u) at each sample hit "
                  "(empty: none)", domain="callable"),
        Parameter("inputs", 1, description="number of input elements",
                  domain="integer"),
        Parameter("outputs", 1, description="number of output elements",
                  domain="positive_integer"),
        Parameter("states", 0, description="number of continuous states",
                  domain="integer"),
        Parameter("held", 0, description="number of held states",
                  domain="integer"),
        BroadcastParameter("initial_state", 0.0, description="continuous states at t = 0 (a "
                  "number or one per state)", shape=("*",)),
        BroadcastParameter("initial_held_state", 0.0, description="held states before the first "
                  "hit", shape=("*",)),
        Parameter("feedthrough", True, description="the output reads u directly",
                  domain="bool"),
        Parameter("sample_time", 0.0, unit="s", description="period of the held states' "
                  "hits (needed with held states)", domain="nonnegative"),
    )
    sample_time = "sample_time"
    #: the block's name and the callables' qualified names, set by :meth:`specialize`
    block_name: str = ""
    functions: dict = {}

    @classmethod
    def check(cls, p) -> None:
        for name in ("inputs", "states", "held"):
            if getattr(p, name) < 0:
                raise ParameterError(f"parameter {name!r} = {getattr(p, name)} must be "
                                     "at least 0")
        if p.update and not p.states:
            raise ParameterError("parameter 'update' is given but 'states' is 0")
        if p.states and not p.update:
            raise ParameterError(f"parameter 'states' = {p.states} needs parameter "
                                 "'update' (their derivative)")
        if p.hold and not p.held:
            raise ParameterError("parameter 'hold' is given but 'held' is 0")
        if p.held and not p.hold:
            raise ParameterError(f"parameter 'held' = {p.held} needs parameter 'hold'")
        if p.held and p.sample_time <= 0:
            raise ParameterError("parameter 'sample_time' must be positive with held "
                                 "states")
        for name, count in (("initial_state", p.states), ("initial_held_state", p.held)):
            size = np.size(getattr(p, name))
            if size not in (1, count) and count:
                raise ParameterError(f"parameter {name!r} has {size} elements; expected 1 "
                                     f"or {count}")
        for name in _FUNCTIONS:
            if getattr(p, name):
                resolve_callable(getattr(p, name), name)

    @classmethod
    def output_signals(cls, p):
        signal = cls.outputs[0].sized_for(p)
        if p.inputs and p.feedthrough:
            return (Signal(signal.name, signal.size, signal.unit, signal.description,
                           feedthrough=("u",)),)
        return (signal,)

    @classmethod
    def input_signals(cls, p):
        return tuple(s.sized_for(p) for s in cls.inputs) if p.inputs else ()

    @classmethod
    def state_signals(cls, p):
        return tuple(s.sized_for(p) for s in cls.states) if p.states else ()

    @classmethod
    def held_signals(cls, p):
        return tuple(s.sized_for(p) for s in cls.held_states) if p.held else ()

    @classmethod
    def specialize(cls, p, name: str):
        """The block type of the block `name` with parameters `p`: a subclass calling
        its callables, made once per block name and callables, kept in this module."""
        key = hashlib.sha1(repr((name, [getattr(p, f) for f in _FUNCTIONS],
                                 [_code_key(resolve_callable(getattr(p, f), f))
                                  for f in _FUNCTIONS if getattr(p, f)])).encode())
        class_name = f"PythonFunction_{key.hexdigest()[:16]}"
        kind = globals().get(class_name)
        if kind is None:
            functions = {f: resolve_callable(getattr(p, f), f)
                         for f in _FUNCTIONS if getattr(p, f)}
            namespace = {"__module__": __name__, "__qualname__": class_name,
                         "block_name": name, "functions": functions,
                         "__doc__": cls.__doc__}
            for which in _FUNCTIONS:
                function = functions.get(which)
                if function is not None:
                    namespace[which] = staticmethod(_python_call(function, which, name))
                    namespace[f"{which}_kernel"] = staticmethod(_kernel_call(function))
            kind = type(class_name, (cls,), namespace)
            globals()[class_name] = kind
        return kind

    @classmethod
    def source_modules(cls) -> set:
        """Names of the modules of the callables (compiled into the fast path's code,
        so the cache's fingerprint covers them)."""
        return {getattr(f, "__module__", None) for f in cls.functions.values()} - {None}

    @classmethod
    def fast_path_refusal(cls, p) -> str | None:
        """Why the fast path cannot run this block (a callable numba cannot compile),
        or None."""
        try:
            import numba
            from numba import types
        except ImportError:     # pragma: no cover - numba is a dependency
            return "numba is missing"
        vector = types.Array(types.float64, 1, "A")
        for which, function in cls.functions.items():
            try:
                numba.njit(function).compile((types.float64, vector, vector))
            except Exception as error:      # numba's errors have no common base
                first = str(error).strip().splitlines()[0] if str(error).strip() else ""
                return (f"block {cls.block_name!r} (python_function): numba cannot compile "
                        f"its {which} callable {_label(function)} ({type(error).__name__}"
                        f"{': ' + first if first else ''})")
        return None

    @staticmethod
    def output(t, x, u, p, y):  # pragma: no cover - replaced by specialize
        raise NotImplementedError


def _code_key(function):
    code = getattr(function, "__code__", None)
    if code is None:
        return repr(function)
    return (code.co_code, repr(code.co_consts), code.co_names)


def _label(function) -> str:
    return f"{getattr(function, '__module__', '?')}:" \
           f"{getattr(function, '__qualname__', repr(function))}"


def _python_call(function, which: str, block: str):
    """``which(t, x, u, p, out)`` calling `function(t, x, u)`, its failures one line."""
    label = _label(function)

    def call(t, x, u, p, out):
        try:
            values = np.asarray(function(t, np.array(x), np.array(u)), dtype=float)
        except Exception as error:      # the user's code: any failure
            raise CallableError(f"block {block!r} (python_function) at t = {t:.9g} s: "
                                f"{which} callable {label} raised {type(error).__name__}: "
                                f"{error}") from None
        if values.size != out.size:
            raise CallableError(f"block {block!r} (python_function) at t = {t:.9g} s: "
                                f"{which} callable {label} returned {values.size} values, "
                                f"expected {out.size}")
        out[:] = values.reshape(-1)
    return call


def _kernel_call(function):
    """The fast path's form of a call of `function`: compiled with it (numba), a
    return of the wrong size raises (and the run is repeated on the python engine to
    say where)."""
    def call(t, x, u, p, out):
        values = function(t, x, u)
        if len(values) != out.size:
            raise ValueError("python_function: wrong number of values")
        for i in range(out.size):
            out[i] = values[i]
    return call
