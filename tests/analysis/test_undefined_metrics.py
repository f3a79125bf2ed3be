"""Step analyses that cannot produce a metric report it as undefined, with the reason.

Each case is a one-block diagram whose answer is known by hand: a first-order lag
1/(s + 1) watched for 0.2 s (it reaches 1 - e^-0.2 = 18 % of its final value), a pure
gain of 2, an unstable 1/(s - 3); and the joint-speed loop with a step so large that
the nonlinear overlay overflows. ``beltsync step --json`` prints ``null`` for the
metric and a reason, and exits 0; no traceback.
"""

import json
import math
from pathlib import Path

import pytest

from beltsync.analysis.linear import step_analysis, summary_text
from beltsync.cli import main
from beltsync.diagram.resolve import load_model

LOOP = Path(__file__).resolve().parents[2] / "diagrams" / "joint_speed_loop.yaml"
METRICS = ("rise_time", "settling_time", "overshoot")


def one_block(tmp_path, name, block):
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"diagram: {name}\ninputs:\n  u: [plant.u]\noutputs:\n  y: plant.y\n"
                    f"blocks:\n  plant: {{{block}}}\n"
                    "solver: {method: ode5, step: 1.0e-3, stop_time: 0.2}\n")
    return path


def step_json(capsys, *args):
    assert main(["step", *map(str, args), "--json"]) == 0
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return json.loads(captured.out)


def test_a_response_that_does_not_reach_90_percent_has_no_rise_time(tmp_path, capsys):
    path = one_block(tmp_path, "slow", "type: transfer_function, num: [1], den: [1, 1]")
    data = step_json(capsys, path, "--no-overlay")
    m = data["step"][0][0]
    assert all(m[name] is None for name in METRICS)
    assert "90%" in m["undefined"]["rise_time"] and "0.2 s" in m["undefined"]["rise_time"]
    assert "2%" in m["undefined"]["settling_time"]
    # the DC gain of 1/(s + 1) is 1; the peak so far is y(0.2) = 1 - e^-0.2, read off
    # samples 1e-5 s apart (python-control's response is exact to ~1e-12 there)
    assert m["steady_state"] == pytest.approx(1.0, rel=1e-12)
    assert m["peak"] == pytest.approx(1.0 - math.exp(-0.2), rel=1e-6)


def test_a_long_enough_stop_time_defines_the_metrics(tmp_path):
    path = one_block(tmp_path, "slow", "type: transfer_function, num: [1], den: [1, 1]")
    report = step_analysis(load_model(path), stop_time=10.0, nonlinear=False)
    m = report["step"][0][0]
    assert m["undefined"] == {}
    # 10-90 % rise of a first-order lag: ln(9) s = 2.197 s; 2 % settling: ln(50) s =
    # 3.912 s; samples are 5e-4 s apart here (stop time / 20000), so within 1e-3 s
    assert m["rise_time"] == pytest.approx(math.log(9.0), abs=1e-3)
    assert m["settling_time"] == pytest.approx(math.log(50.0), abs=1e-3)
    assert m["overshoot"] == pytest.approx(0.0, abs=1e-9)


def test_a_pure_static_gain_is_analysed_without_states(tmp_path, capsys):
    path = one_block(tmp_path, "static", "type: gain, K: 2")
    data = step_json(capsys, path)
    assert data["poles"] == [] and data["operating_point"]["states"] == []
    m = data["step"][0][0]
    assert m["steady_state"] == 2.0 and m["peak"] == 2.0     # exact: one product by 2
    assert m["rise_time"] == 0.0 and m["overshoot"] == 0.0
    # the output feeds through from the input: the overlay compares with the output at
    # rest (0), not with its value at t = 0 after the step; exact arithmetic
    assert data["nonlinear"]["max_deviation"] == 0.0


def test_an_unstable_loop_has_no_final_value(tmp_path, capsys):
    path = one_block(tmp_path, "unstable", "type: transfer_function, num: [1], den: [1, -3]")
    data = step_json(capsys, path, "--no-overlay")
    m = data["step"][0][0]
    assert all(m[name] is None for name in METRICS)
    assert all("unstable" in m["undefined"][name] for name in METRICS)
    # G(0) = 1 / (0 - 3), and the one pole at +3 1/s
    assert m["steady_state"] == pytest.approx(-1.0 / 3.0, rel=1e-12)
    assert data["poles"][0]["real"] == pytest.approx(3.0, rel=1e-12)


def test_an_overflowing_overlay_is_reported_not_raised(capsys):
    data = step_json(capsys, LOOP, "--small-step", "1e308")
    nl = data["nonlinear"]
    assert nl["max_deviation"] is None and nl["max_deviation_per_input"] is None
    assert "1e+308" in nl["reason"]
    # the linear metrics are still there (docs/reproduction.md: 14.28 % overshoot with
    # feedforward, tau_f = 3 ms; the closed form gives 14.2837)
    assert data["step"][0][0]["overshoot"] == pytest.approx(14.284, abs=5e-4)


def test_summary_text_says_why(tmp_path):
    path = one_block(tmp_path, "unstable", "type: transfer_function, num: [1], den: [1, -3]")
    text = summary_text(step_analysis(load_model(path), nonlinear=False))
    assert "rise_time, settling_time, overshoot undefined: the loop is unstable" in text


def test_an_integrator_has_no_finite_dc_gain(tmp_path, capsys):
    path = one_block(tmp_path, "integ", "type: integrator")
    data = step_json(capsys, path, "--no-overlay")
    m = data["step"][0][0]
    assert data["dc_gain"] == [[None]] and m["steady_state"] is None
    assert all("not finite" in m["undefined"][name] for name in METRICS)
    # the ramp y = t reaches 0.2 at the stop time: exact to round-off of the samples
    assert m["peak"] == pytest.approx(0.2, rel=1e-9)
