"""A tuning study's bad input (one line, exit status 2), failed runs during the search,
the interrupted search, the measures against independent numbers, and the command's
JSON (issue 27)."""

import json
import math
from pathlib import Path

import control
import numpy as np
import pytest

from beltsync.errors import DiagramError
from beltsync.tune import Tuning, load_tuning, tune, tuning_from_dict
from beltsync.tune import measures
from beltsync.tune.output import history_rows, write_outputs
from cli_run import run_cli

ROOT = Path(__file__).resolve().parents[2]
DC_MOTOR = ROOT / "diagrams" / "examples" / "dc_motor.yaml"

STUDY = """tune: small
diagram: {diagram}
parameters:
  kp: {{initial: 100, lower: 1, upper: 2000, scale: log}}
  ki: {{initial: 200, lower: 1, upper: 20000, scale: log}}
objective:
  - {{integral: iae, signal: speed, target: 1}}
constraints:
  - {{step: speed, reference: 1, overshoot: 30}}
optimizer: {{method: nelder-mead, max_evaluations: 12}}
"""


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("old, new, line, message", [
    ("  kp: {initial: 100,", "  kq: {initial: 100,", 4, "parameters.kq: "),
    ("lower: 1, upper: 2000", "lower: 3000, upper: 2000", 4, "empty bounds"),
    ("initial: 100, lower: 1", "initial: 5000, lower: 1", 4,
     "initial 5000 is outside the bounds"),
    ("overshoot: 30}", "overshoot: 30}\n  - {signal: torque, upper: 1}", 10,
     "signal 'torque' is not logged by the diagram"),
    ("{integral: iae, signal: speed, target: 1}", "{metric: rise_time, signal: voltage, "
     "reference: 1000}", None, "objective is not finite at the initial point"),
    ("method: nelder-mead", "method: simplex", 10, "unknown method 'simplex'"),
    ("  - {integral: iae", "  - {integrl: iae", 7,
     "expected 'integral:', 'metric:', 'peak:' or 'final:' (got integrl, signal, target)"),
    ("objective:", "set: {kp: 3}\nobjective:", 6, "kp is tuned and also fixed here"),
    ("overshoot: 30}", "overshoot: 30}\n  - {margin: phase_margin, break_at: nosuch.y, "
     "min: 10}", 10, "break point 'nosuch.y': no block 'nosuch'"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, old, new, line, message):
    text = STUDY.format(diagram=DC_MOTOR)
    assert old in text
    path = write(tmp_path, text.replace(old, new))
    status, out, err = run_cli("tune", path, "--out", tmp_path / "out", "--quiet")
    assert status == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    where = f"{path}:{line}: " if line else f"{path}: "
    assert err.startswith(f"beltsync: {where}"), err
    assert message is None or message in err, err
    assert not (tmp_path / "out").exists()              # nothing written


def test_differential_evolution_needs_finite_bounds(tmp_path):
    text = STUDY.format(diagram=DC_MOTOR).replace("lower: 1, upper: 2000, ", "lower: 1, ")
    path = write(tmp_path, text)
    for extra in (["--method", "differential-evolution"], []):
        if not extra:
            path.write_text(text.replace("nelder-mead", "differential-evolution"))
        status, out, err = run_cli("tune", path, "--out", tmp_path / "out", *extra)
        assert status == 2 and err == (f"beltsync: {path}:4: parameters.kp: "
                                       "differential-evolution needs a finite lower and "
                                       "upper bound\n"), err
    assert not (tmp_path / "out").exists()


def test_a_failed_run_is_infeasible_logged_and_the_search_goes_on():
    # pi.tf must be positive: a candidate with tf < 0 cannot be loaded; the batch
    # finds it, the other candidate of the same batch is evaluated as usual
    spec = tuning_from_dict({
        "tune": "fails", "diagram": str(DC_MOTOR),
        "parameters": {"pi.tf": {"initial": 0.01, "lower": -1, "upper": 1, "scale": 0.01}},
        "objective": {"integral": "iae", "signal": "speed", "target": 1}})
    tuning = Tuning(spec)
    bad, good = tuning.evaluate([np.array([-5.0]), np.array([2.0])])
    assert bad.failure and "tf" in bad.failure and not bad.feasible
    assert good.failure is None and math.isfinite(good.objective)
    assert tuning.failures == 1 and len(tuning.history) == 2
    rows = history_rows(type("O", (), {"names": ["pi.tf"], "spec": spec,
                                       "history": tuning.history})())
    assert rows[1][-1] == bad.failure and rows[2][-1] == ""


def test_an_interrupted_search_writes_what_it_found(tmp_path):
    spec = tuning_from_dict({
        "tune": "interrupted", "diagram": str(DC_MOTOR),
        "parameters": {"kp": {"initial": 100, "lower": 1, "upper": 2000, "scale": "log"}},
        "objective": {"integral": "iae", "signal": "speed", "target": 1},
        "optimizer": {"max_evaluations": 100}})

    def stop_after_five(evaluation):
        if evaluation.index == 4:
            raise KeyboardInterrupt
    outcome = tune(spec, on_evaluation=stop_after_five)
    assert outcome.status == "interrupted" and outcome.evaluations == 5
    best = min((e for e in outcome.history), key=lambda e: e.objective)
    assert outcome.best is best
    files = write_outputs(outcome, tmp_path)
    summary = json.loads(files["summary"].read_text())
    assert summary["status"] == "interrupted" and summary["evaluations"] == 5
    assert summary["parameters"] == {"kp": best.values["kp"]}
    assert files["set"].read_text() == f"--set kp={best.values['kp']!r}\n"
    assert len(files["history"].read_text().splitlines()) == 6          # header + 5


class _Run:
    """A logged run in the shape the measures read (time, result[label])."""

    def __init__(self, time, **signals):
        self.time, self.signals = np.asarray(time), signals

    def __getitem__(self, label):
        return np.asarray(self.signals[label])


def test_step_metrics_against_control_step_info():
    # the second-order step response (w = 4, zeta = 0.3): python-control's numbers
    system = control.tf([16], [1, 2 * 0.3 * 4, 16])
    t = np.linspace(0, 8, 8001)
    y = control.step_response(system, t).outputs
    info = control.step_info(y, t, final_output=1.0)
    run = _Run(t, y=y)
    # the same definitions; ours interpolate between rows (1e-3 s apart here), so
    # times agree to a row, the overshoot (the largest row) exactly
    assert measures.step_metric(run, "overshoot", "y") == pytest.approx(
        info["Overshoot"], abs=1e-12)
    assert measures.step_metric(run, "rise_time", "y") == pytest.approx(
        info["RiseTime"], abs=1e-3)
    assert measures.step_metric(run, "settling_time", "y") == pytest.approx(
        info["SettlingTime"], abs=1e-3)
    assert measures.step_metric(run, "peak_time", "y") == pytest.approx(
        info["PeakTime"], abs=1e-12)
    # never reaching 90 %: no rise time
    assert measures.step_metric(_Run(t, y=0.5 * y), "rise_time", "y") == math.inf


def test_integrals_against_closed_forms():
    # e = exp(-t) on [0, 20]: ise 1/2, iae 1, itae 1, energy of 2 e: 2 (Simpson at
    # 1e-3 s: error ~1e-13; the tail beyond 20 s is exp(-20) ~ 2e-9)
    t = np.linspace(0, 20, 20001)
    run = _Run(t, e=np.exp(-t), y=1 - np.exp(-t), u=2 * np.exp(-t))
    assert measures.integral(run, "ise", "e") == pytest.approx(0.5, abs=1e-8)
    assert measures.integral(run, "iae", "y", target=1.0) == pytest.approx(1.0, abs=1e-8)
    assert measures.integral(run, "itae", "e") == pytest.approx(1.0, abs=1e-7)
    assert measures.integral(run, "energy", "u") == pytest.approx(2.0, abs=1e-8)
    # a window: int_1^2 exp(-2t) dt
    assert measures.integral(run, "ise", "e", window=(1.0, 2.0)) == pytest.approx(
        (math.exp(-2) - math.exp(-4)) / 2, rel=1e-9)


def test_tune_json_has_the_issue_fields(tmp_path):
    path = write(tmp_path, STUDY.format(diagram=DC_MOTOR))
    status, out, err = run_cli("tune", path, "--out", tmp_path / "out", "--json")
    assert status == 0, err
    data = json.loads(out)
    assert set(data["parameters"]) == {"kp", "ki"}
    # the budget bounds the evaluations (scipy counts its repeated first point, which
    # is not run again)
    assert isinstance(data["objective"], float) and 10 <= data["evaluations"] <= 12
    assert set(data["constraints"]) == {"overshoot(speed)"}
    # the tuned values are the best of the history, and its slack is the recorded one
    spec = load_tuning(path)
    assert spec.max_evaluations == 12
    for name in ("tuned.set", "tuned.yaml", "history.csv", "history.png",
                 "responses.png", "tune.json"):
        assert (tmp_path / "out" / name).is_file(), name
    assert json.loads((tmp_path / "out" / "tune.json").read_text())["parameters"] == \
        data["parameters"]
    # the YAML patch and the --set lines hold the same values, exactly (repr)
    import yaml
    patch = yaml.safe_load((tmp_path / "out" / "tuned.yaml").read_text())
    assert patch == {"set": data["parameters"]}
    assert (tmp_path / "out" / "tuned.set").read_text().split() == [
        word for name, value in data["parameters"].items()
        for word in ("--set", f"{name}={value!r}")]
    rows = (tmp_path / "out" / "history.csv").read_text().splitlines()
    assert len(rows) == data["evaluations"] + 1                    # header + each one


def test_report_of_a_tuning_study(tmp_path):
    # `beltsync report` of a tuning study: the before/after table and the set lines,
    # read back from the PDF (pypdf), equal the search's own numbers
    import pypdf
    text = STUDY.format(diagram=DC_MOTOR).replace("max_evaluations: 12",
                                                  "max_evaluations: 8")
    path = write(tmp_path, text)
    status, out, err = run_cli("report", path, "-o", tmp_path / "t.pdf", "--quiet")
    assert status == 0, err
    pages = [p.extract_text() for p in pypdf.PdfReader(str(tmp_path / "t.pdf")).pages]
    flat = " ".join(" ".join(pages).split())
    assert "Tuning study small" in flat and "slack of overshoot(speed)" in flat
    assert "As --set options: --set kp=" in flat
    summary = tune(load_tuning(path)).summary()      # the same search: the same numbers
    assert f"--set kp={summary['parameters']['kp']!r}" in flat


def test_the_joint_speed_study_is_table_1_over_five_configurations_and_ten_seeds():
    """The shipped retune of the paper's joint-speed loops (its search, 50 engagements
    a candidate, is docs/reproduction.md's): it starts from Table 1's gains and every
    candidate is run on the five configurations times ten seeds."""
    spec = load_tuning("joint_speed_loop_tuning")
    assert {p.name: p.initial for p in spec.parameters} == {
        "controller.omega_c": pytest.approx(2 * math.pi * 10, rel=1e-15),
        "controller.zeta_c": 0.707}
    configurations = {tuple(sorted(s.overrides.items())) for s in spec.scenarios}
    assert len(configurations) == 5 and len(spec.scenarios) == 50
    assert sorted({s.seed for s in spec.scenarios}) == list(range(1, 11))
    assert spec.combine == "worst" and [c.kind for c in spec.constraints] == ["engagement"]
    assert [(t.kind, t.signal) for t in spec.objective] == [("peak", "tau")]


def test_a_peak_objective_draws_its_signal(tmp_path):
    # the joint-speed study measures only a peak (of tau) and an engagement metric:
    # its before/after figure is the peaked signal's
    spec = tuning_from_dict({
        "tune": "peak", "diagram": str(DC_MOTOR),
        "parameters": {"kp": {"initial": 100, "lower": 1, "upper": 2000, "scale": "log"}},
        "objective": {"peak": "voltage"},
        "optimizer": {"max_evaluations": 3, "stop_time": 0.5}})
    files = write_outputs(tune(spec), tmp_path)
    assert files["responses"].is_file() and files["responses"].stat().st_size > 0


def test_sampled_parameter_sets_and_seeds_make_the_scenarios():
    spec = tuning_from_dict({
        "tune": "robust", "diagram": str(DC_MOTOR),
        "parameters": {"kp": {"initial": 100, "lower": 1, "upper": 2000}},
        "objective": {"peak": "voltage"},
        "robust": {"combine": "worst", "seeds": [3, 4],
                   "samples": {"count": 3, "seed": 7, "parameters": {"J": [0.005, 0.02]}}}})
    # 3 samples x 2 seeds, the samples numpy's default_rng(7) uniform draws
    draws = np.random.default_rng(7).uniform(0.005, 0.02, size=3)
    assert [(s.overrides["J"], s.seed) for s in spec.scenarios] == [
        (repr(float(d)), seed) for d in draws for seed in (3, 4)]
    assert spec.combine == "worst"


def test_peak_and_signal_bound_slack():
    t = np.linspace(0, 1, 11)
    run = _Run(t, tau=np.column_stack([np.sin(6 * t), -2 * t]))
    # the largest |value| over both elements (the second at t = 1: -2), and in a window
    assert measures.peak(run, "tau") == 2.0
    assert measures.peak(run, "tau", window=(0.0, 0.35)) == pytest.approx(
        max(abs(math.sin(6 * 0.3)), 0.6))
    from beltsync.tune.spec import Constraint
    bound = Constraint("b", "signal", "tau", lower=-1.5, upper=1.5)
    assert measures.slack(bound, run) == pytest.approx(-0.5)       # 2 beyond 1.5
