"""Model.bode, frequency_response and margins: the numbers of ``beltsync bode --json``,
and hand-computed responses and margins."""

import json
import math

import numpy as np
import pytest

import beltsync

from api_helpers import cli

BREAK = "arm.theta_dot[0]"


@pytest.fixture(scope="module")
def joint_loop():
    return beltsync.load("joint_speed_loop")


def test_bode_is_the_bode_command(joint_loop, tmp_path):
    """beltsync bode --json is Model.bode's summary (the CLI adds only the files)."""
    analysis = joint_loop.bode(BREAK)
    status, out, err = cli("bode", "joint_speed_loop", "--break", BREAK, "--json")
    assert status == 0, err
    printed = json.loads(out)
    assert printed.pop("files") == []
    assert printed == json.loads(json.dumps(analysis.summary()))
    assert set(printed) == {"diagram", "response", "loop"}
    assert joint_loop.margins(BREAK) == analysis.margins == printed["loop"]["margins"]
    names = sorted(p.name for p in analysis.save(tmp_path / "out"))
    assert names == ["joint_speed_loop_bode.json", "joint_speed_loop_bode.npz",
                     "joint_speed_loop_bode.png", "joint_speed_loop_loop.png"]


def test_margins_of_the_joint_speed_loop_by_hand(joint_loop):
    """L = (2 zeta w s + w^2) / s^2 per joint at rest (Eqs. 18-20 with Eq. 9; the
    derivation is in test_frequency.py): |L| = 1 at w_c = w sqrt(2 zeta^2 +
    sqrt(4 zeta^4 + 1)), PM = atan(2 zeta w_c / w); T = L / (1 + L) falls by 3 dB,
    |T|^2 = g = 10^(-3/10), where g x^2 + (4 zeta^2 g - 2 g - 4 zeta^2) x + g - 1 = 0,
    x = (w_bw / w)^2."""
    w, zeta = 2 * math.pi * 10, 0.707
    w_c = w * math.sqrt(2 * zeta ** 2 + math.sqrt(4 * zeta ** 4 + 1))
    g = 10 ** (-0.3)
    b = 4 * zeta ** 2 * g - 2 * g - 4 * zeta ** 2
    x = (-b + math.sqrt(b * b - 4 * g * (g - 1))) / (2 * g)
    m = joint_loop.margins(BREAK)
    # the joints' viscous friction and the numerical linearization of the arm move the
    # crossovers by ~1e-6 (tests/analysis/test_frequency.py)
    assert m["gain_crossover"] == pytest.approx(w_c, rel=1e-5)
    assert m["phase_margin"] == pytest.approx(math.degrees(math.atan(2 * zeta * w_c / w)),
                                              rel=1e-5)
    assert m["closed_loop_bandwidth"] == pytest.approx(w * math.sqrt(x), rel=1e-5)
    assert m["gain_margin"] is None and m["closed_loop_stable"] is True


def test_frequency_response_of_a_lag_by_hand():
    """u -> 1 / (0.5 s + 1) -> y: |G| = 1 / sqrt(1 + 0.25 w^2), arg G = -atan(0.5 w)."""
    d = beltsync.Diagram("lag")
    d.add("plant", "transfer_function", num=[1], den=[0.5, 1])
    d.input("u", "plant.u").output("y", "plant.y").solver(stop_time=1)
    omega = np.array([0.1, 2.0, 50.0])
    analysis = d.load().frequency_response(omega)
    assert analysis.loop is None and analysis.margins is None
    np.testing.assert_array_equal(analysis.omega, omega)
    # a linear block linearizes exactly: round-off only
    np.testing.assert_allclose(analysis.magnitude[0, 0], 1 / np.sqrt(1 + 0.25 * omega ** 2),
                               rtol=1e-12)
    np.testing.assert_allclose(analysis.phase[0, 0], -np.degrees(np.arctan(0.5 * omega)),
                               rtol=1e-12)
    assert analysis.summary()["response"]["channels"][0]["dc_gain"] == pytest.approx(
        1.0, rel=1e-12)


def test_errors_are_the_one_line_diagram_error(joint_loop, lag_diagram):
    with pytest.raises(beltsync.DiagramError, match="no output 'nothing'"):
        joint_loop.margins("arm.nothing")
    with pytest.raises(beltsync.DiagramError, match="inputs: and outputs:"):
        lag_diagram.load().frequency_response()
    with pytest.raises(beltsync.DiagramError, match="positive finite"):
        joint_loop.bode(BREAK, omega=[-1.0, 1.0])
