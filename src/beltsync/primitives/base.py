"""The contract every primitive block type follows.

A *primitive* is a block type written in Python. It declares, in one place and by name:

- its input, output and state signals (:class:`Signal`, with sizes and units),
- its parameters (:class:`Parameter`, with units, defaults and domains),
- for each output, the inputs it feeds through from (``Signal.feedthrough``),

and it supplies three functions of time ``t`` (s), state ``x``, input ``u`` and packed
parameters ``p`` that write their result into the array given last, as Simulink's
S-functions do (``mdlDerivatives``, ``mdlOutputs``, ``mdlUpdate``):

``update(t, x, u, p, dx)``
    Write the derivative of the continuous states into ``dx``, shape ``(n_continuous,)``.
``output(t, x, u, p, y)``
    Write all outputs, concatenated in declaration order, into ``y``, shape
    ``(n_outputs,)``.
``hold(t, x, u, p, xh)``
    Write the new values of the *held* states at a sample hit ``t = offset + k *
    sample_time`` into ``xh``, shape ``(n_held,)``, from the state before the hit and
    the inputs at the hit. Only blocks with held states define it; the simulator
    calls it at the block's hits only (sampled blocks:
    :mod:`beltsync.primitives.sampled`).

``x`` is ``[continuous states, held states]`` and ``u`` is all inputs concatenated in
declaration order. ``p`` is a named tuple of the block's parameters (``p.m1``), so the
same functions can be compiled. Each function writes every element of its result array
and nothing else: it reads ``x`` and ``u`` without changing them (the result array never
overlaps them), keeps no hidden state and draws no random numbers when called, since
python-control calls output functions several times per step with trial inputs. Why
write into an array instead of returning one: compiled, a new array per call is a heap
allocation that costs more than a block's arithmetic, and the fast path calls every
block several times per step; written into the simulator's own signal vector, a call
allocates nothing. :class:`Block` wraps the three as functions that return new arrays.

Zero crossings (Simulink's): a block whose output or mode has a discontinuity declares
functions of ``(t, x, u)`` whose sign changes where it happens, ``crossings(t, x, u,
p, z)`` writing :meth:`Primitive.crossing_count` values into ``z``. A variable-step run
(:mod:`beltsync.sim.crossings`) locates each sign change, takes a major step there (the
block's ``hold``, if it has held states) and restarts. A block may also give
``mode_output(t, x, u, p, s, y)``: its output with the mode held, ``s`` the signs (+1,
0, -1) of its crossing functions at the latest major step, so that the solver sees a
smooth right-hand side within a step (Simulink's modes). Fixed-step runs locate no
crossing and call ``output``.

Held states are Simulink's discrete states: they change only at sample hits, where the
simulator calls ``hold``; between hits their derivative is zero. A python-control
simulation that does not know about sample hits sees them as constants.

A :class:`Block` is one use of a block type in a model: a name, validated parameters and
the resolved signals. :meth:`Block.system` turns it into a python-control system whose
signal names are the block's (``tau[0]``, ``tau[1]``; a signal of size 1 is just ``v``).
"""

from __future__ import annotations

import difflib
import math
from collections import namedtuple
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from beltsync.errors import ParameterError, SignalError
from beltsync.primitives.declarations import Parameter, Signal, signal_labels
from beltsync.primitives.registry import block_types, get_type, register

__all__ = [
    "Signal", "Parameter", "Primitive", "Block", "register", "get_type",
    "block_types", "make_block", "signal_labels", "call_into", "call_update",
]


class Primitive:
    """Base class of block types written in Python.

    Subclasses set the class attributes below (all immutable tuples) and the static
    methods ``update``, ``output`` (and ``hold`` if they have held states), each
    writing into its last argument (module docstring). Blocks whose
    signal sizes depend on parameters override :meth:`input_signals` and friends.
    Linear block types return their matrices from :meth:`linear_matrices` and become
    python-control state-space systems.

    Attributes
    ----------
    type_name : str
        The name diagrams use (``two_link_arm``).
    equations : str
        The paper's equation numbers the block implements (``"Eqs. 9-13"``), or ``""``.
    inputs, outputs, states, held_states : tuple of Signal
    params : tuple of Parameter
    sample_time : str or None
        Name of the parameter (or derived value) giving the period (s) of the sample
        hits at which held states are updated (-1: inherited, inf: constant, see
        :mod:`beltsync.primitives.sampled`); ``None`` if the block has none.
    sample_offset : str or None
        Name of the parameter (or derived value) giving the time (s) of the first
        hit; ``None``: hits from t = 0.
    derived : tuple of str
        Names of values computed once from the parameters when a block is made
        (:meth:`derive`), so that the functions called at every step need not
        recompute them (a text of signs as numbers, a normalised transfer function).
        They are fields of ``p`` after the parameters; users do not set them.
    analysis_params : tuple of str
        Parameters that choose which linear system an analysis of a diagram with this
        block sees (a term switched on or off, a filter pole); a linear analysis
        reports their values with its results.
    crossing_text : str
        One line saying where the block's zero-crossing functions change sign (for
        ``beltsync blocks``); ``""`` for a block without them.
    mode_output : staticmethod or None
        ``mode_output(t, x, u, p, s, y)``: the output with the mode held (module
        docstring), or None (``output`` is used with or without modes).
    """

    type_name: ClassVar[str] = ""
    equations: ClassVar[str] = ""
    inputs: ClassVar[tuple[Signal, ...]] = ()
    outputs: ClassVar[tuple[Signal, ...]] = ()
    states: ClassVar[tuple[Signal, ...]] = ()
    held_states: ClassVar[tuple[Signal, ...]] = ()
    params: ClassVar[tuple[Parameter, ...]] = ()
    sample_time: ClassVar[str | None] = None
    sample_offset: ClassVar[str | None] = None
    derived: ClassVar[tuple[str, ...]] = ()
    analysis_params: ClassVar[tuple[str, ...]] = ()
    crossing_text: ClassVar[str] = ""
    mode_output: ClassVar[Any] = None
    Params: ClassVar[type]

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        names = [p.name for p in cls.params] + list(cls.derived)
        if len(set(names)) != len(names):
            raise TypeError(f"{cls.__name__}: duplicate parameter or derived names")
        unknown = set(cls.analysis_params) - {p.name for p in cls.params}
        if unknown or set(cls.analysis_params) & {"path", "type", "units"}:
            raise TypeError(f"{cls.__name__}: analysis_params must name parameters other "
                            "than path, type and units")
        for signal in cls.inputs + cls.outputs + cls.states + cls.held_states:
            for field in ("size", "count", "direct_if"):
                value = getattr(signal, field)
                if isinstance(value, str) and value not in names:
                    raise TypeError(f"{cls.__name__}: signal {signal.name!r}: its {field} "
                                    f"{value!r} is no parameter or derived value")
        cls.Params = namedtuple(f"{cls.__name__}Params", names)
        # a name pickle can find (module.Kind.Params): numba's disk cache looks compiled
        # code up by the pickled argument types, and a class pickled by value comes
        # back as a new class, so every new process would compile again
        cls.Params.__module__ = cls.__module__
        cls.Params.__qualname__ = f"{cls.__qualname__}.Params"

    # -- signals, possibly sized by the parameters ---------------------------------
    @classmethod
    def input_signals(cls, p) -> tuple[Signal, ...]:
        """Input signals for parameters `p` (default: the class attribute, sizes and
        numbered ports resolved: :meth:`Signal.ports_for`)."""
        return cls.ports(cls.inputs, p)

    @classmethod
    def output_signals(cls, p) -> tuple[Signal, ...]:
        """Output signals for parameters `p` (default: the class attribute, sizes,
        numbered ports and feedthrough resolved; a feedthrough naming a numbered
        input feeds through every port of it)."""
        numbered = {s.name: s.port_names(p) for s in cls.inputs if s.count is not None}
        return cls.ports(cls.outputs, p, numbered)

    @classmethod
    def state_signals(cls, p) -> tuple[Signal, ...]:
        """Continuous state signals for parameters `p` (default: the class attribute,
        sizes resolved)."""
        return cls.ports(cls.states, p)

    @classmethod
    def held_signals(cls, p) -> tuple[Signal, ...]:
        """Held (sampled) state signals for parameters `p` (default: the class
        attribute, sizes resolved)."""
        return cls.ports(cls.held_states, p)

    @classmethod
    def ports(cls, signals, p, numbered: dict | None = None) -> tuple[Signal, ...]:
        """The ports of the declarations `signals` for parameters `p`
        (:meth:`Signal.ports_for`); the one place a base class changes how every
        signal is sized (:class:`beltsync.primitives.math.Elementwise`)."""
        return tuple(port for s in signals for port in s.ports_for(p, numbered))

    @classmethod
    def check(cls, p) -> None:
        """Check relations between parameters; raise ParameterError. Default: none."""

    @classmethod
    def derive(cls, p) -> dict:
        """The ``derived`` values for checked parameters `p` (their fields are None
        when this is called), by name. Default: none."""
        return {}

    @classmethod
    def make_params(cls, values) -> Any:
        """The ``Params`` tuple of coerced parameter `values` (declaration order):
        checked (:meth:`check`), then completed with the derived values."""
        p = cls.Params(*values, *([None] * len(cls.derived)))
        cls.check(p)
        return p._replace(**cls.derive(p)) if cls.derived else p

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """Values of the held states before the first sample hit (default: the
        ``initial`` parameters of the held signals, else zeros)."""
        return _initial_values(cls.held_signals(p), p)

    @classmethod
    def linear_matrices(cls, p):
        """``(A, B, C, D)`` for linear block types; ``None`` for nonlinear ones."""
        return None

    # -- zero crossings and major steps (module docstring) -----------------------------
    @classmethod
    def crossing_count(cls, p) -> int:
        """Number of zero-crossing functions for parameters `p` (default none)."""
        return 0

    @staticmethod
    def crossings(t, x, u, p, z):
        """Write the zero-crossing functions' values into `z`, shape
        ``(crossing_count(p),)``; blocks without crossings need not define it."""

    @classmethod
    def held_every_step(cls, p) -> bool:
        """Whether the held states are refreshed at every major step (every solver
        step of a fixed-step run; every located crossing and every segment start of a
        variable-step run) rather than at the hits of a sample time (default False)."""
        return False

    @classmethod
    def jacobian(cls, t, x, u, p):
        """``(A, B, C, D)``: the exact derivatives of ``update`` (continuous states
        only) and ``output`` with respect to ``x`` and ``u`` at the point ``(t, x, u)``;
        ``None`` (the default) where a block type gives none, and then
        :meth:`Block.jacobian` takes forward differences (python-control's
        ``linearize`` step). Shapes ``(n_continuous, n_continuous)``,
        ``(n_continuous, n_inputs)``, ``(n_outputs, n_continuous)``,
        ``(n_outputs, n_inputs)``."""
        return None

    @classmethod
    def linearization(cls) -> str:
        """How the type is linearized: ``"linear"`` (its matrices), ``"jacobian"`` (an
        exact Jacobian at the operating point), ``"approximation"`` (a linear system
        of its own in a linear analysis, ``analysis_matrices(p)``: a delay's Pade
        approximation) or ``"differences"`` (forward differences of its
        functions)."""
        if cls.linear_matrices.__func__ is not Primitive.linear_matrices.__func__:
            return "linear"
        if cls.jacobian.__func__ is not Primitive.jacobian.__func__:
            return "jacobian"
        if hasattr(cls, "analysis_matrices"):
            return "approximation"
        return "differences"

    # -- the maths (pure) ---------------------------------------------------------
    @staticmethod
    def update(t, x, u, p, dx):
        """Write the derivative of the continuous states into `dx`; blocks without
        continuous states need not define it."""

    @staticmethod
    def output(t, x, u, p, y):  # pragma: no cover - every block defines it
        raise NotImplementedError

    @staticmethod
    def hold(t, x, u, p, xh):
        """Write the new held-state values at a sample hit into `xh`; blocks without
        held states need not define it."""

    # -- documentation ------------------------------------------------------------
    @classmethod
    def summary(cls) -> str:
        """First line of the class docstring."""
        doc = (cls.__doc__ or "").strip()
        return doc.splitlines()[0] if doc else ""

    @classmethod
    def describe(cls) -> dict:
        """Ports, states and parameters, JSON-ready, with the default parameters'
        signal sizes (``"*"`` marks a size that follows the parameters)."""
        try:
            p = cls.make_params([par.coerce(par.default, cls.type_name)
                                 for par in cls.params])
            sized = True
        except ParameterError:
            p, sized = None, False

        def sigs(getter, attr):
            signals = getter(p) if sized else attr
            return [_describe_signal(s) for s in signals]
        return {
            "name": cls.type_name,
            "summary": cls.summary(),
            "equations": cls.equations,
            "linear": cls.linear_matrices.__func__ is not Primitive.linear_matrices.__func__,
            "linearization": cls.linearization(),
            "inputs": sigs(cls.input_signals, cls.inputs),
            "outputs": sigs(cls.output_signals, cls.outputs),
            "states": sigs(cls.state_signals, cls.states)
            + sigs(cls.held_signals, cls.held_states),
            "params": [par.describe() for par in cls.params],
            "sample_time": cls.sample_time,
            "zero_crossings": cls.crossing_text,
        }


def _describe_signal(s: Signal) -> dict:
    out = {"name": s.name, "size": s.size, "unit": s.unit, "description": s.description}
    if s.feedthrough:
        out["feedthrough"] = list(s.feedthrough)
    if s.initial:
        out["initial"] = s.initial
    return out


def _initial_values(signals, p) -> np.ndarray:
    values = []
    for s in signals:
        if s.initial is None:
            values.append(np.zeros(s.size))
        else:
            values.append(np.broadcast_to(np.asarray(getattr(p, s.initial), float),
                                          (s.size,)))
    return np.concatenate(values) if values else np.zeros(0)


# -- blocks -------------------------------------------------------------------------
@dataclass(frozen=True)
class Block:
    """One use of a primitive block type in a model.

    Build with :func:`make_block`. The signal tuples are resolved for the block's
    parameters. ``x`` is ``[continuous states, held states]``.
    """

    name: str
    type: type[Primitive]
    params: Any
    inputs: tuple[Signal, ...]
    outputs: tuple[Signal, ...]
    states: tuple[Signal, ...]
    held_states: tuple[Signal, ...]

    # sizes
    @property
    def n_inputs(self) -> int:
        return sum(s.size for s in self.inputs)

    @property
    def n_outputs(self) -> int:
        return sum(s.size for s in self.outputs)

    @property
    def n_continuous(self) -> int:
        return sum(s.size for s in self.states)

    @property
    def n_held(self) -> int:
        return sum(s.size for s in self.held_states)

    @property
    def n_states(self) -> int:
        return self.n_continuous + self.n_held

    @property
    def n_crossings(self) -> int:
        """Number of zero-crossing functions (:meth:`Primitive.crossing_count`)."""
        return int(self.type.crossing_count(self.params))

    @property
    def every_step(self) -> bool:
        """Whether the held states are refreshed at every major step
        (:meth:`Primitive.held_every_step`)."""
        return bool(self.n_held) and bool(self.type.held_every_step(self.params))

    def crossings(self, t: float, x, u) -> np.ndarray:
        """The zero-crossing functions' values, shape ``(n_crossings,)``."""
        x, u = self._check(x, u)
        return call_into(self.type.crossings, self.params, t, x, u, self.n_crossings)

    @property
    def sample_period(self) -> float:
        """Period (s) of the block's sample hits; 0.0 if it has none."""
        if self.type.sample_time is None or self.n_held == 0:
            return 0.0
        return float(getattr(self.params, self.type.sample_time))

    @property
    def sample_offset(self) -> float:
        """Time (s) of the block's first sample hit; 0.0 without an offset."""
        if self.type.sample_offset is None or self.n_held == 0:
            return 0.0
        return float(getattr(self.params, self.type.sample_offset))

    def input_slice(self, name: str) -> slice:
        """Where input `name` sits in ``u``."""
        return _slices(self.inputs)[name]

    def output_slice(self, name: str) -> slice:
        """Where output `name` sits in ``y``."""
        return _slices(self.outputs)[name]

    def state_slice(self, name: str) -> slice:
        """Where state `name` (continuous or held) sits in ``x``."""
        return _slices(self.states + self.held_states)[name]

    def labels(self, kind: str) -> list[str]:
        """Signal labels of ``inputs``, ``outputs`` or ``states``."""
        signals = {"inputs": self.inputs, "outputs": self.outputs,
                   "states": self.states + self.held_states}[kind]
        return [label for s in signals for label in s.labels()]

    def initial_state(self) -> np.ndarray:
        """``[continuous initial values, held initial values]``, shape ``(n_states,)``."""
        return np.concatenate([_initial_values(self.states, self.params),
                               np.asarray(self.type.initial_held(self.params), float)])

    # checked calls of the pure functions
    def _check(self, x, u):
        x = np.asarray(x, dtype=float).reshape(-1)
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.size != self.n_inputs:
            layout = ", ".join(f"{s.name}[{s.size}]" for s in self.inputs) or "none"
            raise SignalError(f"block {self.name!r} ({self.type.type_name}): input has "
                              f"{u.size} elements, expected {self.n_inputs} ({layout})")
        if x.size != self.n_states:
            raise SignalError(f"block {self.name!r} ({self.type.type_name}): state has "
                              f"{x.size} elements, expected {self.n_states}")
        return x, u

    def update(self, t: float, x, u) -> np.ndarray:
        """Derivative of all states (held ones: zero), shape ``(n_states,)``."""
        x, u = self._check(x, u)
        return call_update(self.type, self.params, t, x, u, self.n_continuous, self.n_held)

    def output(self, t: float, x, u) -> np.ndarray:
        """All outputs, shape ``(n_outputs,)``."""
        x, u = self._check(x, u)
        return call_into(self.type.output, self.params, t, x, u, self.n_outputs)

    def hold(self, t: float, x, u) -> np.ndarray:
        """New held-state values at the sample hit at time `t`, shape ``(n_held,)``."""
        x, u = self._check(x, u)
        return call_into(self.type.hold, self.params, t, x, u, self.n_held)

    def jacobian(self, t: float, x, u, eps: float = 1e-6) -> tuple:
        """``(A, B, C, D)`` of the block at ``(t, x, u)`` over its continuous states:
        the type's exact :meth:`Primitive.jacobian`, its matrices if it is linear, else
        forward differences of step `eps` (as ``control.linearize``)."""
        x, u = self._check(x, u)
        nc = self.n_continuous
        exact = self.type.jacobian(t, x, u, self.params)
        if exact is None and self.type.linear_matrices(self.params) is not None:
            A, B, C, D = (np.atleast_2d(np.asarray(m, float))
                          for m in self.type.linear_matrices(self.params))
            exact = (A.reshape(self.n_states, self.n_states)[:nc, :nc],
                     B.reshape(self.n_states, self.n_inputs)[:nc],
                     C.reshape(self.n_outputs, self.n_states)[:, :nc],
                     D.reshape(self.n_outputs, self.n_inputs))
        if exact is not None:
            return tuple(np.asarray(m, float) for m in exact)
        dx0, y0 = self.update(t, x, u)[:nc], self.output(t, x, u)
        A, C = np.zeros((nc, nc)), np.zeros((self.n_outputs, nc))
        B, D = np.zeros((nc, self.n_inputs)), np.zeros((self.n_outputs, self.n_inputs))
        for j in range(nc):
            shifted = x.copy()
            shifted[j] += eps
            A[:, j] = (self.update(t, shifted, u)[:nc] - dx0) / eps
            C[:, j] = (self.output(t, shifted, u) - y0) / eps
        for j in range(self.n_inputs):
            shifted = u.copy()
            shifted[j] += eps
            B[:, j] = (self.update(t, x, shifted)[:nc] - dx0) / eps
            D[:, j] = (self.output(t, x, shifted) - y0) / eps
        return A, B, C, D

    def analysis_system(self, name: str | None = None):
        """The block as a linear analysis sees it: the type's ``analysis_matrices(p)``
        (a delay's Pade approximation) as a state-space system if it has them, else
        :meth:`system`."""
        matrices = getattr(self.type, "analysis_matrices", None)
        if matrices is None:
            return self.system(name)
        import control as ct    # python-control: when a system is asked for, not at load
        A, B, C, D = (np.atleast_2d(np.asarray(m, float)) for m in matrices(self.params))
        states = [f"approximation[{i}]" for i in range(A.shape[0])]
        return ct.ss(A, B, C, D, inputs=self.labels("inputs"),
                     outputs=self.labels("outputs"), states=states,
                     name=name or self.name)

    def analysis_initial_state(self) -> np.ndarray:
        """The initial state of :meth:`analysis_system` (zeros for an approximation)."""
        matrices = getattr(self.type, "analysis_matrices", None)
        if matrices is None:
            return self.initial_state()
        return np.zeros(np.atleast_2d(matrices(self.params)[0]).shape[0])

    def feedthrough_pairs(self) -> list[tuple[str, str]]:
        """``(output, input)`` pairs with a direct path from input to output."""
        return [(s.name, i) for s in self.outputs for i in s.feedthrough]

    def system(self, name: str | None = None):
        """The block as a python-control system with the block's signal names.

        Linear block types give a ``StateSpace`` system, the others a
        ``NonlinearIOSystem``. Parameters are baked in; held states have zero
        derivative (the simulator updates them at sample hits). `name` replaces the
        block's name as the system's name.

        Returns
        -------
        control.StateSpace or control.NonlinearIOSystem
        """
        import control as ct    # python-control: when a system is asked for, not at load
        names = dict(inputs=self.labels("inputs"), outputs=self.labels("outputs"),
                     name=name or self.name)
        if self.n_states:
            names["states"] = self.labels("states")
        matrices = self.type.linear_matrices(self.params)
        if matrices is not None:
            A, B, C, D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in matrices)
            A = A.reshape(self.n_states, self.n_states)
            B = B.reshape(self.n_states, self.n_inputs)
            C = C.reshape(self.n_outputs, self.n_states)
            D = D.reshape(self.n_outputs, self.n_inputs)
            return ct.ss(A, B, C, D, **names)
        kind, params = self.type, self.params
        n_continuous, n_held, n_outputs = self.n_continuous, self.n_held, self.n_outputs

        def updfcn(t, x, u, _params):
            return call_update(kind, params, t, _vector(x), _vector(u), n_continuous, n_held)

        def outfcn(t, x, u, _params):
            return call_into(kind.output, params, t, _vector(x), _vector(u), n_outputs)

        return ct.nlsys(updfcn if self.n_states else None, outfcn, **names)


def _vector(a) -> np.ndarray:
    return np.asarray(a, dtype=float).reshape(-1)


def call_into(function, p, t: float, x: np.ndarray, u: np.ndarray, n: int) -> np.ndarray:
    """``function(t, x, u, p, out)`` on a new array `out` of `n` elements, returned.

    `out` starts as NaN, so an element the function forgets to write shows as NaN (and
    a simulation reports it as non-finite, naming the block).
    """
    out = np.full(n, np.nan)
    function(t, x, u, p, out)
    return out


def call_update(kind, p, t: float, x: np.ndarray, u: np.ndarray, n_continuous: int,
                n_held: int) -> np.ndarray:
    """The derivative of all ``n_continuous + n_held`` states of a block of type
    `kind`: ``kind.update`` for the continuous ones, zero for the held ones."""
    dx = np.zeros(n_continuous + n_held)
    if n_continuous:
        dx[:n_continuous] = np.nan
        kind.update(t, x, u, p, dx[:n_continuous])
    return dx


def _slices(signals) -> dict[str, slice]:
    out, start = {}, 0
    for s in signals:
        out[s.name] = slice(start, start + s.size)
        start += s.size
    return out


def make_block(type_name: str | type[Primitive], name: str | None = None,
               params: dict | None = None, **overrides) -> Block:
    """Make a block of type `type_name` with validated parameters.

    Parameters
    ----------
    type_name : str or Primitive subclass
        The block type.
    name : str, optional
        The block's name in the model (default: the type name).
    params : dict, optional
        Parameter values; the others take their defaults.
    **overrides
        More parameter values, as keywords.

    Raises
    ------
    ParameterError
        For an unknown parameter name (with the closest names), a value of the wrong
        shape or outside its domain, or a missing required parameter.
    """
    kind = get_type(type_name) if isinstance(type_name, str) else type_name
    name = name or kind.type_name
    given = dict(params or {})
    given.update(overrides)
    declared = {p.name: p for p in kind.params}
    for key in given:
        if key not in declared:
            close = difflib.get_close_matches(key, list(declared), n=3, cutoff=0.5)
            hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
            known = ", ".join(declared) or "none"
            raise ParameterError(f"block {name!r} ({kind.type_name}): unknown parameter "
                                 f"{key!r}{hint} (known: {known})")
    values = [par.coerce(given.get(par.name, par.default), name) for par in kind.params]
    try:
        p = kind.make_params(values)
    except ParameterError as error:
        if not error.message.startswith("block "):
            error.message = f"block {name!r} ({kind.type_name}): {error.message}"
            error.args = (error.message,)
        raise
    specialize = getattr(kind, "specialize", None)
    if specialize is not None:          # a block type of its own (python_function)
        kind = specialize(p, name)
        p = kind.Params(*p)
    return Block(name=name, type=kind, params=p,
                 inputs=tuple(kind.input_signals(p)), outputs=tuple(kind.output_signals(p)),
                 states=tuple(kind.state_signals(p)), held_states=tuple(kind.held_signals(p)))


def sample_index(t: float, period: float) -> int:
    """Index k of the latest sample hit ``k * period <= t`` (robust to round-off).

    Times within 1e-9 of a period of a hit count as the hit, so ``t = k * h`` computed
    from an integer step counter maps to ``k`` even after rounding.
    """
    return int(math.floor(t / period + 1e-9))
