"""A batch's chunks on worker threads (beltsync.sim.batch_threads): any number of
threads, and chunks finished in any order, give each case the run it has alone.

The diagram: a lag driven by seeded sample-and-hold noise, stopping when its output
rises above a threshold (the crossing located after the compiled run), with runs of
different lengths (so the threads' chunks end out of order).
"""

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.sim.batch import simulate_batch
from beltsync.sim.run import simulate

DIAGRAM = """\
diagram: noisy_lag_threads
parameters:
  threshold: 0.7
seed: 3
blocks:
  drive: {type: constant, value: 1.0}
  noise: {type: uniform_noise, low: -0.8, high: 0.8, seed: seed, sample_time: 0.01}
  total: {type: sum, signs: "++"}
  lag: {type: transfer_function, num: [1], den: [0.2, 1]}
wires:
  - drive.y -> total.u1
  - noise.y -> total.u2
  - total.y -> lag.u
solver: {method: ode5, step: 1.0e-3, stop_time: 1.0}
stop: {signal: lag.y, above: threshold}
log:
  y: lag.y
"""

SEEDS = list(range(40))


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    path = tmp_path_factory.mktemp("threads") / "noisy_lag_threads.yaml"
    path.write_text(DIAGRAM)
    return path


@pytest.fixture(scope="module")
def batches(path):
    model = load_model(path)
    return {threads: simulate_batch(model, seeds=SEEDS, threads=threads)
            for threads in (1, 2, 3)}


def test_every_number_of_threads_gives_the_same_batch(batches):
    one = batches[1]
    assert len(set(np.round(one.stop_time, 6))) > 10      # runs of many lengths
    for threads in (2, 3):
        other = batches[threads]
        assert other.stop_reason == one.stop_reason
        assert other.message == one.message
        assert np.array_equal(other.stop_time, one.stop_time)
        for table in ("final", "minimum", "maximum"):
            assert np.array_equal(getattr(other, table)["y"], getattr(one, table)["y"])


@pytest.mark.parametrize("seed", [0, 17, 39])
def test_a_threaded_case_is_the_case_run_alone(path, batches, seed):
    single = simulate(load_model(path, {"seed": str(seed)}), engine="compiled")
    batch = batches[2]
    assert batch.seed[seed] == seed
    assert batch.stop_reason[seed] == single.stop_reason
    assert batch.stop_time[seed] == single.stop_time                # bit for bit
    assert batch.final["y"][seed] == single["y"][-1]
    assert batch.minimum["y"][seed] == single["y"].min()
    assert batch.maximum["y"][seed] == single["y"].max()
