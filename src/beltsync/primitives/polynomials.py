"""Polynomial of a signal, element by element."""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import Elementwise

__all__ = ["Polynomial"]


@register
class Polynomial(Elementwise):
    """Polynomial: y = c0 u^n + c1 u^(n-1) + ... + cn, coefficients highest power first
    (Simulink's Polynomial, numpy's ``polyval``), Horner's rule, each element.

    Its exact Jacobian is the derivative polynomial, dy/du = n c0 u^(n-1) + ...
    (:meth:`jacobian`, which a diagram's linearization uses).
    """

    type_name = "polynomial"
    inputs = (Signal("u", description="argument"),)
    outputs = (Signal("y", description="the polynomial at u", feedthrough=("u",)),)
    params = (
        Parameter("coefficients", (1.0, 0.0), description="c0, c1, ..., cn, highest "
                  "power first", shape=("*",)),
        Parameter("size", 1, description="number of elements", domain="positive_integer"),
    )

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if p.coefficients.size == 0:
            raise ParameterError("parameter 'coefficients' is empty: give at least one")

    @staticmethod
    def output(t, x, u, p, y):
        """Horner's rule at each element, shape (n,)."""
        for i in range(y.size):
            acc = 0.0
            for c in range(p.coefficients.size):
                acc = acc * u[i] + p.coefficients[c]
            y[i] = acc

    @classmethod
    def derivative(cls, p, u) -> np.ndarray:
        """dy/du at `u` (shape (n,)): the derivative polynomial (for tests and users)."""
        return np.polyval(np.polyder(np.asarray(p.coefficients)), np.asarray(u, float))

    @classmethod
    def jacobian(cls, t, x, u, p):
        """D = diag(dy/du) (no states)."""
        n = np.asarray(u).size
        D = np.diag(cls.derivative(p, u).reshape(n))
        return np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0)), D
