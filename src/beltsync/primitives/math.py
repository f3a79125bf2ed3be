"""Generic maths blocks: saturation, gain, sum, product, filtered derivative (the
integrator is in :mod:`beltsync.primitives.integrator`).

Element counts
--------------
A block with a ``size`` parameter works element by element on vectors of ``n``
elements. Its value parameters (limits, initial values, time constants) are
:class:`BroadcastParameter`: each is one number or a list of numbers, and ``n`` is the
numpy broadcast of ``size`` and their lengths (each must be 1 or ``n``). So
``initial: [0, 1, 2]`` alone makes a 3-element integrator, and ``size: 3`` with
``initial: 0`` makes the same block with zero initial values.

A broadcast parameter is a 0-d array (one number) or an array of ``n``; the kernels
read element ``i`` with :func:`element`, and write their results element by element in
loops, which numba compiles to plain arithmetic (no temporary arrays).

This module is ``beltsync.primitives.math``; imports are absolute, so ``import math``
anywhere (also here) still gives the standard library.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register

__all__ = [
    "BroadcastParameter", "broadcast_size", "element", "sized", "feedthrough_if",
    "Saturation", "Gain", "GainParameter", "MULTIPLY", "Bias", "Sum", "Product", "Derivative", "divide",
    "hypot", "band_crossings",
]


# -- parameters that broadcast -------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class BroadcastParameter(Parameter):
    """A vector (``shape=("*",)``) or matrix (``("*", "*")``) parameter that also
    accepts a single number.

    A number is kept as a read-only 0-d float array; the block broadcasts it over the
    elements (numpy's rules). Everything else is checked as by :class:`Parameter`.
    """

    def _check_shape(self, array: np.ndarray, where: str) -> None:
        if array.ndim == 0:
            return
        if array.ndim != len(self.shape):
            kind = "a list of numbers" if len(self.shape) == 1 else "a list of rows"
            raise ParameterError(f"{where}: expected a number or {kind}, "
                                 f"got shape {array.shape}")
        if array.size == 0:
            raise ParameterError(f"{where}: expected at least one number, got an empty list")
        super()._check_shape(array, where)

    def describe(self) -> dict:
        """JSON-ready description; ``broadcast: true`` marks that a number is accepted."""
        out = super().describe()
        out["broadcast"] = True
        return out


def broadcast_size(p, names, size: str | None = "size") -> int:
    """Number of elements ``n`` shared by a block's signals and parameters.

    Parameters
    ----------
    p : namedtuple
        The block's parameters.
    names : sequence of str
        Value parameters (scalars or vectors) that must broadcast to ``n`` elements.
    size : str or None
        Name of the block's ``size`` parameter, or ``None`` if it has none.

    Returns
    -------
    int
        ``n``: the largest of ``size`` and the parameters' lengths.

    Raises
    ------
    ParameterError
        If a length is neither 1 nor ``n``; the message names both parameters.
    """
    lengths = {name: int(np.size(getattr(p, name))) for name in names}
    if size is not None:
        lengths[size] = int(getattr(p, size))
    n = max(lengths.values(), default=1)
    widest = max(lengths, key=lengths.get)
    for name, length in lengths.items():
        if length not in (1, n):
            value = np.asarray(getattr(p, name)).tolist()
            raise ParameterError(
                f"parameter {name!r} = {value!r} gives {length} elements but parameter "
                f"{widest!r} gives {n}; each must give 1 or the same number")
    return n


def element(a, i: int) -> float:
    """Element `i` of a broadcast parameter `a`: its one number, or ``a[i]``."""
    return a.flat[0] if a.size == 1 else a.flat[i]     # .flat: no copy, also compiled


def band_crossings(u, upper, lower, z) -> None:
    """The zero-crossing signals of a band ``[lower, upper]`` (broadcast parameters, as
    :func:`element` reads them): ``z = [u - upper, u - lower]``, shape (2 n,) for `u`
    of shape (n,); saturation's limits and dead_zone's region."""
    n = u.size
    for i in range(n):
        z[i] = u[i] - element(upper, i)
        z[n + i] = u[i] - element(lower, i)


def sized(signal: Signal, size: int, **changes) -> Signal:
    """`signal` with `size` elements (and any other field `changes`)."""
    return dataclasses.replace(signal, size=size, **changes)


def feedthrough_if(D, inputs: tuple[str, ...]) -> tuple[str, ...]:
    """`inputs` if the feedthrough matrix `D` has a non-zero element, else ``()``."""
    return tuple(inputs) if np.any(np.asarray(D) != 0) else ()


def _no_states(n_inputs: int, n_outputs: int):
    """``A, B, C`` of a static (stateless) linear block."""
    return np.zeros((0, 0)), np.zeros((0, n_inputs)), np.zeros((n_outputs, 0))


_SIZE = Parameter("size", 1, description="number of elements of each signal (or follow "
                  "the value parameters)", domain="positive_integer")


class Elementwise(Primitive):
    """Base of block types that act element by element on signals of one size.

    The size is the broadcast of the ``size`` parameter and the lengths of the value
    parameters named in ``_VALUES`` (:func:`broadcast_size`); every declared input,
    output, state and held state gets that many elements (:meth:`ports`; numbered
    ports and feedthrough as declared). Subclasses with more rules
    for their parameters extend :meth:`check` (calling this one first).
    """

    _VALUES: tuple = ()

    @classmethod
    def size(cls, p) -> int:
        """Number of elements of every signal, for parameters `p`."""
        return broadcast_size(p, cls._VALUES)

    @classmethod
    def check(cls, p) -> None:
        cls.size(p)

    @classmethod
    def ports(cls, signals, p, numbered=None):
        """Every port with :meth:`size` elements."""
        n = cls.size(p)
        return tuple(sized(s, n) for s in super().ports(signals, p, numbered))


# -- saturation ----------------------------------------------------------------------
@register
class Saturation(Elementwise):
    """Limit each element: y = min(max(u, lower), upper).

    ``lower`` and ``upper`` default to Simulink's -0.5 and 0.5 and are in the unit of
    ``u``; ``lower == upper`` is allowed (a constant output).
    """

    type_name = "saturation"
    inputs = (Signal("u", description="signal to limit"),)
    outputs = (Signal("y", description="limited signal", feedthrough=("u",)),)
    params = (
        BroadcastParameter("lower", -0.5, description="lower limit (unit of u)", shape=("*",)),
        BroadcastParameter("upper", 0.5, description="upper limit (unit of u)", shape=("*",)),
        _SIZE,
    )

    _VALUES = ("lower", "upper")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if np.any(p.lower > p.upper):
            raise ParameterError(f"parameter 'lower' = {p.lower.tolist()!r} exceeds "
                                 f"parameter 'upper' = {p.upper.tolist()!r}")

    @staticmethod
    def output(t, x, u, p, y):
        """y = min(max(u, lower), upper), shape (n,); a NaN input gives NaN."""
        for i in range(y.size):
            lower, upper, value = element(p.lower, i), element(p.upper, i), u[i]
            y[i] = lower if value < lower else (upper if value > upper else value)

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` in Python floats (:mod:`beltsync.primitives.floats`)."""
        from beltsync.primitives.floats import values
        n = cls.size(p)
        lows, highs = values(p.lower, n), values(p.upper, n)

        def output(t, x, u, p, y):
            y[:] = [lower if value < lower else (upper if value > upper else value)
                    for lower, upper, value in zip(lows, highs, u.tolist())]
        return {"output": output}

    crossing_text = "u at upper and at lower"

    @classmethod
    def crossing_count(cls, p) -> int:
        return 2 * cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """u - upper (n), then u - lower (n)."""
        band_crossings(u, p.upper, p.lower, z)

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """The limit the signs `s` of the crossings say, else u."""
        n = u.size
        for i in range(n):
            if s[i] > 0:
                y[i] = element(p.upper, i)
            elif s[n + i] < 0:
                y[i] = element(p.lower, i)
            else:
                y[i] = u[i]


# -- gain ----------------------------------------------------------------------------
#: How a gain multiplies (Simulink's "Multiplication"): element by element (K .* u),
#: the matrix product K u, or u as a row times K (u K).
MULTIPLY = ("element", "matrix", "row")


@dataclasses.dataclass(frozen=True)
class GainParameter(BroadcastParameter):
    """The gain K: a number, a list of numbers (element by element) or a matrix."""

    def _check_shape(self, array: np.ndarray, where: str) -> None:
        if array.ndim == 1:
            if array.size == 0:
                raise ParameterError(f"{where}: expected at least one number, got an "
                                     "empty list")
            return
        super()._check_shape(array, where)


@register
class Gain(Primitive):
    """Multiply by a gain: y = K .* u, K u or u K (``multiply``).

    ``multiply``, as Simulink's Gain: ``matrix`` (the default), y = K u: a matrix
    ``K`` of shape (rows, columns) takes ``u`` of ``columns`` elements to ``y`` of
    ``rows``; ``row``, y = u K with ``u`` a row of ``rows`` elements and ``y`` of
    ``columns``; ``element``, y_i = K_i u_i, ``K`` a number or a list (a matrix is
    read row after row), ``u`` and ``y`` of its length. A number ``K`` multiplies
    every element of ``u`` and ``y`` of ``size`` elements whatever ``multiply`` says;
    ``size`` must otherwise be 1 or the length ``u`` gets from ``K``.
    """

    type_name = "gain"
    inputs = (Signal("u", "n_in", description="input"),)
    outputs = (Signal("y", "n_out", description="K .* u, K u or u K", feedthrough=("u",),
                      direct_if="direct"),)
    params = (
        GainParameter("K", 1.0, description="gain: a number, a list (element by "
                      "element) or a matrix", shape=("*", "*")),
        _SIZE,
        Parameter("multiply", "matrix", description="element (K .* u), matrix (K u) or "
                  "row (u K)", domain="choice", choices=MULTIPLY),
    )
    #: input and output sizes; whether K has a non-zero element (feedthrough); the
    #: gains as the kernel reads them: one per element (``elementwise``) or the
    #: matrix of y = weights u
    derived = ("n_in", "n_out", "direct", "elementwise", "weights")

    @classmethod
    def check(cls, p) -> None:
        K = p.K
        if K.ndim == 1 and p.multiply != "element":
            raise ParameterError(f"parameter 'K' = {K.tolist()!r} is a list: multiply: "
                                 f"{p.multiply} needs a number or a matrix (a list of "
                                 "rows); a list multiplies with multiply: element")
        if K.ndim == 0:
            return
        length = {"element": K.size, "matrix": K.shape[-1], "row": K.shape[0]}[p.multiply]
        if p.size not in (1, length):
            what = {"element": "elements", "matrix": "columns", "row": "rows"}[p.multiply]
            raise ParameterError(f"parameter 'size' = {p.size} differs from the "
                                 f"{length} {what} of parameter 'K' (multiply: "
                                 f"{p.multiply})")

    @classmethod
    def derive(cls, p) -> dict:
        K = np.asarray(p.K, dtype=float)
        if K.ndim == 0 or p.multiply == "element":
            n = p.size if K.ndim == 0 else K.size
            weights, elementwise = np.ascontiguousarray(K.reshape(-1)), True
            n_in = n_out = n
        else:
            weights = np.ascontiguousarray(K if p.multiply == "matrix" else K.T)
            n_out, n_in = weights.shape
            elementwise = False
        weights.setflags(write=False)
        return {"n_in": int(n_in), "n_out": int(n_out), "direct": bool(np.any(K != 0)),
                "elementwise": elementwise, "weights": weights}

    @classmethod
    def shape(cls, p) -> tuple[int, int]:
        """``(n_outputs, n_inputs)`` of the block for parameters `p`."""
        return p.n_out, p.n_in

    @classmethod
    def linear_matrices(cls, p):
        if p.elementwise:
            D = np.diag(np.broadcast_to(p.weights, (p.n_in,)).astype(float))
        else:
            D = np.array(p.weights)
        return (*_no_states(p.n_in, p.n_out), D)

    @staticmethod
    def output(t, x, u, p, y):
        """y = K .* u (shape (n,)), or y = weights u (shape (rows of weights,))."""
        W = p.weights.flat            # a view: no copy, also compiled
        if p.elementwise:
            one = p.weights.size == 1
            for i in range(y.size):
                y[i] = (W[0] if one else W[i]) * u[i]
            return
        columns = u.size
        for row in range(y.size):
            acc = 0.0
            for column in range(columns):
                acc += W[row * columns + column] * u[column]
            y[row] = acc

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` in Python floats (:mod:`beltsync.primitives.floats`): the
        same products and sums in the same order."""
        from beltsync.primitives.floats import mat_vec
        if p.elementwise:
            weights = np.asarray(p.weights, dtype=np.float64).reshape(-1).tolist()
            if len(weights) == 1:
                gain = weights[0]

                def output(t, x, u, p, y):
                    y[:] = [gain * value for value in u.tolist()]
            else:
                def output(t, x, u, p, y):
                    y[:] = [gain * value for gain, value in zip(weights, u.tolist())]
            return {"output": output}
        rows = np.asarray(p.weights, dtype=np.float64).tolist()
        no_terms = [[]] * len(rows)

        def output(t, x, u, p, y):
            y[:] = mat_vec(rows, u.tolist(), no_terms, [])
        return {"output": output}


# -- bias ----------------------------------------------------------------------------
@register
class Bias(Elementwise):
    """Add a bias: y = u + bias (Simulink's Bias). Linear: D = I."""

    type_name = "bias"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="u + bias", feedthrough=("u",)),)
    params = (BroadcastParameter("bias", 0.0, description="offset added (unit of u)",
                                 shape=("*",)), _SIZE)
    _VALUES = ("bias",)

    @staticmethod
    def output(t, x, u, p, y):
        """y = u + bias, shape (n,)."""
        for i in range(y.size):
            y[i] = u[i] + element(p.bias, i)


# -- sum and product -----------------------------------------------------------------
def _check_operators(p, name: str, allowed: str) -> None:
    text = getattr(p, name)
    if not text or any(c not in allowed for c in text):
        raise ParameterError(f"parameter {name!r} = {text!r}: expected one or more of "
                             f"{' '.join(repr(c) for c in allowed)}, one per input")


def _factors(text: str, negative: str) -> np.ndarray:
    """The operator text as numbers: -1.0 where a character is `negative`, else 1.0."""
    factors = np.array([-1.0 if c == negative else 1.0 for c in text])
    factors.setflags(write=False)
    return factors


@register
class Sum(Primitive):
    """Add and subtract inputs: y = s1 u1 + s2 u2 + ..., one input per sign.

    ``signs`` is a text such as ``"+-+"``; input ``u<j>`` (numbered from 1, also when
    there is one sign) gets the j-th sign. Every input and ``y`` have ``size`` elements.
    """

    type_name = "sum"
    inputs = (Signal("u", "size", description="term", count="terms"),)
    outputs = (Signal("y", "size", description="signed sum of the inputs",
                      feedthrough=("u",)),)
    params = (
        Parameter("signs", "++", description="one '+' or '-' per input", domain="text"),
        _SIZE,
    )
    derived = ("factors", "terms")       # the signs as +-1.0, one per input; how many

    @classmethod
    def check(cls, p) -> None:
        _check_operators(p, "signs", "+-")

    @classmethod
    def derive(cls, p) -> dict:
        return {"factors": _factors(p.signs, "-"), "terms": len(p.signs)}

    @classmethod
    def linear_matrices(cls, p):
        signs = np.array([1.0 if c == "+" else -1.0 for c in p.signs])
        D = np.kron(signs[np.newaxis, :], np.eye(p.size))
        return (*_no_states(len(p.signs) * p.size, p.size), D)

    @staticmethod
    def output(t, x, u, p, y):
        """Signed sum of the inputs, shape (size,)."""
        n = y.size
        for i in range(n):
            acc = 0.0
            for j in range(p.factors.size):
                acc += p.factors[j] * u[j * n + i]
            y[i] = acc

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` in Python floats (:mod:`beltsync.primitives.floats`): the
        same products and sums in the same order."""
        factors, n = np.asarray(p.factors, dtype=np.float64).tolist(), p.size

        def output(t, x, u, p, y):
            inputs = u.tolist()
            out = []
            for i in range(n):
                acc = 0.0
                for j, factor in enumerate(factors):
                    acc += factor * inputs[j * n + i]
                out.append(acc)
            y[:] = out
        return {"output": output}


@register
class Product(Primitive):
    """Multiply and divide inputs element by element: y = u1 * u2 / u3 for ``"**/"``.

    ``ops`` is a text of ``*`` and ``/``, one per input ``u<j>`` (numbered from 1); a
    leading ``/`` gives the reciprocal of ``u1``. Division follows numpy: x/0 is +-inf,
    0/0 is nan (without a warning); the block never raises, as a kernel called
    with trial inputs must not.
    """

    type_name = "product"
    inputs = (Signal("u", "size", description="factor", count="factors"),)
    outputs = (Signal("y", "size", description="element-wise product / quotient of the "
                      "inputs", feedthrough=("u",)),)
    params = (
        Parameter("ops", "**", description="one '*' or '/' per input", domain="text"),
        _SIZE,
    )
    #: the operators as powers (1.0 for '*', -1.0 for '/'); how many
    derived = ("exponents", "factors")

    @classmethod
    def check(cls, p) -> None:
        _check_operators(p, "ops", "*/")

    @classmethod
    def derive(cls, p) -> dict:
        return {"exponents": _factors(p.ops, "/"), "factors": len(p.ops)}

    @staticmethod
    def output(t, x, u, p, y):
        """Element-wise product / quotient of the inputs, shape (size,)."""
        n = y.size
        for i in range(n):
            acc = 1.0
            for j in range(p.exponents.size):
                if p.exponents[j] > 0.0:
                    acc = acc * u[j * n + i]
                else:
                    acc = divide(acc, u[j * n + i])
            y[i] = acc

    @classmethod
    def jacobian(cls, t, x, u, p):
        """D: dy_i/du_j,i = e_j y_i / u_j,i, computed as the product of the other
        factors (exact also where an input is zero): -y_i / u_j,i for a divisor."""
        n, count = p.size, p.exponents.size
        factors = np.asarray(u, dtype=float).reshape(count, n)
        D = np.zeros((n, count * n))
        for j in range(count):
            others = np.ones(n)
            for k in range(count):
                if k != j:
                    others = others * factors[k] ** p.exponents[k]
            if p.exponents[j] > 0:
                slope = others
            else:
                slope = -others / factors[j] ** 2
            D[:, j * n:(j + 1) * n] = np.diag(slope)
        return np.zeros((0, 0)), np.zeros((0, count * n)), np.zeros((n, 0)), D


def divide(a: float, b: float) -> float:
    """a / b with numpy's rules for b = 0: +-inf, or nan for 0 / 0 (no exception)."""
    if b == 0.0:
        if a == 0.0 or a != a:
            return np.nan
        return np.inf if (a > 0.0) == (np.copysign(1.0, b) > 0.0) else -np.inf
    return a / b


def hypot(a: float, b: float) -> float:
    """sqrt(a^2 + b^2) without overflow or underflow in the squares: the C library's
    ``hypot``, the same bits on every engine. Block functions call this, never
    ``math.hypot``: CPython's ``math.hypot`` is an algorithm of its own, which differs
    from the C library's in the last bit for about 0.2 % of arguments, while numba's
    ``math.hypot`` and numpy's ``hypot`` (what this calls, in Python and compiled) are
    the C library's; a diagram would otherwise give other last bits on the python
    engine than compiled (tests/primitives/test_elementary_bits.py)."""
    return float(np.hypot(a, b))


# -- filtered derivative -------------------------------------------------------------
@register
class Derivative(Elementwise):
    """Filtered derivative of each element: Y(s) = s / (time_constant s + 1) U(s).

    State ``filter`` is the input through the low-pass 1/(tau s + 1):
    d(filter)/dt = (u - filter) / tau and y = (u - filter) / tau.

    Why filtered: Simulink's Derivative block differences the last two major time steps,
    which is not an ODE and depends on the solver's step; a pure s is improper, so it
    has no state-space form (no python-control system) and its gain grows without bound
    with frequency, turning sample-and-hold sensor noise into impulses. The filter gives
    the exact derivative below 1/tau rad/s and a finite gain 1/tau above. ``initial``
    is the filter state at t = 0: set it to u(0) to start with y(0) = 0 (no kick).
    """

    type_name = "derivative"
    inputs = (Signal("u", description="signal to differentiate"),)
    outputs = (Signal("y", description="filtered du/dt (unit of u per s)", feedthrough=("u",)),)
    states = (Signal("filter", description="u low-pass filtered by 1/(tau s + 1)",
                     initial="initial"),)
    params = (
        BroadcastParameter("time_constant", None, unit="s", description="filter time "
                           "constant tau (no default: it sets the bandwidth 1/tau)",
                           domain="positive", shape=("*",)),
        BroadcastParameter("initial", 0.0, description="initial filter state (unit of u)",
                           shape=("*",)),
        _SIZE,
    )
    _VALUES = ("time_constant", "initial")

    @classmethod
    def linear_matrices(cls, p):
        n = broadcast_size(p, cls._VALUES)
        rate = np.diag(np.broadcast_to(1.0 / p.time_constant, (n,)))
        return -rate, rate, -rate, rate

    @staticmethod
    def update(t, x, u, p, dx):
        """d(filter)/dt = (u - filter) / tau, shape (n,)."""
        for i in range(dx.size):
            dx[i] = (u[i] - x[i]) / element(p.time_constant, i)

    @staticmethod
    def output(t, x, u, p, y):
        """y = (u - filter) / tau, shape (n,)."""
        for i in range(y.size):
            y[i] = (u[i] - x[i]) / element(p.time_constant, i)
