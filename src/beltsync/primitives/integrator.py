"""The integrator, as Simulink's Integrator block: limits, external reset, initial
condition from an input, a state output.

Without options (no finite ``upper``/``lower``, ``reset: none``, ``initial_source:
internal``) it is the linear block dx/dt = u, y = x, x(0) = initial.

With options, each element ``i`` keeps, besides its continuous state ``x``, held
states refreshed at every *major step* (every solver step of a fixed-step run; every
located zero crossing and segment start of a variable-step run,
:mod:`beltsync.sim.crossings`):

``offset``
    the integrator's value is ``v = x - offset``; a reset or a limit sets ``offset`` so
    that ``v`` is the reset value or the limit (the continuous state itself never
    jumps, so every engine and solver takes the same state vector);
``mode``
    +1 held at ``upper``, -1 held at ``lower``, 0 integrating;
``last_reset``
    the reset input at the previous major step (edge detection);
``started``
    0 before the first major step, 1 after.

At a major step (``hold``), from the signals at its start: the reset input is compared
with its value at the previous major step (``rising``: from negative to zero or
positive, or from zero to positive; ``falling``: the mirror; ``either``; ``level``:
while it is not zero); on a reset, or at the first major step with
``initial_source: external``, ``v`` becomes the initial value (the ``x0`` input, else
``initial``); then ``v`` is clipped to ``[lower, upper]``, and the mode is +1 at
``upper`` unless ``u < 0``, -1 at ``lower`` unless ``u > 0``, else 0. Between major
steps the mode is fixed: dx/dt = 0 in a limit (and while a ``level`` reset is not
zero), else u; y = the limit in a limit, else ``clip(v, lower, upper)``.

So the reset acts at the major step after the edge (fixed-step: one step late at
most, as Simulink's fixed-step solvers; variable-step: the edge is a located zero
crossing, so the reset acts at its time), and leaving a limit waits for the next
major step as well.

``saturated`` (with a finite limit) is the mode: +1, -1 or 0. ``state``
(``state_output: true``) is ``v`` as the held states leave it: the same as ``y``
(Simulink's state port differs from ``y`` only at a reset's instant; here the reset's
inputs, ``x0`` among them, are read from the signals before the major step, so
``x0`` may be computed from ``y`` itself without an algebraic loop, and ``state`` is
there for diagrams drawn after Simulink's).

Linearization (python-control's forward differences about an operating point): the
modes are those of the operating point's held states, so at an operating point in a
limit the integrator contributes dx/dt = 0 and a constant output (zero derivative);
inside the limits it is 1/s.
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import BroadcastParameter, Elementwise, element, sized

__all__ = ["Integrator", "RESET_KINDS", "edge_seen"]

#: The ``reset`` choices, in the order of their codes (0: none).
RESET_KINDS = ("none", "rising", "falling", "either", "level")


def edge_seen(kind: int, last: float, now: float) -> bool:
    """Whether the change from `last` to `now` is an edge of kind `kind` (a code of
    :data:`RESET_KINDS`; ``level``: `now` is not zero)."""
    rising = (last < 0.0 and now >= 0.0) or (last == 0.0 and now > 0.0)
    falling = (last > 0.0 and now <= 0.0) or (last == 0.0 and now < 0.0)
    if kind == 1:
        return rising
    if kind == 2:
        return falling
    if kind == 3:
        return rising or falling
    if kind == 4:
        return now != 0.0
    return False


def _limit(name, default, description):
    return BroadcastParameter(name, default, description=description, shape=("*",),
                              infinite=True)


@register
class Integrator(Elementwise):
    """Integrate each element: dx/dt = u, y = x; with limits, reset, x0 input (Simulink).

    Options (module :mod:`beltsync.primitives.integrator`): ``upper``/``lower`` limit
    the integral (output ``saturated``: +1, -1, 0); ``reset`` (rising, falling, either,
    level) resets it to the initial value on input ``reset``; ``initial_source:
    external`` takes the initial value from input ``x0``; ``state_output: true`` adds
    output ``state``. With options, resets and limits act at major steps.
    """

    type_name = "integrator"
    inputs = (Signal("u", description="integrand"),)
    outputs = (Signal("y", description="integral of u (unit of u times s)"),)
    states = (Signal("x", description="integral of u (unit of u times s); with "
                     "options, the integral is x - offset", initial="initial"),)
    params = (
        BroadcastParameter("initial", 0.0, description="x at t = 0, and the value a "
                           "reset gives with initial_source internal (unit of u times s)",
                           shape=("*",)),
        Parameter("size", 1, description="number of elements of each signal (or follow "
                  "the value parameters)", domain="positive_integer"),
        _limit("upper", np.inf, "upper limit of the integral (unit of u times s); inf: "
               "none"),
        _limit("lower", -np.inf, "lower limit of the integral (unit of u times s); "
               "-inf: none"),
        Parameter("reset", "none", description="reset on input reset: none, rising, "
                  "falling, either or level", domain="choice", choices=RESET_KINDS),
        Parameter("initial_source", "internal", description="initial value from the "
                  "parameter initial (internal) or from input x0 (external)",
                  domain="choice", choices=("internal", "external")),
        Parameter("state_output", False, description="add output state (the integral)",
                  domain="bool"),
    )
    derived = ("count", "edge", "external", "limited", "extended")
    crossing_text = ("with options: the integral at upper and lower, the integrand in a "
                     "limit (leaving it), the reset input through zero")

    _VALUES = ("initial", "upper", "lower")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if np.any(np.asarray(p.lower) > np.asarray(p.upper)):
            raise ParameterError(f"parameter 'lower' = {np.asarray(p.lower).tolist()!r} "
                                 f"exceeds parameter 'upper' = "
                                 f"{np.asarray(p.upper).tolist()!r}")

    @classmethod
    def derive(cls, p) -> dict:
        limited = bool(np.any(np.isfinite(p.upper)) or np.any(np.isfinite(p.lower)))
        edge = RESET_KINDS.index(p.reset)
        external = p.initial_source == "external"
        return {"count": cls.size(p), "edge": edge, "external": external,
                "limited": limited,
                "extended": limited or edge != 0 or external or p.state_output}

    @classmethod
    def input_signals(cls, p):
        n = cls.size(p)
        signals = [sized(cls.inputs[0], n)]
        if p.reset != "none":
            signals.append(Signal("reset", n, description=f"reset input ({p.reset})"))
        if p.initial_source == "external":
            signals.append(Signal("x0", n, unit="-", description="initial value (unit "
                                  "of y), read at t = 0 and at each reset"))
        return tuple(signals)

    @classmethod
    def output_signals(cls, p):
        n = cls.size(p)
        signals = [sized(cls.outputs[0], n)]
        if _limited(p):
            signals.append(Signal("saturated", n, description="+1 at upper, -1 at lower, "
                                  "0 between"))
        if p.state_output:
            signals.append(Signal("state", n, description="the integral (as y)"))
        return tuple(signals)

    @classmethod
    def held_signals(cls, p):
        if not _extended(p):
            return ()
        n = cls.size(p)
        signals = [Signal("offset", n, description="x minus the integral (unit of y)"),
                   Signal("mode", n, description="+1 at upper, -1 at lower, 0 between")]
        if p.reset != "none":
            signals.append(Signal("last_reset", n, description="reset input at the "
                                  "previous major step"))
        signals.append(Signal("started", 1, description="1 after the first major step"))
        return tuple(signals)

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """offset 0; mode from ``initial`` against the limits; last_reset 0;
        started 0."""
        if not _extended(p):
            return np.zeros(0)
        n = cls.size(p)
        initial = np.broadcast_to(np.asarray(p.initial, float), (n,))
        upper = np.broadcast_to(np.asarray(p.upper, float), (n,))
        lower = np.broadcast_to(np.asarray(p.lower, float), (n,))
        mode = np.where(initial >= upper, 1.0, np.where(initial <= lower, -1.0, 0.0))
        last = np.zeros(n) if p.reset != "none" else np.zeros(0)
        return np.concatenate([np.zeros(n), mode, last, np.zeros(1)])

    @classmethod
    def held_every_step(cls, p) -> bool:
        return _extended(p)

    @classmethod
    def crossing_count(cls, p) -> int:
        if not _extended(p):
            return 0
        return cls.size(p) * (4 if p.reset != "none" else 3)

    @classmethod
    def linear_matrices(cls, p):
        if _extended(p):
            return None
        n = cls.size(p)
        return np.zeros((n, n)), np.eye(n), np.eye(n), np.zeros((n, n))

    @staticmethod
    def update(t, x, u, p, dx):
        """dx/dt = u, or 0 in a limit (and during a level reset), shape (n,)."""
        n = p.count
        for i in range(n):
            dx[i] = u[i]
            if p.extended:
                if x[2 * n + i] != 0.0 or (p.edge == 4 and u[n + i] != 0.0):
                    dx[i] = 0.0

    @staticmethod
    def output(t, x, u, p, y):
        """y (n), then saturated (n, with limits), then state (n, state_output)."""
        n = p.count
        for i in range(n):
            if not p.extended:
                y[i] = x[i]
                continue
            upper, lower = element(p.upper, i), element(p.lower, i)
            mode = x[2 * n + i]
            if mode > 0.5:
                value = upper
            elif mode < -0.5:
                value = lower
            else:
                value = x[i] - x[n + i]
                value = upper if value > upper else (lower if value < lower else value)
            y[i] = value
            k = n
            if p.limited:
                y[k + i] = mode
                k += n
            if p.state_output:
                y[k + i] = value

    @staticmethod
    def hold(t, x, u, p, xh):
        """The major step: reset, limits, mode (module docstring); xh = [offset (n),
        mode (n), last_reset (n, with a reset), started (1)]."""
        n = p.count
        reset_at = n * (3 if p.edge != 0 else 2)          # where `started` is, in xh
        started = x[n + reset_at] > 0.5
        x0_at = 2 * n if p.edge != 0 else n               # the x0 input in u
        for i in range(n):
            value = x[i] - x[n + i]
            reset = False
            if p.edge != 0:
                now = u[n + i]
                last = x[3 * n + i] if started else now
                reset = edge_seen(p.edge, last, now)
                xh[2 * n + i] = now
            if reset or (p.external and not started):
                value = u[x0_at + i] if p.external else element(p.initial, i)
            upper, lower = element(p.upper, i), element(p.lower, i)
            mode = 0.0
            if value >= upper:
                value = upper
                mode = 0.0 if u[i] < 0.0 else 1.0
            elif value <= lower:
                value = lower
                mode = 0.0 if u[i] > 0.0 else -1.0
            xh[i] = x[i] - value
            xh[n + i] = mode
        xh[reset_at] = 1.0

    @staticmethod
    def crossings(t, x, u, p, z):
        """Per element: v - upper, v - lower, u in a limit (1 elsewhere), the reset
        input (with a reset); v = x - offset. An infinite limit gives 1."""
        n = p.count
        for i in range(n):
            value = x[i] - x[n + i]
            upper, lower = element(p.upper, i), element(p.lower, i)
            z[i] = value - upper if upper < np.inf else 1.0
            z[n + i] = value - lower if lower > -np.inf else 1.0
            z[2 * n + i] = u[i] if x[2 * n + i] != 0.0 else 1.0
            if p.edge != 0:
                z[3 * n + i] = u[n + i]


def _limited(p) -> bool:
    return bool(np.any(np.isfinite(p.upper)) or np.any(np.isfinite(p.lower)))


def _extended(p) -> bool:
    return (_limited(p) or p.reset != "none" or p.initial_source == "external"
            or bool(p.state_output))
