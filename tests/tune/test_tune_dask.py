"""A tuning search on Dask workers (issue 27, "local or on Dask as sweeps are"): the
same outcome, bit for bit, as the search in this process, for differential
evolution's generations and the gradient's perturbed points over two scenarios; a
worker killed mid-search costs only its chunk; a chunk that keeps failing makes its
candidates failed and the search goes on; the command's options."""

import json
import logging
import os
import signal
import threading
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from beltsync.tune import tune, tuning_from_dict  # noqa: E402
from beltsync.tune.evaluate import DaskEvaluator  # noqa: E402
from cli_run import run_cli  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DC_MOTOR = ROOT / "diagrams" / "examples" / "dc_motor.yaml"

# two scenarios (a second amplifier limit) combined by their worst, a step envelope
# and (for the gradient, whose batches are small) a margin, linearized on the workers
# (80 ms a case: the margin's frequency sweep); short runs (1 s) and small budgets
STUDY = {
    "tune": "small_dask", "diagram": str(DC_MOTOR),
    "parameters": {"kp": {"initial": 100, "lower": 1, "upper": 2000, "scale": "log"},
                   "ki": {"initial": 200, "lower": 1, "upper": 20000, "scale": "log"}},
    "objective": {"integral": "iae", "signal": "speed", "target": 1},
    "constraints": [{"step": "speed", "reference": 1, "overshoot": 20},
                    {"margin": "phase_margin", "break_at": "motor.y", "min": 45,
                     "set": {"w_ref": 0}}],
    "robust": {"combine": "worst",
               "scenarios": [{"name": "24 V", "set": {"v_max": 24}},
                             {"name": "12 V", "set": {"v_max": 12}}]},
    "optimizer": {"stop_time": 1.0}}


def study(method: str, budget: int):
    data = {**STUDY, "optimizer": {**STUDY["optimizer"], "method": method,
                                   "max_evaluations": budget}}
    if method != "gradient":
        data["constraints"] = STUDY["constraints"][:1]
    return tuning_from_dict(data, file="small_dask")


def trace(outcome) -> list:
    """Everything the search found, in order (floats compared exactly)."""
    return [(e.index, e.values, e.objective, e.slacks, e.merit, e.failure)
            for e in outcome.history] + [outcome.best.index, outcome.status,
                                         outcome.message, outcome.failures]


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0",   # None: 8787, maybe taken
                                  silence_logs=logging.ERROR) as running:
        yield running


@pytest.fixture(scope="module")
def local():
    return {method: tune(study(method, budget))
            for method, budget in (("differential-evolution", 44), ("gradient", 16))}


@pytest.mark.parametrize("method", ["differential-evolution", "gradient"])
def test_dask_gives_the_same_search(local, cluster, method):
    budget = 44 if method == "differential-evolution" else 16
    lines = []
    outcome = tune(study(method, budget), progress=lines.append, scheduler="dask",
                   address=cluster.scheduler_address)
    assert trace(outcome) == trace(local[method])
    # the search evaluated batches: a generation is 20 candidates, a gradient 3
    assert outcome.evaluations >= (40 if method == "differential-evolution" else 7)
    assert lines and all(line.startswith("tune: ") and "evaluations, best objective"
                         in line for line in lines)


def test_the_command_prints_the_same_summary(local, cluster, tmp_path):
    path = tmp_path / "study.yaml"
    import yaml
    data = {**STUDY, "optimizer": {**STUDY["optimizer"], "method": "gradient",
                                   "max_evaluations": 16}}
    path.write_text(yaml.safe_dump(data))
    status, out, err = run_cli("tune", path, "--out", tmp_path / "out", "--json",
                               "--scheduler", "dask", "--address",
                               cluster.scheduler_address)
    assert status == 0, err
    summary = json.loads(out)
    expected = local["gradient"].summary()
    for key in ("parameters", "objective", "constraints", "evaluations", "status"):
        assert summary[key] == expected[key], key


def test_model_tune_on_dask_is_the_local_search(cluster):
    import beltsync
    model = beltsync.load(DC_MOTOR)
    arguments = ({"kp": STUDY["parameters"]["kp"]}, STUDY["objective"])
    options = {"optimizer": {"method": "gradient", "max_evaluations": 7, "stop_time": 1.0}}
    here = model.tune(*arguments, **options)
    there = model.tune(*arguments, **options, scheduler="dask",
                       address=cluster.scheduler_address)
    assert trace(there) == trace(here) and here.evaluations >= 4


def test_an_interrupted_search_on_dask_keeps_what_it_found(local, cluster, tmp_path):
    from beltsync.tune.output import write_outputs

    def stop_after_nine(evaluation):
        if evaluation.index == 8:
            raise KeyboardInterrupt
    outcome = tune(study("gradient", 16), on_evaluation=stop_after_nine,
                   scheduler="dask", address=cluster.scheduler_address)
    assert outcome.status == "interrupted" and outcome.evaluations == 9
    assert trace(outcome)[:9] == trace(local["gradient"])[:9]      # the same nine
    files = write_outputs(outcome, tmp_path)
    assert len(files["history"].read_text().splitlines()) == 10          # header + 9


@pytest.mark.parametrize("options, message", [
    (["--address", "tcp://127.0.0.1:1"], "--address needs --scheduler dask"),
    (["--scheduler", "dask", "--jobs", "-1"], "--jobs -1: must be at least 0"),
])
def test_bad_scheduler_options_are_one_line_exit_2(tmp_path, options, message):
    status, out, err = run_cli("tune", "dc_motor_tuning", "--out", tmp_path / "out",
                               *options)
    assert status == 2 and err == f"beltsync: {message}\n", err
    assert not (tmp_path / "out").exists()


def test_a_run_that_fails_on_a_worker_is_the_same_failed_candidate(cluster):
    """A case the diagram refuses to load (pi.tf < 0) fails its candidate on a worker
    as here: the same message; the other candidate of the batch is measured."""
    import numpy as np

    from beltsync.tune import Tuning
    spec = tuning_from_dict({
        "tune": "fails", "diagram": str(DC_MOTOR),
        "parameters": {"pi.tf": {"initial": 0.01, "lower": -1, "upper": 1, "scale": 0.01}},
        "objective": {"integral": "iae", "signal": "speed", "target": 1},
        "optimizer": {"stop_time": 0.5}})
    points = [np.array([-5.0]), np.array([2.0])]
    here = Tuning(spec).evaluate(points)
    with DaskEvaluator(spec, cluster.scheduler_address) as evaluator:
        there = Tuning(spec, evaluator=evaluator).evaluate(points)
    assert here[0].failure and "tf" in here[0].failure and here[1].failure is None
    assert [(e.failure, e.objective, e.merit) for e in there] == \
        [(e.failure, e.objective, e.merit) for e in here]


def test_a_chunk_that_keeps_failing_makes_its_candidates_failed():
    """A chunk Dask gave up on (its workers lost ``allowed-failures`` times) is failed
    cases, each with the worker's error; the other chunks are measured."""
    import concurrent.futures

    from beltsync.tune import Tuning
    from beltsync.tune.evaluate import measure_chunk

    spec = study("gradient", 16)

    class Client:
        """Runs chunks here; the second chunk's worker is lost for good."""

        def __init__(self):
            self.chunks = 0

        def submit(self, function, *args, pure):
            future = concurrent.futures.Future()
            self.chunks += 1
            if self.chunks == 2:
                future.set_exception(RuntimeError("KilledWorker: lost 3 times"))
            else:
                future.set_result(function(*args))
            return future

    evaluator = DaskEvaluator(spec)
    evaluator._client, evaluator.workers = Client(), 2
    tuning = Tuning(spec, evaluator=evaluator)
    first, second = tuning.evaluate([tuning.z0, tuning.z0 + 0.1])   # 4 cases, 2 chunks
    assert evaluator._client.chunks == 2
    cases = [{**s.overrides, "kp": "100.0", "ki": "200.0"} for s in spec.scenarios]
    # the worst of the two scenarios, measured here on their own: the same floats
    assert first.failure is None and first.objective == max(
        objective for objective, _ in measure_chunk(spec, cases))
    assert second.failure == ("the worker running this chunk failed: RuntimeError: "
                              "KilledWorker: lost 3 times")
    assert not second.feasible and tuning.failures == 1


def test_a_worker_killed_mid_search_costs_only_its_chunk(local, cluster):
    """One of the two workers is killed (SIGKILL) while it runs a chunk of
    differential evolution's first generation (40 cases, two chunks of 20; the
    cluster's scheduler, in this process, says when the worker holds one): Dask runs
    the chunk again (the nanny restarts the killed worker) and the search is the one
    made in this process."""
    import time
    with distributed.Client(cluster) as client:
        pids = client.run(os.getpid)
    address, victim = min(pids.items(), key=lambda item: item[1])
    killed = []

    def kill_when_busy():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            worker = cluster.scheduler.workers.get(address)
            if worker is not None and worker.processing:
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)
                return
            time.sleep(0.001)

    def start_killer(evaluation):
        if evaluation.index == 1 and not killed:     # the initial population is in
            threading.Thread(target=kill_when_busy, daemon=True).start()
    outcome = tune(study("differential-evolution", 44), on_evaluation=start_killer,
                   scheduler="dask", address=cluster.scheduler_address)
    assert killed
    assert trace(outcome) == trace(local["differential-evolution"])
