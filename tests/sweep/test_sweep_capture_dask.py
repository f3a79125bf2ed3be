"""A capture map (a choice of diagrams, engagement metrics from the runs' logs, runs
that fail at load) gives the same table on a Dask LocalCluster of 2 workers as in the
local processes, chunked so that chunks straddle two laws."""

import dataclasses
from pathlib import Path

import pytest

pytest.importorskip("pyarrow")
pytest.importorskip("tqdm")
pytest.importorskip("distributed")

import pyarrow.parquet as pq  # noqa: E402

from beltsync.sweep import load_sweep, run_sweep  # noqa: E402

TINY_MAP = Path(__file__).resolve().parents[1] / "guidance" / "tiny_map.yaml"


def test_a_capture_map_is_the_same_table_on_both_schedulers(tmp_path):
    # chunks of 3 over 2 x 16 runs: chunk 5 holds the last LHG run and two soft ones
    spec = dataclasses.replace(load_sweep(TINY_MAP), chunk=3)
    local = run_sweep(spec, tmp_path / "local", scheduler="local", jobs=2, progress=False)
    dask = run_sweep(spec, tmp_path / "dask", scheduler="dask", jobs=2, progress=False)
    assert local["fingerprint"] == dask["fingerprint"] and dask["workers"] == 2
    table = pq.read_table(tmp_path / "local" / "runs.parquet")
    assert table.equals(pq.read_table(tmp_path / "dask" / "runs.parquet"))
    assert (tmp_path / "local" / "runs.csv").read_bytes() == \
        (tmp_path / "dask" / "runs.csv").read_bytes()
    rows = table.to_pylist()
    assert [r["diagram"] for r in rows] == ["lhg"] * 16 + ["soft"] * 16
    # the four corners of each law fail at load; every other run catches at 1 m/s
    assert sum(r["stop_reason"] == "error" for r in rows) == 8
    assert {r["outcome"] for r in rows if r["stop_reason"] != "error"} == {"catch"}
