"""Comparisons and logic: relational operator, compare to constant, interval test,
logical operator. Outputs are 1.0 (true) or 0.0 (false), element by element; an input
counts as true when it is non-zero. A comparison with NaN is false (IEEE), ``!=``
excepted.

Their outputs are piecewise constant: linearized, their Jacobian is zero wherever it
exists (python-control's differences give that away from the switching points).
"""

from __future__ import annotations

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import BroadcastParameter, Elementwise, element

__all__ = ["RELATIONS", "LOGIC", "compare", "RelationalOperator", "CompareToConstant",
           "IntervalTest", "LogicalOperator"]

#: The relations, in the order of their derived codes.
RELATIONS = ("==", "!=", "<", "<=", ">", ">=")
#: The logical operators, in the order of their derived codes.
LOGIC = ("and", "or", "xor", "not", "nand", "nor")

_SIZE = Parameter("size", 1, description="number of elements of each signal",
                  domain="positive_integer")
_RELATION = Parameter("operator", "<=", description="one of == != < <= > >=",
                      domain="choice", choices=RELATIONS)


def compare(code: int, a: float, b: float) -> float:
    """1.0 if ``a <relation code> b`` (RELATIONS), else 0.0."""
    if code == 0:
        result = a == b
    elif code == 1:
        result = a != b
    elif code == 2:
        result = a < b
    elif code == 3:
        result = a <= b
    elif code == 4:
        result = a > b
    else:
        result = a >= b
    return 1.0 if result else 0.0


@register
class RelationalOperator(Elementwise):
    """Relational operator: y = 1.0 if u1 (operator) u2, else 0.0."""

    type_name = "relational_operator"
    inputs = (Signal("u1", description="left operand"),
              Signal("u2", description="right operand"))
    outputs = (Signal("y", description="1 if the relation holds, else 0",
                      feedthrough=("u1", "u2")),)
    params = (_RELATION, _SIZE)
    derived = ("code",)

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": RELATIONS.index(p.operator)}

    @staticmethod
    def output(t, x, u, p, y):
        """1.0 or 0.0 per element, shape (n,)."""
        n = y.size
        for i in range(n):
            y[i] = compare(p.code, u[i], u[n + i])


@register
class CompareToConstant(Elementwise):
    """Compare to constant: y = 1.0 if u (operator) constant, else 0.0."""

    type_name = "compare_to_constant"
    inputs = (Signal("u", description="signal to compare"),)
    outputs = (Signal("y", description="1 if the relation holds, else 0",
                      feedthrough=("u",)),)
    params = (_RELATION,
              BroadcastParameter("constant", 0.0, description="the constant (unit of u)",
                                 shape=("*",)),
              _SIZE)
    derived = ("code",)
    _VALUES = ("constant",)

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": RELATIONS.index(p.operator)}

    @staticmethod
    def output(t, x, u, p, y):
        """1.0 or 0.0 per element, shape (n,)."""
        for i in range(y.size):
            y[i] = compare(p.code, u[i], element(p.constant, i))


@register
class IntervalTest(Elementwise):
    """Interval test: y = 1.0 if lower <= u <= upper (ends included), else 0.0."""

    type_name = "interval_test"
    inputs = (Signal("u", description="signal to test"),)
    outputs = (Signal("y", description="1 inside the interval, else 0",
                      feedthrough=("u",)),)
    params = (
        BroadcastParameter("lower", -1.0, description="lower end (unit of u)",
                           shape=("*",)),
        BroadcastParameter("upper", 1.0, description="upper end (unit of u)",
                           shape=("*",)),
        _SIZE,
    )
    _VALUES = ("lower", "upper")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if (p.lower > p.upper).any():
            raise ParameterError(f"parameter 'lower' = {p.lower.tolist()!r} exceeds "
                                 f"parameter 'upper' = {p.upper.tolist()!r}")

    @staticmethod
    def output(t, x, u, p, y):
        """1.0 or 0.0 per element, shape (n,)."""
        for i in range(y.size):
            v = u[i]
            y[i] = 1.0 if element(p.lower, i) <= v <= element(p.upper, i) else 0.0


@register
class LogicalOperator(Elementwise):
    """Logical operator on inputs u1, u2, ... (non-zero is true): and, or, xor (an odd
    number true), not (of u1 alone), nand, nor; y = 1.0 or 0.0."""

    type_name = "logical_operator"
    inputs = (Signal("u", description="operand", count="inputs"),)
    outputs = (Signal("y", description="1 if the operator's result is true, else 0",
                      feedthrough=("u",)),)
    params = (
        Parameter("operator", "and", description="and, or, xor, not, nand or nor",
                  domain="choice", choices=LOGIC),
        Parameter("inputs", 2, description="number of inputs (not: 1)",
                  domain="positive_integer"),
        _SIZE,
    )
    derived = ("code",)

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if p.operator == "not" and p.inputs != 1:
            raise ParameterError(f"parameter 'inputs' = {p.inputs}: 'not' takes one input")

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": LOGIC.index(p.operator)}

    @staticmethod
    def output(t, x, u, p, y):
        """1.0 or 0.0 per element, shape (n,)."""
        n = y.size
        count = u.size // n
        for i in range(n):
            true = 0
            for j in range(count):
                if u[j * n + i] != 0.0:
                    true += 1
            if p.code == 0:
                result = true == count
            elif p.code == 1:
                result = true > 0
            elif p.code == 2:
                result = true % 2 == 1
            elif p.code == 3:
                result = true == 0
            elif p.code == 4:
                result = true != count
            else:
                result = true == 0
            y[i] = 1.0 if result else 0.0
