"""lti: tf, zpk and ss data, continuous and discrete, and python-control objects from
the API, against python-control's own responses, in one diagram on every engine."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from beltsync.api import Diagram
from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block
from beltsync.primitives.lti import lti_params

from block_runs import assert_engines_agree, run_engines

PLANT = ct.tf([2.0, 1.0], [1.0, 3.0, 2.0])                  # (2 s + 1) / (s + 1)(s + 2)
DISCRETE = ct.c2d(ct.ss(ct.tf([1.0], [1.0, 0.8, 4.0])), 0.05, "zoh")


@pytest.fixture(scope="module")
def lti_runs():
    d = Diagram("lti")
    d.add("step", "step", step_time=0.0, final=1.0)
    d.add("tf", "lti", num=[2.0, 1.0], den=[1.0, 3.0, 2.0])
    d.add("zpk", "lti", form="zpk", zeros=[-0.5], poles=[-1.0, -2.0], gain=2.0)
    d.add("object", "lti", system=PLANT)
    d.add("discrete", "lti", system=DISCRETE)
    for name in ("tf", "zpk", "object", "discrete"):
        d.connect("step.y", f"{name}.u").log(f"{name}.y")
    d.solver("ode5", step=0.01, stop_time=2.0)
    return run_engines(d.load().resolved)


def test_lti_blocks_agree_on_every_engine(lti_runs):
    assert_engines_agree(lti_runs)


@pytest.mark.parametrize("name", ["tf", "zpk", "object"])
def test_continuous_forms_are_the_same_plant(lti_runs, name):
    r = lti_runs["compiled"]
    truth = ct.step_response(PLANT, r.time).outputs
    # ode5 at h = 0.01 s on poles at -1 and -2: global error of order (2 h)^5, far
    # below 1e-8
    np.testing.assert_allclose(r[f"{name}.y"].ravel(), truth, rtol=0, atol=1e-8)


def test_discrete_object_is_its_forced_response(lti_runs):
    r = lti_runs["compiled"]
    k = np.arange(41)
    truth = ct.forced_response(DISCRETE, k * 0.05, np.ones(k.size)).outputs
    held = truth[np.floor(r.time / 0.05 + 1e-9).astype(int)]
    # the same difference equation, one rounding order apart
    np.testing.assert_allclose(r["discrete.y"].ravel(), held, rtol=0, atol=1e-12)


def test_continuous_lti_is_exactly_linear():
    block = make_block("lti", **lti_params(ct.ss(PLANT)))
    A, B, C, D = block.type.linear_matrices(block.params)
    ours = ct.ss(A, B, C, D)
    omega = np.array([0.3, 3.0])
    np.testing.assert_allclose(ours(1j * omega).ravel(), PLANT(1j * omega).ravel(),
                               rtol=1e-12)


@pytest.mark.parametrize("params, message", [
    ({"num": [1.0, 2.0, 3.0], "den": [1.0, 1.0]}, "improper"),
    ({"form": "zpk", "zeros": [1.0, 2.0], "poles": [-1.0]}, "more zeros than poles"),
    ({"form": "ss", "A": [[1.0, 0.0]], "B": [[1.0]], "C": [[1.0]]}, "expected"),
])
def test_bad_systems_are_refused(params, message):
    with pytest.raises(ParameterError, match=message):
        make_block("lti", **params)


def test_a_non_system_is_refused():
    with pytest.raises(ParameterError, match="expected a python-control"):
        lti_params("s + 1")
