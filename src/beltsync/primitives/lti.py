"""``lti``: a linear time-invariant system given as a transfer function, zeros and
poles, or state space; continuous (``dt: 0``) or discrete (``dt`` its sample time).

In a diagram file the system is data: ``form: tf`` with ``num`` and ``den`` (highest
power first, of s or of z), ``form: zpk`` with ``zeros``, ``poles`` and ``gain``
(roots as in :mod:`beltsync.primitives.zeros_poles`), or ``form: ss`` with ``A``, ``B``,
``C``, ``D``. From Python any python-control LTI object becomes those parameters
(:func:`lti_params`; ``Diagram.add("plant", "lti", system=control.tf(...))``).

A continuous system is realised as ``state_space`` (continuous states, linearized
exactly); a discrete one as ``discrete_state_space`` (held states, hits at ``k dt``,
starting from rest: ``control.forced_response`` of the same system), on the sampled
base of :mod:`beltsync.primitives.sampled`.
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.linear import controllable_canonical
from beltsync.primitives.math import BroadcastParameter
from beltsync.primitives.zeros_poles import RootsParameter, roots_of

__all__ = ["LTI", "FORMS", "lti_params"]

#: The forms of the system's data.
FORMS = ("tf", "zpk", "ss")


def lti_params(system) -> dict:
    """The ``lti`` parameters (``form: ss``, A, B, C, D, dt) of a python-control LTI
    object (``TransferFunction``, ``StateSpace``; continuous or discrete).

    Raises
    ------
    ParameterError
        For an object that is no LTI system, or a discrete one of unspecified sample
        time (``dt=True``).
    """
    import control as ct
    if not isinstance(system, (ct.TransferFunction, ct.StateSpace)):
        raise ParameterError(f"parameter 'system': expected a python-control "
                             f"TransferFunction or StateSpace, got {type(system).__name__}")
    if system.dt is True:
        raise ParameterError("parameter 'system': a discrete system without a sample "
                             "time (dt=True); give dt in seconds")
    ss = ct.ss(system)
    return {"form": "ss", "A": np.asarray(ss.A).tolist(), "B": np.asarray(ss.B).tolist(),
            "C": np.asarray(ss.C).tolist(), "D": np.asarray(ss.D).tolist(),
            "dt": float(system.dt or 0.0)}


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@register
class LTI(Primitive):
    """Linear time-invariant system from tf, zpk or ss data (or a python-control
    object from Python), continuous (dt = 0) or discrete (dt > 0, held between hits).

    Continuous: dx/dt = A x + B u, y = C x + D u (x(0) = 0). Discrete: x_(k+1) =
    A x_k + B u_k, y_k = C x_k + D u_k at the hits k dt, from rest. tf and zpk data
    are realised in controllable canonical form (SISO).
    """

    type_name = "lti"
    inputs = (Signal("u", "n_inputs", description="input"),)
    outputs = (Signal("y", "n_outputs", description="output"),)
    states = (Signal("x", "n_states", description="state"),)
    held_states = (Signal("next", "n_states", description="the state of the next hit"),
                   Signal("y_held", "n_outputs", description="output y_k"))
    params = (
        Parameter("form", "tf", description="which data give the system: tf, zpk or ss",
                  domain="choice", choices=FORMS),
        Parameter("num", (1.0,), description="tf: numerator, highest power first",
                  shape=("*",)),
        Parameter("den", (1.0, 1.0), description="tf: denominator, highest power first",
                  shape=("*",)),
        RootsParameter("zeros", (), description="zpk: zeros (numbers, or rows [re, im])",
                       shape=("*",)),
        RootsParameter("poles", (-1.0,), description="zpk: poles (numbers, or rows "
                       "[re, im])", shape=("*",)),
        Parameter("gain", 1.0, description="zpk: gain"),
        Parameter("A", ((-1.0,),), description="ss: state matrix (n, n)",
                  shape=("*", "*")),
        Parameter("B", ((1.0,),), description="ss: input matrix (n, m)", shape=("*", "*")),
        Parameter("C", ((1.0,),), description="ss: output matrix (p, n)",
                  shape=("*", "*")),
        BroadcastParameter("D", 0.0, description="ss: feedthrough matrix (p, m) or a "
                           "number", shape=("*", "*")),
        Parameter("dt", 0.0, unit="s", description="0: continuous; > 0: discrete with "
                  "this sample time", domain="nonnegative"),
    )
    sample_time = "dt"
    derived = ("Am", "Bm", "Cm", "Dm", "n_states", "n_inputs", "n_outputs", "discrete")

    @classmethod
    def check(cls, p) -> None:
        if p.form == "tf":
            if p.den.size == 0 or p.den[0] == 0:
                raise ParameterError(f"parameter 'den' = {p.den.tolist()!r}: the leading "
                                     "coefficient must be non-zero")
            nonzero = np.flatnonzero(p.num)
            degree = p.num.size - 1 - nonzero[0] if nonzero.size else 0
            if degree > p.den.size - 1:
                raise ParameterError(f"parameter 'num' = {p.num.tolist()!r} has a higher "
                                     "degree than 'den': the system is improper")
        elif p.form == "zpk" and roots_of(p.zeros).size > roots_of(p.poles).size:
            raise ParameterError("parameter 'zeros': more zeros than poles: the system "
                                 "is improper")
        elif p.form == "ss":
            n = p.A.shape[0]
            if p.A.shape != (n, n) or p.B.shape[0] != n or p.C.shape[1] != n:
                raise ParameterError(f"parameters 'A', 'B', 'C' have shapes {p.A.shape}, "
                                     f"{p.B.shape}, {p.C.shape}: expected (n, n), (n, m), "
                                     "(p, n)")
            if p.D.ndim and p.D.shape != (p.C.shape[0], p.B.shape[1]):
                raise ParameterError(f"parameter 'D' has shape {p.D.shape}, expected "
                                     f"({p.C.shape[0]}, {p.B.shape[1]})")

    @classmethod
    def derive(cls, p) -> dict:
        if p.form == "ss":
            A, B, C = np.array(p.A), np.array(p.B), np.array(p.C)
            D = np.broadcast_to(p.D, (C.shape[0], B.shape[1]))
        else:
            if p.form == "tf":
                num, den = p.num, p.den
            else:
                num = p.gain * np.real(np.poly(roots_of(p.zeros))) if roots_of(
                    p.zeros).size else np.array([p.gain])
                den = np.real(np.poly(roots_of(p.poles)))
            A, B, C, D = controllable_canonical(num, den)
        return {"Am": _frozen(A), "Bm": _frozen(B), "Cm": _frozen(C), "Dm": _frozen(D),
                "n_states": A.shape[0], "n_inputs": B.shape[1], "n_outputs": C.shape[0],
                "discrete": bool(p.dt > 0)}

    @classmethod
    def output_signals(cls, p):
        # D != 0: u feeds through (continuously; discrete: at a hit, y_k = C x_k + D u_k)
        signal = cls.outputs[0].sized_for(p)
        if np.any(p.Dm != 0):
            return (Signal(signal.name, signal.size, signal.unit, signal.description,
                           feedthrough=("u",)),)
        return (signal,)

    @classmethod
    def state_signals(cls, p):
        return () if p.discrete or not p.n_states else (cls.states[0].sized_for(p),)

    @classmethod
    def held_signals(cls, p):
        if not p.discrete:
            return ()
        held = tuple(s.sized_for(p) for s in cls.held_states)
        return held if p.n_states else held[1:]

    @classmethod
    def linear_matrices(cls, p):
        if p.discrete:
            return None      # a discrete system's held states are constants to an ODE
        return np.array(p.Am), np.array(p.Bm), np.array(p.Cm), np.array(p.Dm)

    @staticmethod
    def update(t, x, u, p, dx):
        """dx/dt = A x + B u (continuous), shape (n,)."""
        for r in range(dx.size):
            acc = 0.0
            for c in range(p.n_states):
                acc += p.Am[r, c] * x[c]
            for c in range(u.size):
                acc += p.Bm[r, c] * u[c]
            dx[r] = acc

    @staticmethod
    def hold(t, x, u, p, xh):
        """[x_(k+1), y_k] at a hit (discrete), shape (n + outputs,)."""
        n = p.n_states
        for r in range(p.n_outputs):
            acc = 0.0
            for c in range(n):
                acc += p.Cm[r, c] * x[c]
            for c in range(u.size):
                acc += p.Dm[r, c] * u[c]
            xh[n + r] = acc
        for r in range(n):
            acc = 0.0
            for c in range(n):
                acc += p.Am[r, c] * x[c]
            for c in range(u.size):
                acc += p.Bm[r, c] * u[c]
            xh[r] = acc

    @staticmethod
    def output(t, x, u, p, y):
        """Continuous: y = C x + D u; discrete: the held y_k; shape (outputs,)."""
        n = p.n_states
        if p.discrete:
            for r in range(y.size):
                y[r] = x[n + r]
            return
        for r in range(y.size):
            acc = 0.0
            for c in range(n):
                acc += p.Cm[r, c] * x[c]
            for c in range(u.size):
                acc += p.Dm[r, c] * u[c]
            y[r] = acc
