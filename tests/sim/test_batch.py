"""Batched ensembles (beltsync.sim.batch): every case of a batch is, bit for bit, the
run of that case on its own.

The diagram is a small lag driven by a constant plus seeded sample-and-hold noise,
stopping when its output rises above a threshold: the crossing is located inside a
step (the part of a run's end a batch does outside the compiled call), the seed and
the threshold differ between cases, and one case never crosses (stop time).
"""

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.errors import SimulationError
from beltsync.sim.batch import batch_cases, simulate_batch
from beltsync.sim.run import simulate

DIAGRAM = """\
diagram: noisy_lag
parameters:
  level: 1.0
  threshold: 0.6
seed: 3
blocks:
  drive: {type: constant, value: level}
  noise: {type: uniform_noise, low: -0.5, high: 0.5, seed: seed, sample_time: 0.01}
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
  drive: total.y
"""

SEEDS = [1, 2, 3, 4]
OVERRIDES = [{}, {"threshold": "0.4"}, {"level": "0.8"}, {"threshold": "5"}]


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    path = tmp_path_factory.mktemp("batch") / "noisy_lag.yaml"
    path.write_text(DIAGRAM)
    return path


def alone(path, seed, overrides, engine):
    return simulate(load_model(path, {**overrides, "seed": str(seed)}), engine=engine)


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_each_case_of_a_batch_is_the_case_run_alone(path, engine):
    batch = simulate_batch(load_model(path), seeds=SEEDS, overrides=OVERRIDES,
                           engine=engine)
    assert batch.engine == engine and len(batch) == len(SEEDS)
    reasons = []
    for i, (seed, overrides) in enumerate(zip(SEEDS, OVERRIDES)):
        single = alone(path, seed, overrides, engine)
        reasons.append(single.stop_reason)
        assert batch.seed[i] == seed
        assert batch.stop_reason[i] == single.stop_reason
        assert batch.stop_time[i] == single.stop_time           # bit for bit
        assert batch.message[i] == single.message
        for label, values in single.signals.items():
            assert batch.final[label][i] == values[-1]
            assert batch.minimum[label][i] == values.min()
            assert batch.maximum[label][i] == values.max()
    # the cases end both ways, and the threshold of each case is its own
    assert reasons == ["condition", "condition", "condition", "stop_time"]
    assert batch.stop_time[1] < batch.stop_time[0]
    metrics = batch.metrics()
    assert set(metrics) == {f"{label}_{kind}" for label in ("y", "drive")
                            for kind in ("final", "min", "max")}


def test_one_thread_gives_the_same_batch(path):
    # threads=1 is the loop compiled without numba's thread pool (worker processes)
    threaded = simulate_batch(load_model(path), seeds=SEEDS, overrides=OVERRIDES)
    serial = simulate_batch(load_model(path), seeds=SEEDS, overrides=OVERRIDES, threads=1)
    assert serial.stop_reason == threaded.stop_reason
    assert np.array_equal(serial.stop_time, threaded.stop_time)
    for label in threaded.final:
        for table in ("final", "minimum", "maximum"):
            assert np.array_equal(getattr(serial, table)[label],
                                  getattr(threaded, table)[label])


def test_a_logged_batch_keeps_every_run_as_simulate_gives_it(path):
    batch = simulate_batch(load_model(path), seeds=SEEDS[:2], log=True)
    for seed, result in zip(SEEDS[:2], batch.results):
        single = alone(path, seed, {}, "compiled")
        assert np.array_equal(result.time, single.time)
        for label in single.signals:
            assert np.array_equal(result[label], single[label])
        assert np.array_equal(result.final_state, single.final_state)


def test_cases_must_match():
    with pytest.raises(SimulationError, match="one of each per case"):
        batch_cases(seeds=[1, 2], overrides=[{}])
    with pytest.raises(SimulationError, match="at least one case"):
        batch_cases()
    with pytest.raises(SimulationError, match="whole number"):
        batch_cases(seeds=[1.5])
    assert batch_cases(seeds=[7], overrides=[{"level": "2"}]) == [{"level": "2", "seed": "7"}]


DIVERGING = """\
diagram: diverging
blocks:
  drive: {type: constant, value: 1.0}
  grow: {type: transfer_function, num: [1], den: [-0.001, 1]}
  gap: {type: sum, signs: "+-"}
wires:
  - drive.y -> grow.u
  - grow.y -> gap.u1
  - grow.y -> gap.u2
solver: {method: ode5, step: 1.0e-3, stop_time: 1.0}
log:
  y: grow.y
  gap: gap.y
"""


def test_a_diverging_case_keeps_its_infinite_and_nan_extremes(tmp_path):
    # y = e^(1000 t) - 1 overflows near t = 0.71 s, hundreds of rows in (the extremes
    # of a run without kept rows are folded from a buffer of rows): its last row is
    # not finite, gap = y - y NaN there, and the extremes keep that as np.min/max do
    path = tmp_path / "diverging.yaml"
    path.write_text(DIVERGING)
    single = simulate(load_model(path), engine="compiled")
    assert single.stop_reason == "nonfinite"
    assert not np.isfinite(single["y"][-1]) and np.isnan(single["gap"][-1])
    assert np.isfinite(single["y"][:-1]).all()
    assert single.time.size > 200                  # more rows than one buffer
    batch = simulate_batch(load_model(path), overrides=[{}, {}], engine="compiled")
    for i in range(2):
        assert batch.stop_reason[i] == "nonfinite"
        assert batch.stop_time[i] == single.stop_time
        for label, values in single.signals.items():
            np.testing.assert_array_equal(batch.final[label][i], values[-1])
            np.testing.assert_array_equal(batch.minimum[label][i], values.min())
            np.testing.assert_array_equal(batch.maximum[label][i], values.max())
