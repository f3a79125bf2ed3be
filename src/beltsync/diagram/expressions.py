"""A small, restricted evaluator for parameter expressions.

Parameter values in diagrams may be arithmetic: ``2*pi*10``, ``omega_c**2``,
``radians(-61.43)``, ``[v_Pe, 0]``. The expression is parsed with :mod:`ast` and walked
here; only these are allowed:

- numbers, strings in quotes, lists and tuples of those (lists become arrays);
- names: the diagram's (or composite's) parameters, the constants ``pi``, ``e``, ``inf``,
  and ``true``, ``false``;
- operators ``+ - * / // % **`` and unary ``+ -``; indexing ``v[0]``;
- calls of ``sqrt sin cos tan asin acos atan atan2 exp log log10 radians degrees abs
  min max hypot``.

Anything else (attributes, comprehensions, lambdas, comparisons, other calls) is an
error naming what was used. ``eval`` is never called.
"""

from __future__ import annotations

import ast
import math
import operator

import numpy as np

from beltsync.diagram.limits import MAX_TEXT_LENGTH
from beltsync.errors import DiagramError

__all__ = ["evaluate", "CONSTANTS", "FUNCTIONS", "ExpressionError"]


class ExpressionError(DiagramError):
    """An expression uses something not allowed, or fails to evaluate."""


CONSTANTS = {"pi": math.pi, "e": math.e, "inf": math.inf}
#: YAML's spellings of the booleans, so that ``--set block.flag=false`` works.
BOOLEANS = {"true": True, "false": False}

FUNCTIONS = {
    "sqrt": np.sqrt, "sin": np.sin, "cos": np.cos, "tan": np.tan,
    "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan, "atan2": np.arctan2,
    "exp": np.exp, "log": np.log, "log10": np.log10,
    "radians": np.radians, "degrees": np.degrees, "abs": np.abs,
    "min": np.minimum, "max": np.maximum, "hypot": np.hypot,
}

_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv,
           ast.Mod: operator.mod, ast.Pow: operator.pow}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_MAX_LENGTH = MAX_TEXT_LENGTH
_MAX_POWER = 1e4   # bounds x ** y so that a typo cannot hang the loader on huge ints


def evaluate(text: str, names: dict | None = None):
    """Evaluate the expression `text` with the parameter values `names`.

    Parameters
    ----------
    text : str
        The expression.
    names : dict, optional
        Parameter values by name (numbers, arrays or strings).

    Returns
    -------
    float, numpy.ndarray or str

    Raises
    ------
    ExpressionError
        For a syntax error, a name that is not defined, or a construct not allowed.
        The caller adds the file, line and field.
    """
    if len(text) > _MAX_LENGTH:
        raise ExpressionError(f"expression longer than {_MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as error:
        raise ExpressionError(f"expression {text!r}: syntax error "
                              f"({error.msg})") from None
    except (ValueError, RecursionError, MemoryError) as error:   # a NUL, deep nesting
        raise ExpressionError(f"expression {text!r}: cannot be parsed ({error})") from None
    scope = dict(CONSTANTS)
    scope.update(BOOLEANS)
    scope.update(names or {})
    try:
        with np.errstate(all="raise"):
            value = _Walker(text, scope).visit(tree.body)
    except ExpressionError:
        raise
    except (ArithmeticError, FloatingPointError, ValueError, TypeError, IndexError) as error:
        raise ExpressionError(f"expression {text!r}: cannot evaluate ({error})") from None
    except RecursionError:
        raise ExpressionError(f"expression {text!r}: nested too deeply") from None
    if isinstance(value, list):
        value = np.array(value, dtype=float)
    if isinstance(value, (float, np.floating, np.ndarray)) and np.any(np.isnan(value)):
        # Python's float arithmetic gives inf - inf = nan without an exception
        raise ExpressionError(f"expression {text!r}: the result is not a number (NaN)")
    return value


class _Walker:
    def __init__(self, text: str, scope: dict):
        self.text = text
        self.scope = scope

    def fail(self, what: str):
        raise ExpressionError(f"expression {self.text!r}: {what} is not allowed "
                              "(numbers, parameter names, + - * / // % **, indexing and "
                              f"the functions {', '.join(sorted(FUNCTIONS))})")

    def visit(self, node):
        method = getattr(self, "visit_" + type(node).__name__, None)
        if method is None:
            self.fail(type(node).__name__.lower())
        return method(node)

    def visit_Constant(self, node):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float, str)):
            self.fail(f"the constant {node.value!r}")
        return float(node.value) if not isinstance(node.value, str) else node.value

    def visit_Name(self, node):
        if node.id not in self.scope:
            known = ", ".join(sorted(k for k in self.scope if k not in CONSTANTS)) or "none"
            raise ExpressionError(f"expression {self.text!r}: unknown name {node.id!r} "
                                  f"(parameters here: {known})")
        value = self.scope[node.id]
        return value.copy() if isinstance(value, np.ndarray) else value

    def visit_BinOp(self, node):
        op = _BINARY.get(type(node.op))
        if op is None:
            self.fail(f"the operator {type(node.op).__name__}")
        left, right = self.visit(node.left), self.visit(node.right)
        for side in (left, right):
            if isinstance(side, str):
                raise ExpressionError(f"expression {self.text!r}: arithmetic on a string")
        if op is operator.pow and np.any(np.abs(np.asarray(right, float)) > _MAX_POWER):
            raise ExpressionError(f"expression {self.text!r}: exponent too large")
        left, right = _as_numeric(left), _as_numeric(right)
        return self.real(op(left, right))

    def real(self, value):
        """`value`, refused if complex (``(-1)**0.5`` is complex in Python)."""
        if isinstance(value, complex) or np.iscomplexobj(value):
            raise ExpressionError(f"expression {self.text!r}: the result is a complex "
                                  "number; expected a real one")
        return value

    def visit_UnaryOp(self, node):
        op = _UNARY.get(type(node.op))
        if op is None:
            self.fail(f"the operator {type(node.op).__name__}")
        value = self.visit(node.operand)
        if isinstance(value, str):
            raise ExpressionError(f"expression {self.text!r}: arithmetic on a string")
        return op(_as_numeric(value))

    def visit_List(self, node):
        items = [self.visit(item) for item in node.elts]
        if any(isinstance(item, str) for item in items):
            raise ExpressionError(f"expression {self.text!r}: a list must hold numbers")
        return np.array(items, dtype=float)

    visit_Tuple = visit_List

    def visit_Subscript(self, node):
        value = self.visit(node.value)
        index = self.visit(node.slice)
        if not isinstance(value, np.ndarray):
            raise ExpressionError(f"expression {self.text!r}: only a list can be indexed")
        if isinstance(index, np.ndarray) or float(index) != int(index):
            raise ExpressionError(f"expression {self.text!r}: an index must be a whole "
                                  "number")
        return value[int(index)]

    def visit_Call(self, node):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = node.func.id if isinstance(node.func, ast.Name) else "this call"
            self.fail(f"calling {name!r}")
        if node.keywords:
            self.fail("a keyword argument")
        args = [self.visit(arg) for arg in node.args]
        if any(isinstance(arg, str) for arg in args):
            raise ExpressionError(f"expression {self.text!r}: a function of a string")
        result = FUNCTIONS[node.func.id](*[_as_numeric(a) for a in args])
        return float(result) if np.ndim(result) == 0 else np.asarray(result, float)


def _as_numeric(value):
    return np.asarray(value, dtype=float) if isinstance(value, (list, tuple)) else value
