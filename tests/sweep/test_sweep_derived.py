"""A chunk's cases derived from its first case (the batch given the overrides) give the
rows of the cases loaded and run one by one: on a capture map with a choice of
diagrams (one of them a block change made in memory) and cells out of reach, however
the runs are chunked, and a chunk of cases that all load loads each diagram once."""

import dataclasses
from pathlib import Path

import pytest

from beltsync.sweep import load_sweep
from beltsync.sweep import diagrams as sweep_diagrams
from beltsync.sweep.cases import cases
from beltsync.sweep.runner import run_case, run_chunk

# two laws (LHG, and the soft catch: LHG's file with its guidance block changed) on a
# 4 x 4 grid of start points whose four corners are out of the arm's reach; logs kept
# for the engagement metrics
TINY_MAP = Path(__file__).resolve().parents[1] / "guidance" / "tiny_map.yaml"


@pytest.fixture(scope="module")
def spec():
    return load_sweep(TINY_MAP)


@pytest.fixture(scope="module")
def alone(spec):
    """Every run loaded and run on its own (``run_case``: ``simulate`` of the case's
    model, no batch)."""
    return [run_case(spec, case) for case in cases(spec)]


def _exact(row: dict) -> str:
    """A row as text that tells every value apart (repr of each float: its exact
    value; NaN equal to NaN), in column order."""
    return repr(list(row.items()))


@pytest.mark.parametrize("size", [32, 5, 3])
def test_derived_chunks_give_the_rows_of_runs_made_alone(spec, alone, size):
    """Chunks of 32 (one chunk: each law one group, its corners at positions 0, 3, 12
    and 15), 5 and 3 (chunks straddling the two laws, a corner first, last or inside a
    chunk): every row, error rows included, is the row of the run made alone."""
    rows = []
    for start in range(0, spec.size, size):
        rows += run_chunk(spec, cases(spec, start, start + size))
    assert [r["index"] for r in rows] == list(range(spec.size))
    failed = [r for r in rows if r["stop_reason"] == "error"]
    assert len(failed) == 8 and all(abs(r["x_P0"]) == abs(r["y_P0"]) == 1.875
                                    for r in failed)
    assert all("theta2_0" in r["message"] for r in failed)
    assert [_exact(r) for r in rows] == [_exact(r) for r in alone]


def test_a_chunk_that_loads_loads_each_diagram_once(spec, alone, monkeypatch):
    """The 24 reachable runs of both laws as one chunk: two loads of a diagram (the
    first case of each law; the others derived from it), where loading each case
    makes 24."""
    loads = []
    load_choice = sweep_diagrams.load_choice

    def counted(choice, overrides, check=True, allow_paths=()):
        loads.append(choice.name)
        return load_choice(choice, overrides, check=check, allow_paths=allow_paths)
    monkeypatch.setattr(sweep_diagrams, "load_choice", counted)
    reachable = [c for c, row in zip(cases(spec), alone) if row["stop_reason"] != "error"]
    assert len(reachable) == 24
    rows = run_chunk(spec, reachable)
    assert sorted(loads) == ["lhg", "soft"]
    assert [_exact(r) for r in rows] == [_exact(alone[c.index]) for c in reachable]


def test_the_seed_of_a_study_without_seeds_is_the_diagrams(spec, alone):
    """A study without ``seeds:`` runs the diagram's own seed (1): the derived rows
    say so, as the rows of the runs made alone do."""
    unseeded = dataclasses.replace(spec, seeds=())
    chunk = cases(unseeded, 4, 12)
    rows = run_chunk(unseeded, chunk)
    assert [r["seed"] for r in rows] == [r["seed"] for r in
                                         (run_case(unseeded, c) for c in chunk)] == [1] * 8
    # the same runs as the study's seed 1
    assert [_exact(r) for r in rows] == [_exact(alone[c.index]) for c in chunk]
