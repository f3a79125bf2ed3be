"""Friction as a static function of a speed: Coulomb plus viscous.

The corner at zero speed (a jump of twice the Coulomb level) is evaluated at every
solver stage without zero-crossing detection (see :mod:`beltsync.primitives.nonlinear`);
a linearization at zero speed sees the viscous slope only (the jump has no derivative).
"""

from __future__ import annotations

from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import BroadcastParameter, Elementwise, element

__all__ = ["CoulombViscousFriction"]


@register
class CoulombViscousFriction(Elementwise):
    """Coulomb and viscous friction: y = sign(u) (offset + gain |u|) (Simulink's).

    ``offset`` is the Coulomb level (the force or torque at any non-zero speed),
    ``gain`` the viscous coefficient; y(0) = 0. Its exact Jacobian away from u = 0 is
    dy/du = gain (what python-control's differences give, see
    :mod:`beltsync.analysis.linearize`).
    """

    type_name = "coulomb_viscous_friction"
    inputs = (Signal("u", description="speed (the unit of the friction's argument)"),)
    outputs = (Signal("y", description="friction force or torque", feedthrough=("u",)),)
    params = (
        BroadcastParameter("offset", 1.0, description="Coulomb friction level (unit of "
                           "y)", domain="nonnegative", shape=("*",)),
        BroadcastParameter("gain", 1.0, description="viscous coefficient (unit of y per "
                           "unit of u)", domain="nonnegative", shape=("*",)),
        Parameter("size", 1, description="number of elements", domain="positive_integer"),
    )
    _VALUES = ("offset", "gain")

    @staticmethod
    def output(t, x, u, p, y):
        """y = sign(u) (offset + gain |u|), shape (n,)."""
        for i in range(y.size):
            v = u[i]
            magnitude = element(p.offset, i) + element(p.gain, i) * abs(v)
            y[i] = magnitude if v > 0.0 else (-magnitude if v < 0.0 else v * 0.0)
