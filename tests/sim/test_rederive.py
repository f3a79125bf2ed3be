"""Cases derived from a resolved first case (beltsync.sim.rederive) against the same
cases resolved from the file: every leaf's parameters, the initial state and the stop
condition equal, bit for bit, and only the blocks that read a changed value made again.

The diagram has a composite (a constant plus seeded noise whose stream is ``2*seed +
1``, as the manipulator's sources are) and a noise source of its own, so the seed
reaches two primitives through expressions, one of them inside the composite.
"""

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.errors import DiagramError, SimulationError
from beltsync.sim.batch import simulate_batch
from beltsync.sim.layout import make_layout
from beltsync.sim.rederive import (CaseDeriver, NeedsResolution, StructureChanged,
                                   names_in)
from beltsync.sim.run import simulate
from beltsync.sim.semantics import Rules

SOURCE = """\
block: noisy_source
parameters:
  level: 1.0
  spread: 0.5
  seed: 0
  period: 0.01
outputs:
  y: total.y
blocks:
  drive: {type: constant, value: level}
  noise: {type: uniform_noise, low: -spread, high: spread, seed: 2*seed + 1, sample_time: period}
  total: {type: sum, signs: "++"}
wires:
  - drive.y -> total.u1
  - noise.y -> total.u2
"""

DIAGRAM = """\
diagram: noisy_plant
parameters:
  level: 1.0
  threshold: 0.6
  spread: 0.5
  small: spread / 5           # read by another parameter: evaluated again after it
  tau: 0.2
  t_end: 1.0
seed: 3
blocks:
  source: {type: noisy_source, level: level, spread: spread, seed: seed}
  other: {type: uniform_noise, low: -small, high: small, seed: seed + 7, sample_time: 0.02}
  total: {type: sum, signs: "++"}
  lag: {type: transfer_function, num: [1], den: [tau, 1]}
wires:
  - source.y -> total.u1
  - other.y -> total.u2
  - total.y -> lag.u
solver: {method: ode5, step: 1.0e-3, stop_time: t_end}
stop: {signal: lag.y, above: threshold}
log:
  y: lag.y
  drive: total.y
"""

BASE = {"seed": "1"}

#: (overrides of a case, the leaves the derivation must make again)
CASES = [
    ({"seed": "5"}, {"source.noise", "other"}),
    ({"seed": "5", "level": "0.8"}, {"source.noise", "source.drive", "other"}),
    ({"seed": "1", "spread": "0.3"}, {"source.noise", "other"}),
    ({"seed": "1", "source.spread": "0.25"}, {"source.noise"}),
    ({"seed": "1", "source.noise.low": "-0.2"}, {"source.noise"}),
    ({"seed": "1", "tau": "0.3"}, {"lag"}),
    ({"seed": "1", "threshold": "0.5"}, set()),
    ({}, {"source.noise", "other"}),                     # the file's seed, 3
    ({"seed": "1", "other.seed": "11"}, {"other"}),
    ({"seed": "2", "source.seed": "9"}, {"source.noise", "other"}),
]


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rederive")
    (folder / "noisy_source.yaml").write_text(SOURCE)
    path = folder / "noisy_plant.yaml"
    path.write_text(DIAGRAM)
    return path


@pytest.fixture(scope="module")
def deriver(path):
    model = load_model(path, BASE)
    layout = make_layout(model, 1e-3)
    return CaseDeriver(model, BASE, layout, Rules(model, layout))


def _same_value(a, b) -> bool:
    """Equal and of the same type (arrays: same dtype, shape and elements)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_same_value(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize("overrides, remade", CASES)
def test_a_derived_case_is_the_case_resolved_from_its_file(path, deriver, overrides,
                                                           remade):
    derived = deriver.derive(overrides)
    model = load_model(path, overrides)
    layout = make_layout(model, 1e-3)
    rules = Rules(model, layout)
    fresh = tuple(leaf.block.params for leaf in layout.flat.leaves)
    assert [leaf.path for leaf in layout.flat.leaves] == \
        [leaf.path for leaf in deriver.layout.flat.leaves]
    for leaf, a, b in zip(layout.flat.leaves, derived.params, fresh):
        assert _same_value(a, b), leaf.path
    assert np.array_equal(derived.x0, layout.initial_state())
    assert (derived.threshold, derived.after) == (rules.threshold, rules.after)
    assert derived.seed == model.params["seed"]
    assert set(derived.changed) == remade
    # the leaves not made again are the first case's objects
    for i, leaf in enumerate(deriver.layout.flat.leaves):
        if leaf.path not in remade:
            assert derived.params[i] is leaf.block.params


def test_a_seed_changes_the_noise_streams(deriver):
    # the derivation is not the first case again: the two streams are 2*5 + 1 and 5 + 7
    derived = deriver.derive({"seed": "5"})
    index = deriver.index
    assert derived.params[index["source.noise"]].seed == 11
    assert derived.params[index["other"]].seed == 12


def test_what_is_not_derived(deriver):
    with pytest.raises(StructureChanged, match="lag"):
        deriver.derive({"seed": "1", "lag.den": "[0.1, 0.2, 1]"})    # two states
    with pytest.raises(NeedsResolution):
        deriver.derive({"seed": "1", "t_end": "0.5"})                  # a solver setting
    with pytest.raises(NeedsResolution):
        deriver.derive({"seed": "1", "no_such": "1"})
    with pytest.raises(NeedsResolution):
        deriver.derive({"seed": "1", "nothing.here": "1"})


def test_names_read_by_raw_values():
    assert names_in("2*seed + 1") == {"2*seed + 1", "seed"}
    assert names_in(["a", 2, "sin(b)"]) == {"a", "b", "sin(b)", "sin"}
    assert names_in(3.0) == frozenset()
    assert names_in("++") == {"++"}                  # not an expression: looked up whole


class _Loader:
    """The default loader's behaviour (the file with a case's overrides), counting its
    calls: a batch derives every case after the first."""

    batch_overrides: dict = {}

    def __init__(self, path):
        self.path, self.calls = path, 0

    def __call__(self, overrides):
        self.calls += 1
        return load_model(self.path, overrides)


SEEDS = [1, 2, 3, 4, 5]
OVERRIDES = [{}, {"threshold": "0.4"}, {"level": "0.8", "source.spread": "0.2"},
             {"threshold": "5"}, {"tau": "0.25"}]


def test_a_derived_batch_is_each_case_run_alone(path):
    loader = _Loader(path)
    batch = simulate_batch(load_model(path), seeds=SEEDS, overrides=OVERRIDES,
                           loader=loader)
    assert loader.calls == 1
    reasons = []
    for i, (seed, overrides) in enumerate(zip(SEEDS, OVERRIDES)):
        single = simulate(load_model(path, {**overrides, "seed": str(seed)}),
                          engine="compiled")
        reasons.append(single.stop_reason)
        assert batch.seed[i] == seed
        assert batch.stop_reason[i] == single.stop_reason
        assert batch.stop_time[i] == single.stop_time            # bit for bit
        assert batch.message[i] == single.message
        for label, values in single.signals.items():
            assert batch.final[label][i] == values[-1]
            assert batch.minimum[label][i] == values.min()
            assert batch.maximum[label][i] == values.max()
    assert reasons.count("condition") == 4 and reasons[3] == "stop_time"


def test_a_batch_refuses_a_case_of_another_structure(path):
    with pytest.raises(SimulationError, match="case 1 .* changes the structure of block "
                                              "'lag'"):
        simulate_batch(load_model(path), seeds=[1, 2],
                       overrides=[{}, {"lag.den": "[0.1, 0.2, 1]"}])


def test_a_case_that_does_not_load_gives_the_loaders_error(path):
    with pytest.raises(DiagramError, match="no parameter 'no_such'"):
        simulate_batch(load_model(path), seeds=[1, 2], overrides=[{}, {"no_such": "1"}])


def test_an_api_batch_derives_its_cases_over_the_models_own_overrides(path):
    # the model's own set (level 0.9) holds for a case that does not set level, also
    # after a case that did: the api's loader says what it adds to every case
    import beltsync
    model = beltsync.load(path, set={"level": "0.9"})
    batch = model.simulate_batch(seeds=[1, 2], set=[{"level": "0.5"}, {}],
                                 engine="compiled")
    for i, (seed, level) in enumerate([(1, "0.5"), (2, "0.9")]):
        alone = simulate(load_model(path, {"level": level, "seed": str(seed)}),
                         engine="compiled")
        assert batch.stop_time[i] == alone.stop_time                # bit for bit
        assert batch.final["drive"][i] == alone["drive"][-1]
