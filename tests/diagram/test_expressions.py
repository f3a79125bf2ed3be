"""The restricted expression evaluator: what it computes and what it refuses."""

import math

import numpy as np
import pytest

from beltsync.diagram.expressions import ExpressionError, evaluate


@pytest.mark.parametrize("text, expected", [
    ("2*pi*10", 2 * math.pi * 10),
    ("omega_c**2", 4.0),
    ("-radians(90)", -math.pi / 2),
    ("sqrt(2)/2 + cos(0)", math.sqrt(2) / 2 + 1),
    ("atan2(1, -1)", 3 * math.pi / 4),
    ("7 // 2 + 7 % 2", 4.0),
    ("e", math.e),
    ("v[1]", 20.0),
])
def test_values(text, expected):
    # Same floating-point operations as the Python reference: equality to round-off.
    assert evaluate(text, {"omega_c": 2.0, "v": np.array([10.0, 20.0])}) == \
        pytest.approx(expected, rel=1e-15, abs=1e-15)


def test_list_becomes_array():
    value = evaluate("[a, 2*a]", {"a": 1.5})
    assert isinstance(value, np.ndarray)
    assert value.tolist() == [1.5, 3.0]


@pytest.mark.parametrize("text, what", [
    ("__import__('os')", "calling '__import__'"),
    ("(1).real", "attribute"),
    ("[x for x in [1]]", "listcomp"),
    ("lambda: 1", "lambda"),
    ("1 < 2", "compare"),
    ("a if a else 2", "ifexp"),
    ("open('f')", "calling 'open'"),
    ("True", "the constant True"),
])
def test_refused(text, what):
    with pytest.raises(ExpressionError, match="not allowed") as info:
        evaluate(text, {"a": 1.0})
    assert what in str(info.value)


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(ExpressionError, match=r"unknown name 'omgea_c'.*omega_c"):
        evaluate("omgea_c * 2", {"omega_c": 1.0})


@pytest.mark.parametrize("text", ["2 +", "1/0", "10**100000", "sqrt(1, 2)", "'a' + 1"])
def test_errors_are_expression_errors(text):
    with pytest.raises(ExpressionError):
        evaluate(text, {})
