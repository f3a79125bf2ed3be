"""Common nonlinearities: dead zone, quantizer, rate limiter, backlash, relay.

Discontinuities and zero crossings
----------------------------------
On the fixed-step solvers every block here is evaluated at each solver stage, exactly
as written, and a switch inside a step is not located: Simulink with zero-crossing
detection off. An ODE5 step across a corner (dead zone, quantizer step, relay switch)
is therefore only first-order accurate at that step; a smaller step (or a sampled
design, see :mod:`beltsync.primitives.discrete`) makes the error smaller. Each block
also declares its zero-crossing functions (``crossings``; the relay and dead zone
their mode-held outputs, ``mode_output``), which the variable-step solvers locate
(:mod:`beltsync.sim.crossings`).

Blocks with memory
------------------
The rate limiter, backlash and relay remember their last output (the relay its on/off
state) in a held state, refreshed at their sample hits ``k * sample_time``. Between
hits the output is computed, at every stage, from the input now and the remembered
value, so it has direct feedthrough. With ``sample_time`` equal to the solver's step
this is Simulink's behaviour (the memory is refreshed at every major step); a longer
sample time refreshes it less often. ``sample_time`` has no default, as the solver's
step is not known to a block: write the diagram's step parameter there.
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import BroadcastParameter, Elementwise, band_crossings, element

__all__ = ["round_half_away", "DeadZone", "Quantizer", "RateLimiter", "Backlash", "Relay"]

_SIZE = Parameter("size", 1, description="number of elements (or follow the value "
                  "parameters)", domain="positive_integer")


def _value(name, default, description, unit="-", domain="real"):
    return BroadcastParameter(name, default, unit=unit, description=description,
                              domain=domain, shape=("*",))


def _memory_period():
    return Parameter("sample_time", None, "s", "period of the memory's refresh (the "
                     "solver's step for Simulink's behaviour)", "positive")


def round_half_away(v: float) -> float:
    """`v` rounded to the nearest whole number, halves away from zero (Simulink's
    ``round``; numpy's ``round`` takes halves to even)."""
    if v >= 0.0:
        return np.floor(v + 0.5)          # np.floor: NaN and inf pass through
    return -np.floor(-v + 0.5)


def _ordered(p, low: str, high: str) -> None:
    a, b = np.asarray(getattr(p, low)), np.asarray(getattr(p, high))
    if np.any(a > b):
        raise ParameterError(f"parameter {low!r} = {a.tolist()!r} exceeds parameter "
                             f"{high!r} = {b.tolist()!r}")


# -- static ------------------------------------------------------------------------------
@register
class DeadZone(Elementwise):
    """Dead zone: y = 0 for start <= u <= end, u - end above, u - start below."""

    type_name = "dead_zone"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="input outside the dead zone, shifted to it",
                      feedthrough=("u",)),)
    params = (
        _value("start", -0.5, "lower end of the dead zone (unit of u)"),
        _value("end", 0.5, "upper end of the dead zone (unit of u)"),
        _SIZE,
    )
    _VALUES = ("start", "end")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        _ordered(p, "start", "end")

    @staticmethod
    def output(t, x, u, p, y):
        """y = u - end (u > end), u - start (u < start), else 0; shape (n,)."""
        for i in range(y.size):
            start, end, v = element(p.start, i), element(p.end, i), u[i]
            y[i] = v - end if v > end else (v - start if v < start else 0.0)

    crossing_text = "u at end and at start"

    @classmethod
    def crossing_count(cls, p) -> int:
        return 2 * cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """u - end (n), then u - start (n)."""
        band_crossings(u, p.end, p.start, z)

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """The region's formula, the region from the signs `s`."""
        n = u.size
        for i in range(n):
            if s[i] > 0:
                y[i] = u[i] - element(p.end, i)
            elif s[n + i] < 0:
                y[i] = u[i] - element(p.start, i)
            else:
                y[i] = 0.0


@register
class Quantizer(Elementwise):
    """Quantizer: y = q round(u / q), halves rounded away from zero (Simulink)."""

    type_name = "quantizer"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="u on the grid of multiples of q",
                      feedthrough=("u",)),)
    params = (_value("interval", 0.5, "quantization interval q (unit of u)",
                     domain="positive"), _SIZE)
    _VALUES = ("interval",)

    @staticmethod
    def output(t, x, u, p, y):
        """y = q round_half_away(u / q), shape (n,)."""
        for i in range(y.size):
            q = element(p.interval, i)
            y[i] = q * round_half_away(u[i] / q)

    crossing_text = "u at each step, (k + 1/2) q: cos(pi u / q)"

    @classmethod
    def crossing_count(cls, p) -> int:
        return cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """cos(pi u / q): zero exactly at the steps (k + 1/2) q."""
        for i in range(u.size):
            z[i] = np.cos(np.pi * u[i] / element(p.interval, i))


# -- with memory ---------------------------------------------------------------------------
def _rate_limited(v, last, elapsed, rising, falling):
    """`v` within ``[last + falling elapsed, last + rising elapsed]``."""
    lower, upper = last + falling * elapsed, last + rising * elapsed
    return lower if v < lower else (upper if v > upper else v)


@register
class RateLimiter(Elementwise):
    """Rate limiter: y(t) = clip(u(t), y_h + falling (t - t_h), y_h + rising (t - t_h)).

    ``(t_h, y_h)`` are the time and output of the latest hit (held states; before the
    first hit ``t_h = 0``, ``y_h = initial``, so y(0) = initial: set ``initial`` to
    u(0) to start without a ramp). Between hits the output is limited relative to the
    latest hit; with ``sample_time`` the solver's step, at the steps y changes by at
    most ``rising`` h up and ``-falling`` h down (Simulink's rate limiter).
    """

    type_name = "rate_limiter"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="rate-limited input", feedthrough=("u",)),)
    held_states = (
        Signal("y_held", description="output at the latest hit", initial="initial"),
        Signal("t_held", unit="s", description="time of the latest hit"),
    )
    sample_time = "sample_time"
    params = (
        _value("rising", 1.0, "largest rate of increase (unit of u per s), > 0",
               unit="1/s", domain="positive"),
        _value("falling", -1.0, "largest rate of decrease as a negative number (unit of "
               "u per s), < 0", unit="1/s"),
        _value("initial", 0.0, "output at t = 0 (unit of u)"),
        _SIZE,
        _memory_period(),
    )
    _VALUES = ("rising", "falling", "initial")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if np.any(np.asarray(p.falling) >= 0):
            raise ParameterError(f"parameter 'falling' = {np.asarray(p.falling).tolist()!r}"
                                 " must be negative (a rate of decrease)")

    @staticmethod
    def hold(t, x, u, p, xh):
        """[y(t), t] at a hit, shape (2 n,)."""
        n = u.size
        for i in range(n):
            xh[i] = _rate_limited(u[i], x[i], t - x[n + i], element(p.rising, i),
                                  element(p.falling, i))
            xh[n + i] = t

    @staticmethod
    def output(t, x, u, p, y):
        """The rate-limited input, shape (n,)."""
        n = u.size
        for i in range(n):
            y[i] = _rate_limited(u[i], x[i], t - x[n + i], element(p.rising, i),
                                 element(p.falling, i))

    crossing_text = "u at the rising and at the falling bound"

    @classmethod
    def crossing_count(cls, p) -> int:
        return 2 * cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """u - (y_h + rising (t - t_h)) (n), then u - (y_h + falling (t - t_h)) (n)."""
        n = u.size
        for i in range(n):
            elapsed = t - x[n + i]
            z[i] = u[i] - (x[i] + element(p.rising, i) * elapsed)
            z[n + i] = u[i] - (x[i] + element(p.falling, i) * elapsed)


def _backlash(v, last, half):
    """The output of a backlash of half width `half` driven to `v` from `last`."""
    if v > last + half:
        return v - half
    if v < last - half:
        return v + half
    return last


@register
class Backlash(Elementwise):
    """Backlash (play) of width w: y follows u - w/2 pushed up, u + w/2 pushed down.

    ``y = u - w/2`` if ``u > y_h + w/2``, ``u + w/2`` if ``u < y_h - w/2``, else ``y_h``,
    with ``y_h`` the output at the latest hit (held; ``initial`` before the first).
    """

    type_name = "backlash"
    inputs = (Signal("u", description="driving input"),)
    outputs = (Signal("y", description="driven output", feedthrough=("u",)),)
    held_states = (Signal("y_held", description="output at the latest hit",
                          initial="initial"),)
    sample_time = "sample_time"
    params = (
        _value("width", 1.0, "dead band width w (unit of u)", domain="nonnegative"),
        _value("initial", 0.0, "output at t = 0 (unit of u)"),
        _SIZE,
        _memory_period(),
    )
    _VALUES = ("width", "initial")

    @staticmethod
    def hold(t, x, u, p, xh):
        """y at a hit, shape (n,)."""
        for i in range(u.size):
            xh[i] = _backlash(u[i], x[i], 0.5 * element(p.width, i))

    @staticmethod
    def output(t, x, u, p, y):
        """y, shape (n,)."""
        for i in range(u.size):
            y[i] = _backlash(u[i], x[i], 0.5 * element(p.width, i))

    crossing_text = "u at y_h + w/2 and at y_h - w/2 (engaging either side)"

    @classmethod
    def crossing_count(cls, p) -> int:
        return 2 * cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """u - (y_h + w/2) (n), then u - (y_h - w/2) (n)."""
        n = u.size
        for i in range(n):
            half = 0.5 * element(p.width, i)
            z[i] = u[i] - (x[i] + half)
            z[n + i] = u[i] - (x[i] - half)


def _relay_state(v, last, on_point, off_point) -> float:
    if v >= on_point:
        return 1.0
    if v <= off_point:
        return 0.0
    return last


@register
class Relay(Elementwise):
    """Relay with hysteresis: on for u >= on_point, off for u <= off_point, else as it was.

    ``y = on_value`` when on, ``off_value`` when off. The state (1 on, 0 off) is held,
    refreshed at each hit; between hits it switches from the input now, so the output
    switches at the first stage past a switch point.
    """

    type_name = "relay"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="on_value or off_value", feedthrough=("u",)),)
    held_states = (Signal("on", description="1 when on, 0 when off, at the latest hit"),)
    sample_time = "sample_time"
    params = (
        _value("on_point", 0.5, "input at or above which the relay switches on"),
        _value("off_point", -0.5, "input at or below which it switches off"),
        _value("on_value", 1.0, "output when on"),
        _value("off_value", 0.0, "output when off"),
        Parameter("initially_on", False, description="state before the first hit",
                  domain="bool"),
        _SIZE,
        _memory_period(),
    )
    _VALUES = ("on_point", "off_point", "on_value", "off_value")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        _ordered(p, "off_point", "on_point")

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """1.0 (on) or 0.0 (off) per element, shape (n,)."""
        return np.full(cls.size(p), 1.0 if p.initially_on else 0.0)

    @staticmethod
    def hold(t, x, u, p, xh):
        """The on/off state at a hit, shape (n,)."""
        for i in range(u.size):
            xh[i] = _relay_state(u[i], x[i], element(p.on_point, i),
                                 element(p.off_point, i))

    @staticmethod
    def output(t, x, u, p, y):
        """on_value or off_value, shape (n,)."""
        for i in range(u.size):
            on = _relay_state(u[i], x[i], element(p.on_point, i), element(p.off_point, i))
            y[i] = element(p.on_value, i) if on > 0.5 else element(p.off_value, i)

    crossing_text = "u at off_point when on, at on_point when off"

    @classmethod
    def crossing_count(cls, p) -> int:
        return cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """u - off_point when on, u - on_point when off (Simulink's relay: the one
        switch point the state can leave by), shape (n,)."""
        for i in range(u.size):
            point = p.off_point if x[i] > 0.5 else p.on_point
            z[i] = u[i] - element(point, i)

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """on_value or off_value from the held state alone (switched at crossings)."""
        for i in range(u.size):
            y[i] = element(p.on_value, i) if x[i] > 0.5 else element(p.off_value, i)
