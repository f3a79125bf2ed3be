"""The moving belt: where the slot S is, how fast and which way it moves (Eqs. 21, 22, 24).

Geometry (world frame F0, SI units). The belt is a stadium-shaped loop of end-to-end
length ``L`` and turn radius ``rho``; its left straight is the line ``x = d``:

- ``S0 = (d, rho - L/2)`` to ``S1 = (d, L/2 - rho)``: left straight, moving ``+y``;
- ``S1`` to ``S2 = (d + 2 rho, L/2 - rho)``: upper arc, centre ``(d + rho, L/2 - rho)``;
- ``S2`` to ``S3 = (d + 2 rho, rho - L/2)``: right straight, moving ``-y``;
- ``S3`` back to ``S0``: lower arc, centre ``(d + rho, rho - L/2)``.

The loop is ``2 (L - 2 rho) + 2 pi rho`` long (``L`` is the end-to-end length, not the
loop length; docs/paper.md). The slot position is periodic in the arc length ``s`` with that
period, so the slot keeps going round for as long as a run lasts.

The paper parametrises the arcs by the belt rotation angle ``psi`` (Eq. 22, with the
lower-arc case corrected as in docs/paper.md):

- left straight ``psi = pi``; upper arc ``psi = pi - v_S (t - t1) / rho`` (pi -> 0);
- right straight ``psi = 0``; lower arc ``psi = 2 pi - v_S (t - t3) / rho`` (2 pi -> pi).

With these angles Eq. 21's arc positions ``x1 + rho [cos(psi) + 1]`` (upper) and
``x3 + rho [cos(psi) - 1]`` (lower), ``y_i + rho sin(psi)``, are the points of the arcs
as written: no sign change is needed. The unit tangent on both arcs is
``(sin psi, -cos psi)``, whose direction angle is ``psi - pi/2``; on the straights
``psi - pi/2`` is ``pi/2`` (left) and ``-pi/2`` (right). So the slot heading of Eq. 24
is ``gamma_b = psi - pi/2`` everywhere, reported wrapped to ``(-pi, pi]`` (it jumps from
``-pi`` to ``pi`` at the bottom of the lower arc, where the slot moves in ``-x``).
``pi`` is exact here, not the paper's 3.14 (beside Eq. 21).

Eq. 21's case conditions (``x0 <= x_S < x1`` with ``x0 = x1 = d``) cannot pick a
segment; the segment is chosen by the arc length instead, each segment half-open
``[start, end)``.
"""

from __future__ import annotations

import math

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register

__all__ = ["Belt", "loop_length", "slot_state", "wrap_angle"]

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Wrap an angle to ``(-pi, pi]``.

    Parameters
    ----------
    angle : float
        Angle (rad), any value.

    Returns
    -------
    float
        The same direction (rad), in ``(-pi, pi]``; angles already there are
        returned unchanged.
    """
    if -math.pi < angle <= math.pi:
        return angle
    wrapped = angle - TWO_PI * math.floor((angle + math.pi) / TWO_PI)
    if wrapped <= -math.pi:        # round-off at the ends of the interval
        wrapped += TWO_PI
    elif wrapped > math.pi:
        wrapped -= TWO_PI
    return wrapped


def loop_length(L, rho):
    """Length of the belt loop (m): two straights and two half circles.

    Parameters
    ----------
    L : float
        End-to-end length of the belt (m), ``L > 2 rho``.
    rho : float
        Turn radius (m), positive.

    Returns
    -------
    float
        ``2 (L - 2 rho) + 2 pi rho`` (m).
    """
    return 2.0 * (L - 2.0 * rho) + TWO_PI * rho


def slot_state(s, L, rho, d):
    """Where the slot is at arc length `s` along the loop from S0 (Eqs. 21, 22, 24).

    Parameters
    ----------
    s : float
        Arc length (m) travelled from ``S0 = (d, rho - L/2)``; any real value (the
        loop is closed, so `s` is taken modulo the loop length).
    L : float
        End-to-end length of the belt (m), ``L > 2 rho``.
    rho : float
        Turn radius (m), positive.
    d : float
        x of the left straight (m): distance from the arm base to the left centre line.

    Returns
    -------
    p_S : ndarray, shape (2,)
        Slot position (m).
    tangent : ndarray, shape (2,)
        Unit vector along the motion (-).
    psi : float
        Belt rotation angle of Eq. 22 (rad): pi, pi -> 0, 0, 2 pi -> pi on the four
        segments.
    heading : float
        Slot heading gamma_b = psi - pi/2 (Eq. 24, rad), wrapped to ``(-pi, pi]``.
    """
    p_S, tangent, psi, heading = _slot_state(s, L, rho, d)
    return np.array(p_S), np.array(tangent), psi, heading


def _slot_state(s, L, rho, d):
    """:func:`slot_state` with `p_S` and `tangent` as tuples (x, y): no arrays, so no
    allocations when compiled with numba."""
    straight = L - 2.0 * rho
    arc = math.pi * rho
    y_low = rho - 0.5 * L    # y0 = y3
    y_high = 0.5 * L - rho   # y1 = y2
    s = s % loop_length(L, rho)
    if s < straight:                           # S0 -> S1, left straight
        psi = math.pi
        p_S = (d, y_low + s)
        tangent = (0.0, 1.0)
    elif s < straight + arc:                   # S1 -> S2, upper arc
        psi = math.pi - (s - straight) / rho   # Eq. 22, second case
        p_S = (d + rho * (math.cos(psi) + 1.0),            # Eq. 21, x1 + rho[cos + 1]
               y_high + rho * math.sin(psi))
        tangent = (math.sin(psi), -math.cos(psi))
    elif s < 2.0 * straight + arc:             # S2 -> S3, right straight
        psi = 0.0
        p_S = (d + 2.0 * rho, y_high - (s - straight - arc))
        tangent = (0.0, -1.0)
    else:                                      # S3 -> S0, lower arc
        psi = TWO_PI - (s - 2.0 * straight - arc) / rho    # Eq. 22 as corrected
        p_S = (d + 2.0 * rho + rho * (math.cos(psi) - 1.0),  # x3 + rho[cos - 1]
               y_low + rho * math.sin(psi))
        tangent = (math.sin(psi), -math.cos(psi))
    heading = wrap_angle(psi - 0.5 * math.pi)  # Eq. 24 as corrected
    return p_S, tangent, psi, heading


@register
class Belt(Primitive):
    """Slot S on the moving belt: position, velocity, speed, heading and psi.

    The slot moves at constant speed ``speed`` (v_S) round the stadium loop described
    in the module docstring, starting at arc length ``start`` from S0 at t = 0; its
    arc length at time t (s) is ``start + speed * t``.
    """

    type_name = "belt"
    equations = "Eqs. 21, 22, 24"
    inputs = ()
    outputs = (
        Signal("position", 2, "m", "slot point S, (x_S, y_S) (Eq. 21)"),
        Signal("velocity", 2, "m/s", "slot velocity v_S along the belt"),
        Signal("speed", 1, "m/s", "slot speed v_S"),
        Signal("heading", 1, "rad", "slot heading gamma_b = psi - pi/2, in (-pi, pi] "
                                    "(Eq. 24)"),
        Signal("psi", 1, "rad", "belt rotation angle psi (Eq. 22)"),
    )
    params = (
        Parameter("L", 2.0, "m", "belt end-to-end length L (Table 1)", "positive"),
        Parameter("rho", 0.5, "m", "belt turn radius rho (Table 1)", "positive"),
        Parameter("d", 1.5, "m", "arm base to left belt centre line d (Table 1)",
                  "nonnegative"),
        Parameter("speed", 0.5, "m/s", "belt speed v_S", "nonnegative"),
        Parameter("start", 0.0, "m", "arc length along the loop from S0 at t = 0",
                  "nonnegative"),
    )

    @classmethod
    def check(cls, p) -> None:
        """The straights must have positive length: ``L > 2 rho``."""
        if not p.L > 2.0 * p.rho:
            raise ParameterError(f"parameter 'L' must exceed 2 * rho = {2.0 * p.rho!r} "
                                 f"(straights of positive length), got {p.L!r}")

    @staticmethod
    def output(t, x, u, p, y):
        """``[position (2), velocity (2), speed, heading, psi]`` at time `t` (s)."""
        p_S, tangent, psi, heading = _slot_state(p.start + p.speed * t, p.L, p.rho, p.d)
        y[0], y[1] = p_S[0], p_S[1]
        y[2], y[3] = p.speed * tangent[0], p.speed * tangent[1]
        y[4], y[5], y[6] = p.speed, heading, psi
