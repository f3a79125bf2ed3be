"""Waveform sources: sine wave, pulse generator, signal generator, chirp, repeating
sequence, digital clock.

Each output is a function of time alone, so a source has no state. Value parameters
(amplitude, bias, ...) broadcast over the elements as in
:mod:`beltsync.primitives.math` (``size`` or their lengths).

Sample-based sources (``sample_time`` > 0) hold the value of the latest hit
``t_k = k * sample_time``: they are the time-based waveform evaluated at
``t_k = sample_index(t, sample_time) * sample_time`` (Simulink's sample-based sine
computes the same samples by a recurrence; evaluated directly, no error builds up).
``sample_time = 0`` (the default) is time-based.

Time is the simulation time ``t`` (s); frequencies of ``sine_wave`` and
``signal_generator`` are in rad/s (Simulink's default unit), ``chirp``'s in Hz (as
Simulink's Chirp Signal).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register, sample_index
from beltsync.primitives.math import BroadcastParameter, Elementwise, element
from beltsync.primitives.sources import SEED_LIMIT, uniform_unit_into

__all__ = ["sample_instant", "SineWave", "PulseGenerator", "SignalGenerator", "Chirp",
           "RepeatingSequence", "DigitalClock", "WAVEFORMS", "TableParameter"]

_SIZE = Parameter("size", 1, description="number of output elements (or follow the "
                  "value parameters)", domain="positive_integer")
_SAMPLE_TIME = Parameter("sample_time", 0.0, unit="s", description="0: time-based; > 0: "
                         "hold the value of the latest hit k * sample_time",
                         domain="nonnegative")

#: The signal generator's waveforms, in the order of their derived codes.
WAVEFORMS = ("sine", "square", "sawtooth", "random")


def _value(name: str, default: float, description: str, domain: str = "real"):
    return BroadcastParameter(name, default, description=description, domain=domain,
                              shape=("*",))


@dataclasses.dataclass(frozen=True)
class TableParameter(Parameter):
    """A parameter that is a list of numbers (one column) or a list of rows."""

    def _check_shape(self, array: np.ndarray, where: str) -> None:
        if array.ndim not in (1, 2) or array.size == 0:
            raise ParameterError(f"{where}: expected a list of numbers or a list of "
                                 f"rows, got shape {array.shape}")


def sample_instant(t: float, sample_time: float) -> float:
    """`t` itself when `sample_time` is 0, else the latest hit ``k * sample_time <=
    t`` (s)."""
    if sample_time > 0.0:
        return sample_index(t, sample_time) * sample_time
    return t


@register
class SineWave(Elementwise):
    """Sine wave: y = amplitude * sin(frequency * t + phase) + bias (Simulink's).

    ``frequency`` in rad/s, ``phase`` in rad; with ``sample_time`` > 0 the value of
    the latest hit is held (sample-based). Linearized: no inputs, so nothing to
    linearize (its value enters as a time-varying source).
    """

    type_name = "sine_wave"
    outputs = (Signal("y", description="amplitude sin(frequency t + phase) + bias"),)
    params = (
        _value("amplitude", 1.0, "amplitude (unit of y)"),
        _value("bias", 0.0, "offset added (unit of y)"),
        BroadcastParameter("frequency", 1.0, unit="rad/s", description="angular "
                           "frequency", shape=("*",)),
        BroadcastParameter("phase", 0.0, unit="rad", description="phase at t = 0",
                           shape=("*",)),
        _SAMPLE_TIME,
        _SIZE,
    )
    _VALUES = ("amplitude", "bias", "frequency", "phase")

    @staticmethod
    def output(t, x, u, p, y):
        """The wave at `t` (or at the latest hit), shape (n,)."""
        s = sample_instant(t, p.sample_time)
        for i in range(y.size):
            y[i] = element(p.amplitude, i) * math.sin(
                element(p.frequency, i) * s + element(p.phase, i)) + element(p.bias, i)


@register
class PulseGenerator(Elementwise):
    """Pulse generator: amplitude for the first pulse_width % of each period from the
    phase delay on, else 0 (Simulink's time-based pulse generator).

    y = amplitude if t >= phase_delay and ((t - phase_delay) mod period) <
    pulse_width / 100 * period, else 0.
    """

    type_name = "pulse_generator"
    outputs = (Signal("y", description="amplitude during a pulse, else 0"),)
    params = (
        _value("amplitude", 1.0, "value during a pulse (unit of y)"),
        Parameter("period", 1.0, unit="s", description="time between pulse starts",
                  domain="positive"),
        Parameter("pulse_width", 50.0, unit="%", description="pulse length, percent of "
                  "the period (0 < width < 100)", domain="positive"),
        Parameter("phase_delay", 0.0, unit="s", description="start of the first pulse",
                  domain="nonnegative"),
        _SIZE,
    )
    _VALUES = ("amplitude",)

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if not p.pulse_width < 100.0:
            raise ParameterError(f"parameter 'pulse_width' = {p.pulse_width!r} must be "
                                 "below 100 (percent of the period)")

    @staticmethod
    def output(t, x, u, p, y):
        """The pulse train at `t`, shape (n,)."""
        on = False
        if t >= p.phase_delay:
            elapsed = t - p.phase_delay
            cycles = math.floor(elapsed / p.period + 1e-12)
            into = elapsed - cycles * p.period
            on = into < p.pulse_width / 100.0 * p.period
        for i in range(y.size):
            y[i] = element(p.amplitude, i) if on else 0.0


@register
class SignalGenerator(Elementwise):
    """Signal generator: a sine, square, sawtooth or random wave of an amplitude and
    frequency (rad/s).

    With the phase ``theta = frequency * t`` (rad) and ``c = theta / (2 pi)``:
    sine ``A sin(theta)``; square ``A`` for ``frac(c) < 1/2``, else ``-A``; sawtooth
    ``A (2 frac(c) - 1)`` (from -A up to A in each period); random: uniform in
    ``[-A, A)``, a new value at each hit of ``sample_time`` (required, > 0), seeded as
    ``uniform_noise`` (``seed``, the same numbers on every engine).
    """

    type_name = "signal_generator"
    outputs = (Signal("y", description="the waveform's value"),)
    params = (
        Parameter("waveform", "sine", description="sine, square, sawtooth or random",
                  domain="choice", choices=WAVEFORMS),
        _value("amplitude", 1.0, "peak value (unit of y)"),
        Parameter("frequency", 1.0, unit="rad/s", description="angular frequency (not "
                  "used by random)", domain="positive"),
        Parameter("seed", 0, description="random: stream number, 0 <= seed < 2**53",
                  domain="integer"),
        Parameter("sample_time", 0.0, unit="s", description="random: period of the "
                  "new values (> 0)", domain="nonnegative"),
        _SIZE,
    )
    derived = ("code",)
    _VALUES = ("amplitude",)

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if p.waveform == "random" and not p.sample_time > 0:
            raise ParameterError("parameter 'sample_time' must be positive for the "
                                 "random waveform")
        if not 0 <= p.seed < SEED_LIMIT:
            raise ParameterError(f"parameter 'seed' = {p.seed!r} must be in [0, 2**53)")

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": WAVEFORMS.index(p.waveform)}

    @staticmethod
    def output(t, x, u, p, y):
        """The waveform at `t`, shape (n,)."""
        if p.code == 3:
            k = max(sample_index(t, p.sample_time), 0)
            uniform_unit_into(p.seed, k, y)
            for i in range(y.size):
                y[i] = element(p.amplitude, i) * (2.0 * y[i] - 1.0)
            return
        theta = p.frequency * t
        cycle = theta / (2.0 * math.pi)
        fraction = cycle - math.floor(cycle)
        if p.code == 0:
            shape = math.sin(theta)
        elif p.code == 1:
            shape = 1.0 if fraction < 0.5 else -1.0
        else:
            shape = 2.0 * fraction - 1.0
        for i in range(y.size):
            y[i] = element(p.amplitude, i) * shape


@register
class Chirp(Elementwise):
    """Chirp: a sine whose frequency rises linearly from initial_frequency (Hz) at
    t = 0 to target_frequency (Hz) at target_time, and on at the same rate after.

    y = amplitude * sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T))), the instantaneous
    frequency f0 + (f1 - f0) t / T (Simulink's linear Chirp Signal).
    """

    type_name = "chirp"
    outputs = (Signal("y", description="the swept sine"),)
    params = (
        _value("amplitude", 1.0, "amplitude (unit of y)"),
        Parameter("initial_frequency", 0.1, unit="Hz", description="frequency at t = 0",
                  domain="nonnegative"),
        Parameter("target_time", 100.0, unit="s", description="time the target "
                  "frequency is reached", domain="positive"),
        Parameter("target_frequency", 1.0, unit="Hz", description="frequency at "
                  "target_time", domain="nonnegative"),
        _SIZE,
    )
    _VALUES = ("amplitude",)

    @staticmethod
    def output(t, x, u, p, y):
        """The chirp at `t`, shape (n,)."""
        rate = (p.target_frequency - p.initial_frequency) / p.target_time
        angle = 2.0 * math.pi * (p.initial_frequency * t + 0.5 * rate * t * t)
        wave = math.sin(angle)
        for i in range(y.size):
            y[i] = element(p.amplitude, i) * wave


@register
class RepeatingSequence(Primitive):
    """Repeating sequence: values at time points, linear in between, repeated with the
    period of the last time point (Simulink's Repeating Sequence).

    ``timepts`` start at 0 and do not decrease (two equal times make a jump: the
    later value holds from that time); ``values`` has one row per time point (a list
    of numbers for one output element, or rows of several). y(t) is the table at
    ``t mod timepts[-1]``.
    """

    type_name = "repeating_sequence"
    outputs = (Signal("y", "columns", description="the sequence's value"),)
    params = (
        Parameter("timepts", (0.0, 2.0), unit="s", description="time points of one "
                  "period, from 0, not decreasing", shape=("*",)),
        TableParameter("values", (0.0, 2.0), description="value at each time point "
                       "(a row per time point for several elements)", shape=("*", "*")),
    )
    derived = ("table", "columns")      # values as (time points, columns); columns

    @classmethod
    def check(cls, p) -> None:
        times = p.timepts
        values = np.asarray(p.values)
        rows = values.shape[0]
        if times.size < 2:
            raise ParameterError(f"parameter 'timepts' = {times.tolist()!r}: give at "
                                 "least two time points")
        if times[0] != 0.0 or np.any(np.diff(times) < 0) or not times[-1] > 0:
            raise ParameterError(f"parameter 'timepts' = {times.tolist()!r} must start "
                                 "at 0, not decrease and end after 0 (the period)")
        if rows != times.size:
            raise ParameterError(f"parameter 'values' has {rows} rows; expected one per "
                                 f"time point ({times.size})")

    @classmethod
    def derive(cls, p) -> dict:
        table = np.array(p.values, dtype=np.float64)
        if table.ndim == 1:
            table = table.reshape(-1, 1)
        table.setflags(write=False)
        return {"table": table, "columns": table.shape[1]}

    @staticmethod
    def output(t, x, u, p, y):
        """The table at t modulo the period, shape (columns,)."""
        times = p.timepts
        last = times.size - 1
        period = times[last]
        s = t - math.floor(t / period) * period
        j = 0
        while j < last - 1 and times[j + 1] <= s:      # the last j with t_j <= s
            j += 1
        span = times[j + 1] - times[j]
        f = (s - times[j]) / span if span > 0.0 else 1.0
        for i in range(y.size):
            y[i] = p.table[j, i] + f * (p.table[j + 1, i] - p.table[j, i])


@register
class DigitalClock(Primitive):
    """Digital clock: the time of the latest sample hit, y = k * sample_time."""

    type_name = "digital_clock"
    outputs = (Signal("y", unit="s", description="time of the latest hit"),)
    params = (Parameter("sample_time", 1.0, unit="s", description="period of the hits",
                        domain="positive"),)

    @staticmethod
    def output(t, x, u, p, y):
        """y = k * sample_time for k * sample_time <= t < (k + 1) * sample_time."""
        y[0] = sample_instant(t, p.sample_time)
