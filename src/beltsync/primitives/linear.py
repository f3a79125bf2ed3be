"""Linear time-invariant blocks: transfer function, state space, parallel PID.

Each gives its matrices through ``linear_matrices(p)`` (so ``Block.system()`` is a
python-control ``StateSpace``) and ``update``/``output`` functions that compute the same
``dx = A x + B u``, ``y = C x + D u`` element by element (loops that numba compiles to
plain arithmetic; the matrices the loops read are derived once, when a block is made). An output declares feedthrough from
``u`` only when ``D`` has a non-zero element.
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.floats import mat_vec, values
from beltsync.primitives.math import (
    BroadcastParameter,
    broadcast_size,
    element,
    feedthrough_if,
    sized,
)

__all__ = ["controllable_canonical", "TransferFunction", "StateSpace", "PID"]


# -- transfer function ---------------------------------------------------------------
def _normalised(num, den):
    """``(a, b)``: den[1:] / den[0] (n,) and num padded to n + 1 terms / den[0]."""
    den = np.asarray(den, dtype=np.float64)
    num = np.asarray(num, dtype=np.float64)
    n = den.size - 1
    b = np.zeros(n + 1)
    kept = min(num.size, n + 1)          # leading zeros beyond den's length drop out
    b[n + 1 - kept:] = num[num.size - kept:]
    return den[1:] / den[0], b / den[0]


def _frozen(a) -> np.ndarray:
    """`a` as a read-only float array (derived values are shared, never changed)."""
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def _mat_vec_into(out, A, v, accumulate: bool) -> None:
    """``out (+)= A @ v`` by loops: `A` of shape (rows, columns), no temporaries."""
    for row in range(out.size):
        acc = out[row] if accumulate else 0.0
        for column in range(v.size):
            acc += A[row, column] * v[column]
        out[row] = acc


def controllable_canonical(num, den):
    """State-space form of ``num(s) / den(s)`` in controllable canonical form.

    With ``a = den[1:] / den[0]`` and ``b`` = num padded to ``len(den)`` terms over
    ``den[0]``: ``A`` has first row ``-a`` and ones on the subdiagonal,
    ``B = e_1``, ``C = b[1:] - b[0] a``, ``D = b[0]``. The states are the
    derivatives s^(n-1) w, ..., w of w = u / den(s). This is MATLAB's and
    ``control.tf2ss``'s form for SISO systems.

    Parameters
    ----------
    num : array_like, shape (m,)
        Numerator coefficients, highest power first; leading zeros are allowed,
        ``m - (leading zeros) <= len(den)`` (proper).
    den : array_like, shape (n + 1,)
        Denominator coefficients, highest power first, ``den[0] != 0``.

    Returns
    -------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, 1)
    C : ndarray, shape (1, n)
    D : ndarray, shape (1, 1)
    """
    a, b = _normalised(num, den)
    n = a.size
    A = np.zeros((n, n))
    if n:
        A[0, :] = -a
        A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    if n:
        B[0, 0] = 1.0
    C = (b[1:] - b[0] * a).reshape(1, n)
    D = np.array([[b[0]]])
    return A, B, C, D


@register
class TransferFunction(Primitive):
    """SISO transfer function Y(s) = num(s) / den(s) U(s), proper.

    Coefficients are in descending powers of s (as ``control.tf``). The realisation is
    :func:`controllable_canonical`; state ``x`` has ``len(den) - 1`` elements and starts
    at ``initial``. Feedthrough only if the numerator has the denominator's degree.
    The default is Simulink's 1 / (s + 1).
    """

    type_name = "transfer_function"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="output"),)
    states = (Signal("x", description="controllable canonical states", initial="initial"),)
    params = (
        Parameter("num", (1.0,), description="numerator, highest power of s first",
                  shape=("*",)),
        Parameter("den", (1.0, 1.0), description="denominator, highest power of s first",
                  shape=("*",)),
        BroadcastParameter("initial", 0.0, description="x at t = 0", shape=("*",)),
    )
    derived = ("a", "c", "d")    # den[1:] / den[0]; C and D of the realisation

    @classmethod
    def check(cls, p) -> None:
        if p.den.size == 0 or p.den[0] == 0:
            raise ParameterError(f"parameter 'den' = {p.den.tolist()!r}: the leading "
                                 "coefficient must be non-zero")
        nonzero = np.flatnonzero(p.num)
        degree = p.num.size - 1 - nonzero[0] if nonzero.size else 0
        if degree > p.den.size - 1:
            raise ParameterError(
                f"parameter 'num' = {p.num.tolist()!r} has degree {degree}, above the "
                f"degree {p.den.size - 1} of 'den': the transfer function is improper")
        n_states = p.den.size - 1
        if p.initial.ndim and p.initial.size not in (1, n_states):
            raise ParameterError(f"parameter 'initial' = {p.initial.tolist()!r} has "
                                 f"{p.initial.size} elements; the realisation has "
                                 f"{n_states} states")

    @classmethod
    def state_signals(cls, p):
        return (sized(cls.states[0], p.den.size - 1),)

    @classmethod
    def output_signals(cls, p):
        D = cls.linear_matrices(p)[3]
        return (sized(cls.outputs[0], 1, feedthrough=feedthrough_if(D, ("u",))),)

    @classmethod
    def derive(cls, p) -> dict:
        a, _ = _normalised(p.num, p.den)
        _, _, C, D = controllable_canonical(p.num, p.den)
        return {"a": _frozen(a), "c": _frozen(C.ravel()), "d": float(D[0, 0])}

    @classmethod
    def linear_matrices(cls, p):
        return controllable_canonical(p.num, p.den)

    @staticmethod
    def update(t, x, u, p, dx):
        """dx/dt in controllable canonical form, shape (n,)."""
        n = p.a.size
        if n:
            acc = 0.0
            for j in range(n):
                acc += p.a[j] * x[j]
            for j in range(n - 1, 0, -1):
                dx[j] = x[j - 1]
            dx[0] = u[0] - acc

    @staticmethod
    def output(t, x, u, p, y):
        """y = (b[1:] - b[0] a) x + b[0] u, shape (1,)."""
        acc = 0.0
        for j in range(p.c.size):
            acc += p.c[j] * x[j]
        y[0] = acc + p.d * u[0]

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`update` and :meth:`output` in Python floats (:mod:`beltsync.
        primitives.floats`): the same sums in the same order."""
        a, c, d = p.a.tolist(), p.c.tolist(), float(p.d)

        def update(t, x, u, p, dx):
            if a:
                state = x.tolist()
                acc = 0.0
                for coefficient, value in zip(a, state):
                    acc += coefficient * value
                dx[:] = [float(u[0]) - acc, *state[:len(a) - 1]]

        def output(t, x, u, p, y):
            acc = 0.0
            for coefficient, value in zip(c, x.tolist()):
                acc += coefficient * value
            y[0] = acc + d * float(u[0])
        return {"update": update, "output": output}


# -- state space ---------------------------------------------------------------------
@register
class StateSpace(Primitive):
    """Linear state-space system: dx/dt = A x + B u, y = C x + D u, x(0) = initial.

    ``u`` has as many elements as ``B`` has columns, ``y`` as ``C`` has rows. ``D``
    (default 0) and ``initial`` (default 0) may be a single number, which fills every
    element.
    """

    type_name = "state_space"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="output"),)
    states = (Signal("x", description="state", initial="initial"),)
    params = (
        Parameter("A", None, description="state matrix (n, n)", shape=("*", "*")),
        Parameter("B", None, description="input matrix (n, m)", shape=("*", "*")),
        Parameter("C", None, description="output matrix (p, n)", shape=("*", "*")),
        BroadcastParameter("D", 0.0, description="feedthrough matrix (p, m) or a number",
                           shape=("*", "*")),
        BroadcastParameter("initial", 0.0, description="x at t = 0: n numbers or one",
                           shape=("*",)),
    )
    derived = ("D_full",)        # D broadcast to (rows of C, columns of B)

    @classmethod
    def check(cls, p) -> None:
        n = p.A.shape[0]

        def shape_error(name, want):
            value = getattr(p, name)
            raise ParameterError(f"parameter {name!r} has shape {value.shape}, expected "
                                 f"{want} (A is {p.A.shape[0]}x{p.A.shape[1]})")
        if p.A.shape[0] != p.A.shape[1] or n == 0:
            shape_error("A", "a square matrix")
        if p.B.shape[0] != n:
            shape_error("B", f"({n}, number of inputs)")
        if p.C.shape[1] != n:
            shape_error("C", f"(number of outputs, {n})")
        if p.D.ndim and p.D.shape != (p.C.shape[0], p.B.shape[1]):
            shape_error("D", f"({p.C.shape[0]}, {p.B.shape[1]}) = (rows of C, columns of B)")
        if p.initial.ndim and p.initial.size not in (1, n):
            raise ParameterError(f"parameter 'initial' = {p.initial.tolist()!r} has "
                                 f"{p.initial.size} elements; A has {n} states")

    @classmethod
    def input_signals(cls, p):
        return (sized(cls.inputs[0], p.B.shape[1]),)

    @classmethod
    def output_signals(cls, p):
        D = cls.linear_matrices(p)[3]
        return (sized(cls.outputs[0], p.C.shape[0], feedthrough=feedthrough_if(D, ("u",))),)

    @classmethod
    def state_signals(cls, p):
        return (sized(cls.states[0], p.A.shape[0]),)

    @classmethod
    def derive(cls, p) -> dict:
        return {"D_full": _frozen(np.broadcast_to(p.D, (p.C.shape[0], p.B.shape[1])))}

    @classmethod
    def linear_matrices(cls, p):
        D = np.broadcast_to(p.D, (p.C.shape[0], p.B.shape[1]))
        return np.array(p.A), np.array(p.B), np.array(p.C), np.array(D)

    @staticmethod
    def update(t, x, u, p, dx):
        """dx/dt = A x + B u, shape (n,)."""
        _mat_vec_into(dx, p.A, x[:p.A.shape[0]], False)
        _mat_vec_into(dx, p.B, u, True)

    @staticmethod
    def output(t, x, u, p, y):
        """y = C x + D u, shape (p,)."""
        _mat_vec_into(y, p.C, x[:p.A.shape[0]], False)
        _mat_vec_into(y, p.D_full, u, True)

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`update` and :meth:`output` in Python floats (:mod:`beltsync.
        primitives.floats`): the same sums in the same order."""
        n = p.A.shape[0]
        A, B, C, D = (np.asarray(m, dtype=np.float64).tolist()
                      for m in (p.A, p.B, p.C, p.D_full))

        def update(t, x, u, p, dx):
            dx[:] = mat_vec(A, x[:n].tolist(), B, u.tolist())

        def output(t, x, u, p, y):
            y[:] = mat_vec(C, x[:n].tolist(), D, u.tolist())
        return {"update": update, "output": output}


# -- PID -----------------------------------------------------------------------------
@register
class PID(Primitive):
    """Parallel PID on each element: C(s) = kp + ki / s + kd s / (tf s + 1).

    States: ``integral`` (d/dt = u) and ``filter``, the error through the low-pass
    1/(tf s + 1) (d/dt = (u - filter) / tf); then
    ``y = kp u + ki integral + kd (u - filter) / tf``. Start ``filter`` at u(0)
    (``initial_filter``) to avoid the derivative kick. ``tf`` defaults to 0.01 s,
    Simulink's PID default filter coefficient N = 100 1/s. Gains are per element.
    """

    type_name = "pid"
    inputs = (Signal("u", description="error (setpoint minus measurement)"),)
    outputs = (Signal("y", description="controller output"),)
    states = (
        Signal("integral", description="integral of u", initial="initial_integral"),
        Signal("filter", description="u low-pass filtered by 1/(tf s + 1)",
               initial="initial_filter"),
    )
    params = (
        BroadcastParameter("kp", 1.0, description="proportional gain", shape=("*",)),
        BroadcastParameter("ki", 0.0, unit="1/s", description="integral gain", shape=("*",)),
        BroadcastParameter("kd", 0.0, unit="s", description="derivative gain", shape=("*",)),
        BroadcastParameter("tf", 0.01, unit="s", description="derivative filter time "
                           "constant", domain="positive", shape=("*",)),
        BroadcastParameter("initial_integral", 0.0, description="integral at t = 0",
                           shape=("*",)),
        BroadcastParameter("initial_filter", 0.0, description="filter state at t = 0",
                           shape=("*",)),
        Parameter("size", 1, description="number of elements (or follow the gains)",
                  domain="positive_integer"),
    )
    _VALUES = ("kp", "ki", "kd", "tf", "initial_integral", "initial_filter")

    @classmethod
    def check(cls, p) -> None:
        broadcast_size(p, cls._VALUES)

    @classmethod
    def input_signals(cls, p):
        return (sized(cls.inputs[0], broadcast_size(p, cls._VALUES)),)

    @classmethod
    def output_signals(cls, p):
        D = cls.linear_matrices(p)[3]
        return (sized(cls.outputs[0], broadcast_size(p, cls._VALUES),
                      feedthrough=feedthrough_if(D, ("u",))),)

    @classmethod
    def state_signals(cls, p):
        n = broadcast_size(p, cls._VALUES)
        return tuple(sized(s, n) for s in cls.states)

    @classmethod
    def linear_matrices(cls, p):
        n = broadcast_size(p, cls._VALUES)

        def diag(v):
            return np.diag(np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)))
        zero = np.zeros((n, n))
        A = np.block([[zero, zero], [zero, -diag(1.0 / p.tf)]])
        B = np.vstack([np.eye(n), diag(1.0 / p.tf)])
        C = np.hstack([diag(p.ki), -diag(p.kd / p.tf)])
        D = diag(p.kp + p.kd / p.tf)
        return A, B, C, D

    @staticmethod
    def update(t, x, u, p, dx):
        """[d(integral)/dt, d(filter)/dt] = [u, (u - filter) / tf], shape (2 n,)."""
        n = u.size
        for i in range(n):
            dx[i] = u[i]
            dx[n + i] = (u[i] - x[n + i]) / element(p.tf, i)

    @staticmethod
    def output(t, x, u, p, y):
        """y = kp u + ki integral + kd (u - filter) / tf, shape (n,)."""
        n = u.size
        for i in range(n):
            y[i] = (element(p.kp, i) * u[i] + element(p.ki, i) * x[i]
                    + element(p.kd, i) * (u[i] - x[n + i]) / element(p.tf, i))

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`update` and :meth:`output` in Python floats (:mod:`beltsync.
        primitives.floats`): the same operations in the same order."""
        n = broadcast_size(p, cls._VALUES)
        kp, ki, kd, tf = (values(getattr(p, name), n) for name in ("kp", "ki", "kd", "tf"))

        def update(t, x, u, p, dx):
            error, state = u.tolist(), x.tolist()
            dx[:] = error + [(e - f) / tau for e, f, tau in zip(error, state[n:], tf)]

        def output(t, x, u, p, y):
            error, state = u.tolist(), x.tolist()
            y[:] = [P * e + I * integral + D * (e - f) / tau for P, I, D, tau, e, integral, f
                    in zip(kp, ki, kd, tf, error, state, state[n:])]
        return {"update": update, "output": output}
