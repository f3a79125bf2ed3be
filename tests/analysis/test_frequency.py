"""Tests of beltsync.analysis.frequency and ``beltsync bode``: margins of loops with
closed-form margins, the closed loop's frequency response, break-point errors."""

from __future__ import annotations

import json
import math
import textwrap

import numpy as np
import pytest

from beltsync.analysis.frequency import (frequency_analysis, loop_analysis,
                                         loop_system, parse_break_point)
from beltsync.analysis.overlay import AnalysisError
from beltsync.cli import main
from beltsync.diagram.resolve import load_model

K, A, B = 4.0, 2.0, 5.0

LOOP = """
diagram: loop
parameters:
  K: {K}
blocks:
  err: {{type: sum, signs: "+-"}}
  ctrl: {{type: gain, K: K}}
  plant: {{type: transfer_function, num: [1], den: {den}}}
  hold: {{type: zero_order_hold, sample_time: 0.01}}
wires:
  - ctrl.y -> plant.u
  - err.y -> ctrl.u
  - plant.y -> err.u2
  - plant.y -> hold.u
inputs:
  r: [err.u1]
outputs:
  y: plant.y
solver: {{method: ode4, step: 1e-3, stop_time: 1}}
"""


def write(tmp_path, name, text):
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text).lstrip())
    return path


@pytest.fixture
def second_order(tmp_path):
    """K / (s (s + a)) under unity feedback."""
    return write(tmp_path, "loop", LOOP.format(K=K, den=[1, A, 0]))


@pytest.fixture
def third_order(tmp_path):
    """K / (s (s + a) (s + b)) under unity feedback: den s^3 + (a+b) s^2 + a b s."""
    return write(tmp_path, "loop3", LOOP.format(K=40.0, den=[1, A + B, A * B, 0]))


# stability_margins finds crossovers as roots of polynomials in omega: round-off
MARGIN_RTOL = 1e-9


def test_phase_margin_of_k_over_s_s_plus_a(second_order):
    model = load_model(second_order)
    report = loop_analysis(model, "ctrl.y")
    m = report["margins"]
    # |L(j w)| = K / (w sqrt(w^2 + a^2)) = 1: w^4 + a^2 w^2 - K^2 = 0
    w_c = math.sqrt((-A ** 2 + math.sqrt(A ** 4 + 4 * K ** 2)) / 2)
    assert m["gain_crossover"] == pytest.approx(w_c, rel=MARGIN_RTOL)
    # arg L = -90 - atan(w / a): PM = 90 - atan(w_c / a)
    assert m["phase_margin"] == pytest.approx(90 - math.degrees(math.atan(w_c / A)),
                                              rel=MARGIN_RTOL)
    # the phase never reaches -180 deg: no phase crossover, an infinite gain margin
    assert m["gain_margin"] is None and m["phase_crossover"] is None
    assert m["closed_loop_stable"] is True
    assert report["cut"] == ["plant/u"] and report["sampled_blocks"] == ["hold"]
    # T = K / (s^2 + a s + K), DC gain 1, falls by 3 dB (|T|^2 = g = 10^(-3/10)) where
    # g (K - x)^2 + g a^2 x = K^2, x = w^2: g x^2 + g (a^2 - 2 K) x + (g - 1) K^2 = 0
    g = 10 ** (-0.3)
    b, c = g * (A ** 2 - 2 * K), (g - 1) * K ** 2
    x = (-b + math.sqrt(b * b - 4 * g * c)) / (2 * g)
    # control.bandwidth finds it by a root search on |T|: ~1e-9 relative or better
    assert m["closed_loop_bandwidth"] == pytest.approx(math.sqrt(x), rel=1e-7)


def test_gain_margin_of_k_over_s_s_plus_a_s_plus_b(third_order):
    model = load_model(third_order)
    # broken at the plant's output the loop is the same L = K / (s (s+a) (s+b))
    m = loop_analysis(model, "plant.y")["margins"]
    # arg L = -180 where atan(w/a) + atan(w/b) = 90 deg: w^2 = a b; there
    # |L| = K / (a b (a + b)), so GM = a b (a + b) / K
    assert m["phase_crossover"] == pytest.approx(math.sqrt(A * B), rel=MARGIN_RTOL)
    assert m["gain_margin"] == pytest.approx(A * B * (A + B) / 40.0, rel=MARGIN_RTOL)
    assert m["gain_margin_db"] == pytest.approx(20 * math.log10(A * B * (A + B) / 40.0),
                                                rel=MARGIN_RTOL)
    assert m["closed_loop_stable"] is True


def test_a_loop_gain_beyond_the_gain_margin_is_unstable(tmp_path):
    # K = 80 > a b (a + b) = 70
    path = write(tmp_path, "loop3", LOOP.format(K=80.0, den=[1, A + B, A * B, 0]))
    m = loop_analysis(load_model(path), "ctrl.y")["margins"]
    assert m["gain_margin"] < 1 and m["closed_loop_stable"] is False


def test_loop_transfer_function_values(second_order):
    L, info = loop_system(load_model(second_order), "err.y")
    for w in (0.3, 1.0, 7.0):
        s = 1j * w
        expected = K / (s * (s + A))
        assert complex(L(s)) == pytest.approx(expected, rel=1e-12)   # exact linear maps
    assert info["cut"] == ["ctrl/u"] and info["value"] == 0.0


def test_closed_loop_frequency_response(second_order):
    omega = np.array([0.1, 1.0, 2.0, 10.0])
    report = frequency_analysis(load_model(second_order), omega)
    assert report["inputs"] == ["r"] and report["outputs"] == ["y"]
    # T = K / (s^2 + a s + K)
    T = K / ((1j * omega) ** 2 + A * 1j * omega + K)
    series = report["series"]
    # the linearization of a linear loop is exact; evaluating the same rational function
    # at each omega in another order of operations leaves round-off only
    np.testing.assert_allclose(series["magnitude"][0, 0], np.abs(T), rtol=1e-12)
    np.testing.assert_allclose(series["phase_deg"][0, 0], np.degrees(np.angle(T)),
                               rtol=1e-12)
    assert report["channels"][0]["dc_gain"] == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("text, message", [
    ("nothing.y", "no block 'nothing'"),
    ("ctrl", "expected block.port"),
    ("ctrl.x", "no output 'x'"),
    ("hold.y", "no block reads it"),
])
def test_bad_break_points(second_order, text, message):
    model = load_model(second_order)
    with pytest.raises(AnalysisError, match=message):
        loop_system(model, text) if message == "no block reads it" else \
            parse_break_point(model, text)


def test_bode_command(second_order, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["bode", str(second_order), "--break", "ctrl.y", "--json", "--out",
                 str(out)]) == 0
    summary = json.loads(capsys.readouterr().out)
    # the command prints loop_analysis's number through JSON (which keeps a float);
    # pytest's default 1e-6 only forgives a rerun's round-off (the margin itself is
    # checked against closed forms above)
    assert summary["loop"]["margins"]["phase_margin"] == pytest.approx(
        loop_analysis(load_model(second_order), "ctrl.y")["margins"]["phase_margin"])
    names = sorted(p.name for p in out.iterdir())
    assert names == ["loop_bode.json", "loop_bode.npz", "loop_bode.png", "loop_loop.png"]
    assert main(["bode", str(second_order)]) == 0
    assert "DC gain 1" in capsys.readouterr().out


def test_bode_command_errors_are_one_line(second_order, capsys):
    assert main(["bode", str(second_order), "--break", "ctrl.q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no output 'q'" in err
    assert main(["bode", str(second_order), "--omega", "10", "1"]) == 2
    assert "0 < MIN < MAX" in capsys.readouterr().err


def test_joint_speed_loop_margins_are_those_of_eq_18():
    """At rest M cancels (docs/reproduction.md): per joint the loop broken at the
    measured speed is L = (2 zeta w s + w^2) / s^2 (Eqs. 18-20 with Eq. 9), so
    |L| = 1 at w_c = w sqrt(2 zeta^2 + sqrt(4 zeta^4 + 1)) and PM = atan(2 zeta w_c / w)."""
    from pathlib import Path
    model = load_model(Path(__file__).parents[2] / "diagrams" / "joint_speed_loop.yaml")
    w, zeta = 2 * math.pi * 10, 0.707
    w_c = w * math.sqrt(2 * zeta ** 2 + math.sqrt(4 * zeta ** 4 + 1))
    for joint in (0, 1):
        m = loop_analysis(model, f"arm.theta_dot[{joint}]")["margins"]
        # the joints' viscous friction (b = 0.001 N m s/rad against K_p ~ 100 N m s/rad)
        # and the numerical linearization of the arm move the crossover by ~1e-6
        assert m["gain_crossover"] == pytest.approx(w_c, rel=1e-5)
        assert m["phase_margin"] == pytest.approx(
            math.degrees(math.atan(2 * zeta * w_c / w)), rel=1e-5)
        assert m["gain_margin"] is None and m["closed_loop_stable"]


def test_no_equilibrium_is_one_line(capsys):
    """The DC motor's amplifier saturates at the initial state, where the equilibrium
    search stalls; scipy's message (two lines) is reported on one."""
    from pathlib import Path
    path = Path(__file__).parents[2] / "diagrams" / "examples" / "dc_motor.yaml"
    assert main(["bode", str(path), "--break", "pi.y"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no equilibrium" in err


def test_bode_takes_a_packaged_diagrams_name(capsys):
    """``beltsync bode joint_speed_loop`` finds the packaged diagram like every other
    command; its phase margin is Eq. 18's, atan(2 zeta w_c / w) = 65.52 deg for
    zeta = 0.707 (worked out in the test above)."""
    assert main(["bode", "joint_speed_loop", "--break", "arm.theta_dot[0]"]) == 0
    assert "phase margin 65.52 deg" in capsys.readouterr().out
    assert main(["bode", "no_such_diagram"]) == 2
    assert "no packaged diagram" in capsys.readouterr().err
