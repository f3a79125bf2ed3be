"""Signal routing: switch, mux, demux.

Element selection on wires (``arm.theta[0]``, ``arm.theta[0:2]``) already picks and
feeds elements; ``mux`` and ``demux`` are for when a vector must be built from, or split
into, ports of given sizes as a block of its own (a vector input of a block fed from
several sources in one wire, a logged vector, a named split). The switch chooses at
every solver stage, without zero-crossing detection (see
:mod:`beltsync.primitives.nonlinear`).
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register

__all__ = ["CRITERIA", "Switch", "Mux", "Demux"]

#: The switch's criteria, in the order of their derived codes.
CRITERIA = ("greater_equal", "greater", "nonzero")


@register
class Switch(Primitive):
    """Switch: y = u1 if the control u2 passes the criterion, else u3.

    Criteria (Simulink's): ``greater_equal`` u2 >= threshold, ``greater`` u2 >
    threshold, ``nonzero`` u2 != 0. ``u2`` has one element (one choice for all) or,
    with ``elementwise``, as many as u1 and u3 (one choice per element).
    """

    type_name = "switch"
    inputs = (Signal("u1", "size", description="passed when u2 passes"),
              Signal("u2", "controls", description="control"),
              Signal("u3", "size", description="passed otherwise"))
    outputs = (Signal("y", "size", description="u1 or u3",
                      feedthrough=("u1", "u2", "u3")),)
    params = (
        Parameter("criterion", "greater_equal", description="how u2 chooses u1",
                  domain="choice", choices=CRITERIA),
        Parameter("threshold", 0.0, description="threshold of u2 (unit of u2)"),
        Parameter("elementwise", False, description="u2 has one element per element "
                  "of u1", domain="bool"),
        Parameter("size", 1, description="number of elements of u1, u3 and y",
                  domain="positive_integer"),
    )
    derived = ("code", "controls")    # the criterion's index; the elements of u2

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": CRITERIA.index(p.criterion),
                "controls": p.size if p.elementwise else 1}

    @staticmethod
    def output(t, x, u, p, y):
        """u1 or u3 element by element, shape (size,)."""
        n = y.size
        controls = u.size - 2 * n
        for i in range(n):
            c = u[n + (i if controls > 1 else 0)]
            if p.code == 0:
                passed = c >= p.threshold
            elif p.code == 1:
                passed = c > p.threshold
            else:
                passed = c != 0.0
            y[i] = u[i] if passed else u[n + controls + i]

    crossing_text = "u2 at threshold (nonzero: at 0)"

    @classmethod
    def crossing_count(cls, p) -> int:
        return p.size if p.elementwise else 1

    @staticmethod
    def crossings(t, x, u, p, z):
        """u2 - threshold (criterion nonzero: u2), one per control element."""
        controls = z.size
        n = (u.size - controls) // 2
        for j in range(controls):
            z[j] = u[n + j] - (0.0 if p.code == 2 else p.threshold)

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """u1 or u3 as the signs `s` of the control's crossing say."""
        n = y.size
        controls = u.size - 2 * n
        for i in range(n):
            sign = s[i if controls > 1 else 0]
            if p.code == 0:
                passed = sign >= 0
            elif p.code == 1:
                passed = sign > 0
            else:
                passed = sign != 0
            y[i] = u[i] if passed else u[n + controls + i]


def _sizes(p) -> list[int]:
    sizes = [int(s) for s in np.atleast_1d(p.sizes)]
    if not sizes:
        raise ParameterError("parameter 'sizes' is empty: give one size per port")
    return sizes


def _derive_sizes(p) -> dict:
    """The number of ports and the sum of their sizes."""
    sizes = _sizes(p)
    return {"ports": len(sizes), "total": sum(sizes)}


#: derived values of a mux and a demux: the number of ports, the sum of their sizes
_SIZES_DERIVED = ("ports", "total")

_SIZES = Parameter("sizes", (1, 1), description="number of elements of each port, in "
                   "order", domain="positive_integer", shape=("*",))


@register
class Mux(Primitive):
    """Concatenate inputs u1, u2, ... (of ``sizes`` elements) into y."""

    type_name = "mux"
    inputs = (Signal("u", "sizes", description="part", count="ports"),)
    outputs = (Signal("y", "total", description="u1, u2, ... one after the other",
                      feedthrough=("u",)),)
    params = (_SIZES,)
    derived = _SIZES_DERIVED

    @classmethod
    def derive(cls, p) -> dict:
        return _derive_sizes(p)

    @classmethod
    def linear_matrices(cls, p):
        n = p.total
        return np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0)), np.eye(n)

    @staticmethod
    def output(t, x, u, p, y):
        """y = [u1, u2, ...], shape (sum of sizes,)."""
        for i in range(y.size):
            y[i] = u[i]


@register
class Demux(Primitive):
    """Split u into outputs y1, y2, ... of ``sizes`` elements."""

    type_name = "demux"
    inputs = (Signal("u", "total", description="vector to split"),)
    outputs = (Signal("y", "sizes", description="part", feedthrough=("u",),
                      count="ports"),)
    params = (_SIZES,)
    derived = _SIZES_DERIVED

    @classmethod
    def derive(cls, p) -> dict:
        return _derive_sizes(p)

    @classmethod
    def linear_matrices(cls, p):
        n = p.total
        return np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0)), np.eye(n)

    @staticmethod
    def output(t, x, u, p, y):
        """[y1, y2, ...] = u, shape (sum of sizes,)."""
        for i in range(y.size):
            y[i] = u[i]
