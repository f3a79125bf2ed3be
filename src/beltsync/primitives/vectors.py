"""Vector operations: dot product, selector, Cartesian and polar coordinates.

Element selection on wires (``arm.theta[0]``) picks elements of one port; ``selector``
does it as a block of its own, with indices from the parameters (so a ``--set`` or a
sweep can change them), and may repeat and reorder elements.
"""

from __future__ import annotations

import math

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.math import hypot

__all__ = ["DotProduct", "Selector", "CartesianToPolar", "PolarToCartesian"]


@register
class DotProduct(Primitive):
    """Dot product: y = sum_i u1_i u2_i of two vectors of ``size`` elements.

    Exact Jacobian (:meth:`jacobian`): dy/du1 = u2^T, dy/du2 = u1^T.
    """

    type_name = "dot_product"
    inputs = (Signal("u1", "size", description="first vector"),
              Signal("u2", "size", description="second vector"))
    outputs = (Signal("y", description="u1 . u2", feedthrough=("u1", "u2")),)
    params = (Parameter("size", 3, description="number of elements of u1 and u2",
                        domain="positive_integer"),)

    @staticmethod
    def output(t, x, u, p, y):
        """y = u1 . u2, shape (1,)."""
        n = p.size
        acc = 0.0
        for i in range(n):
            acc += u[i] * u[n + i]
        y[0] = acc

    @classmethod
    def jacobian(cls, t, x, u, p):
        """D = [u2^T, u1^T] (no states)."""
        n = p.size
        u = np.asarray(u, dtype=float)
        D = np.concatenate([u[n:], u[:n]]).reshape(1, 2 * n)
        return np.zeros((0, 0)), np.zeros((0, 2 * n)), np.zeros((1, 0)), D


@register
class Selector(Primitive):
    """Selector: y = u[indices], elements picked by 0-based index (repeats and any order
    allowed), from u of ``input_size`` elements.

    Linear: D has a 1 at (j, indices[j]).
    """

    type_name = "selector"
    inputs = (Signal("u", "input_size", description="vector to pick from"),)
    outputs = (Signal("y", "n_selected", description="the picked elements",
                      feedthrough=("u",)),)
    params = (
        Parameter("indices", (0,), description="0-based indices of the elements to "
                  "pick, in output order", domain="integer", shape=("*",)),
        Parameter("input_size", 1, description="number of elements of u",
                  domain="positive_integer"),
    )
    derived = ("n_selected", "picks")

    @classmethod
    def check(cls, p) -> None:
        indices = np.asarray(p.indices)
        if indices.size == 0:
            raise ParameterError("parameter 'indices' is empty: pick at least one element")
        bad = indices[(indices < 0) | (indices >= p.input_size)]
        if bad.size:
            raise ParameterError(f"parameter 'indices' = {indices.astype(int).tolist()!r}: "
                                 f"index {int(bad[0])} is outside 0 .. "
                                 f"{p.input_size - 1} (input_size {p.input_size})")

    @classmethod
    def derive(cls, p) -> dict:
        picks = np.asarray(p.indices, dtype=np.int64).copy()
        picks.setflags(write=False)
        return {"n_selected": int(picks.size), "picks": picks}

    @classmethod
    def linear_matrices(cls, p):
        D = np.zeros((p.n_selected, p.input_size))
        D[np.arange(p.n_selected), p.picks] = 1.0
        return (np.zeros((0, 0)), np.zeros((0, p.input_size)),
                np.zeros((p.n_selected, 0)), D)

    @staticmethod
    def output(t, x, u, p, y):
        """y[j] = u[indices[j]], shape (number of indices,)."""
        for j in range(y.size):
            y[j] = u[p.picks[j]]


@register
class CartesianToPolar(Primitive):
    """Cartesian to polar: radius = hypot(x, y), angle = atan2(y, x) in (-pi, pi].

    Exact Jacobian away from the origin: d(radius) = (x dx + y dy) / r,
    d(angle) = (x dy - y dx) / r^2.
    """

    type_name = "cartesian_to_polar"
    inputs = (Signal("x", description="x coordinate"), Signal("y", description="y coordinate"))
    outputs = (Signal("radius", description="distance from the origin (unit of x)",
                      feedthrough=("x", "y")),
               Signal("angle", unit="rad", description="atan2(y, x)", feedthrough=("x", "y")))

    @staticmethod
    def output(t, x, u, p, y):
        """[radius, angle], shape (2,)."""
        y[0] = hypot(u[0], u[1])
        y[1] = math.atan2(u[1], u[0])


@register
class PolarToCartesian(Primitive):
    """Polar to Cartesian: x = radius cos(angle), y = radius sin(angle)."""

    type_name = "polar_to_cartesian"
    inputs = (Signal("radius", description="distance from the origin"),
              Signal("angle", unit="rad", description="angle from the x axis"))
    outputs = (Signal("x", description="radius cos(angle)", feedthrough=("radius", "angle")),
               Signal("y", description="radius sin(angle)", feedthrough=("radius", "angle")))

    @staticmethod
    def output(t, x, u, p, y):
        """[x, y], shape (2,)."""
        y[0] = u[0] * math.cos(u[1])
        y[1] = u[0] * math.sin(u[1])
