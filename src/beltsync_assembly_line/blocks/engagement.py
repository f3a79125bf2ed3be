"""Engagement geometry between the tip P and the slot S (Section 7, Eq. 25).

With the relative position ``r = p_S - p_P`` (m) and relative velocity
``w = v_S - v_P`` (m/s), all in the world frame F0:

- range ``R = |r|`` (m);
- line-of-sight angle ``lambda = atan2(r_y, r_x)`` (rad, in ``(-pi, pi]``): Eq. 25 with
  the four-quadrant arctangent (docs/paper.md);
- range rate ``R_dot = (r . w) / R`` (m/s);
- line-of-sight rate ``lambda_dot = (r_x w_y - r_y w_x) / R^2`` (rad/s).

At zero range the line of sight has no direction and the rates have no limit (the
range is not differentiable where it touches zero). The block then reports
``lambda = 0`` (``atan2(0, 0)``, with signed zeros removed so ``-0.0`` cannot give
``-pi``) and, whenever ``R <= zero_range``, ``R_dot = 0`` (the mean of the one-sided
derivatives ``-|w|`` and ``+|w|``) and ``lambda_dot = 0``. Above `zero_range` the
formulas are exact; ``lambda_dot`` is computed as ``(cross / R) / R`` so that ``R^2``
cannot underflow.
"""

from __future__ import annotations

import math


from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.math import hypot

__all__ = ["EngagementGeometry", "engagement"]


def engagement(p_P, v_P, p_S, v_S, zero_range=0.0):
    """Range, line-of-sight angle and their rates (Eq. 25).

    Parameters
    ----------
    p_P, v_P : array_like, shape (2,)
        Tip position (m) and velocity (m/s).
    p_S, v_S : array_like, shape (2,)
        Slot position (m) and velocity (m/s).
    zero_range : float, optional
        Range (m) at or below which the rates are reported as zero; default 0.

    Returns
    -------
    range_ : float
        ``|p_S - p_P|`` (m).
    los_angle : float
        ``atan2(y_S - y_P, x_S - x_P)`` (rad), ``0`` at zero range.
    range_rate : float
        d(range)/dt (m/s).
    los_rate : float
        d(los_angle)/dt (rad/s).
    """
    r_x = p_S[0] - p_P[0] + 0.0        # + 0.0 turns -0.0 into 0.0 for atan2
    r_y = p_S[1] - p_P[1] + 0.0
    w_x = v_S[0] - v_P[0]
    w_y = v_S[1] - v_P[1]
    range_ = hypot(r_x, r_y)
    los_angle = math.atan2(r_y, r_x)   # Eq. 25 (four-quadrant)
    if range_ <= zero_range or range_ == 0.0:
        return range_, los_angle, 0.0, 0.0
    range_rate = (r_x * w_x + r_y * w_y) / range_
    los_rate = ((r_x * w_y - r_y * w_x) / range_) / range_
    return range_, los_angle, range_rate, los_rate


@register
class EngagementGeometry(Primitive):
    """Range and line of sight from the tip P to the slot S, and their rates."""

    type_name = "engagement_geometry"
    equations = "Eq. 25"
    inputs = (
        Signal("tip_position", 2, "m", "tip position p_P = (x_P, y_P)"),
        Signal("tip_velocity", 2, "m/s", "tip velocity v_P"),
        Signal("slot_position", 2, "m", "slot position p_S = (x_S, y_S)"),
        Signal("slot_velocity", 2, "m/s", "slot velocity v_S"),
    )
    outputs = (
        Signal("range", 1, "m", "range |r_S/P|",
               feedthrough=("tip_position", "slot_position")),
        Signal("los_angle", 1, "rad", "line-of-sight angle lambda (Eq. 25), in (-pi, pi]",
               feedthrough=("tip_position", "slot_position")),
        Signal("range_rate", 1, "m/s", "d|r_S/P|/dt (0 at zero range)",
               feedthrough=("tip_position", "tip_velocity", "slot_position",
                            "slot_velocity")),
        Signal("los_rate", 1, "rad/s", "d(lambda)/dt (0 at zero range)",
               feedthrough=("tip_position", "tip_velocity", "slot_position",
                            "slot_velocity")),
    )
    params = (
        Parameter("zero_range", 1e-12, "m", "range at or below which range_rate and "
                  "los_rate are reported as 0 (the line of sight is undefined)",
                  "nonnegative"),
    )

    @staticmethod
    def output(t, x, u, p, y):
        """``[range, los_angle, range_rate, los_rate]``."""
        y[0], y[1], y[2], y[3] = engagement(u[0:2], u[2:4], u[4:6], u[6:8], p.zero_range)

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` on lists of Python floats
        (:func:`beltsync.primitives.floats.on_lists`: it indexes and slices only)."""
        from beltsync.primitives.floats import on_lists
        return on_lists(output=cls.output)
