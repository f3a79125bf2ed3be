"""Sweeps that survive crashes (issue 25, item 7): each finished chunk is a part file
on disk, whole or absent; a sweep killed (``kill -9``, Ctrl-C) at random points and
resumed gives the table of an uninterrupted sweep, every run once; a Dask worker
killed mid-sweep costs only its chunks."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pa = pytest.importorskip("pyarrow")
pytest.importorskip("tqdm")

import pyarrow.parquet as pq  # noqa: E402

from beltsync.sweep import load_sweep, run_sweep  # noqa: E402
from beltsync.sweep.cases import cases  # noqa: E402
from beltsync.sweep.runner import metric_columns, run_chunk  # noqa: E402
from beltsync.sweep.writer import schema  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
ENGAGEMENT = ROOT / "diagrams" / "engagement.yaml"

# 24 runs in 12 chunks of 2 (the engagement of tests/sweep/test_sweep_run.py: its
# compiled structure is in the cache already); 0.3 s is past the catch
STUDY = """\
study: crash
sweep:
  diagram: {diagram}
  grid:
    x_P0: [-0.5, -0.45, -0.55]
    v_belt: [0.5, 1.0, 1.5, 2.0]
  seeds: [1, 2]
  stop_time: 0.3
  chunk: 2
  metrics: [table3]
"""



@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = tmp_path_factory.mktemp("crash") / "crash.yaml"
    path.write_text(textwrap.dedent(STUDY).format(diagram=ENGAGEMENT.as_posix()))
    return path


@pytest.fixture(scope="module")
def uninterrupted(study):
    """The table of the sweep run in one go, in this process (run_chunk over every
    case, in the table's schema): what every resumed sweep must give."""
    spec = load_sweep(study)
    rows = run_chunk(spec, cases(spec))
    from beltsync.sweep.writer import _table
    return _table(rows, schema(spec, metric_columns(spec)))


def _parts(out: Path) -> int:
    return len(list((out / "parts").glob("part-*.parquet")))


def _start(study, out):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    command = [str(Path(sys.executable).with_name("beltsync")), "sweep", str(study),
               "--out", str(out), "--resume", "--jobs", "1", "--quiet"]
    return subprocess.Popen(command,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, start_new_session=True)


def _kill_after(process, out, parts, how) -> bool:
    """Send `how` to `process` once `parts` part files are on disk (plus a random few
    ms, so the kill lands anywhere in a chunk); False if it ended first."""
    deadline = time.monotonic() + 300
    while _parts(out) < parts:
        if process.poll() is not None or time.monotonic() > deadline:
            return False
        time.sleep(0.002)
    time.sleep(random.uniform(0.0, 0.03))
    if process.poll() is not None:
        return False
    if how == signal.SIGINT:
        os.killpg(process.pid, signal.SIGINT)    # as Ctrl-C: the whole process group
    else:
        os.killpg(process.pid, how)              # kill -9: the sweep and its workers
    return True


def test_a_sweep_killed_at_random_points_resumes_to_the_same_table(study, uninterrupted,
                                                                   tmp_path):
    seed = random.randrange(10 ** 6)
    random.seed(seed)                         # printed on failure: the points reproduce
    out = tmp_path / "out"
    points = sorted(random.sample(range(1, 11), 2))
    for parts in points:                      # kill -9 twice, at random chunk counts
        process = _start(study, out)
        killed = _kill_after(process, out, parts, signal.SIGKILL)
        process.wait(timeout=300)
        assert killed, f"seed {seed}: ended before {parts} parts"
        # no half-written part: every part file reads whole, no temporary is named so
        for path in (out / "parts").glob("part-*.parquet"):
            assert pq.read_table(path).num_rows == 2, (seed, path)
        assert not (out / "runs.parquet").exists()
    before = _parts(out)
    process = _start(study, out)               # Ctrl-C: exit 130, one line, rows kept
    interrupted = _kill_after(process, out, before + 1, signal.SIGINT)
    _, err = process.communicate(timeout=300)
    # a Ctrl-C that lands while the last chunks finish and the table is written may
    # find the sweep done (exit 0, the whole table there): nothing was lost either way
    finished = process.returncode == 0 and (out / "runs.parquet").exists()
    if interrupted and not finished:           # (else it had ended: nothing to see)
        assert process.returncode == 130, err
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert err.startswith("beltsync: interrupted: ") and "runs are kept in" in err
        assert "--resume" in err
        assert _parts(out) >= before + 1
    if not finished:
        process = _start(study, out)           # the rest
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
    table = pq.read_table(out / "runs.parquet")
    assert table.column("index").to_pylist() == list(range(24)), seed
    assert table.equals(uninterrupted), seed
    assert not (out / "parts").exists()


def test_parts_of_another_sweep_or_without_resume_are_refused(study, tmp_path):
    from beltsync.errors import BeltsyncError
    spec = load_sweep(study)
    out = tmp_path / "out"
    (out / "parts").mkdir(parents=True)
    (out / "parts" / "sweep.json").write_text('{"fingerprint": "other", "runs": 24, '
                                              '"chunk": 2}')
    with pytest.raises(BeltsyncError, match="unfinished sweep; continue it with --resume"):
        run_sweep(spec, out, jobs=1, progress=False)
    with pytest.raises(BeltsyncError, match="holds the parts of another sweep"):
        run_sweep(spec, out, jobs=1, progress=False, resume=True)


def test_a_dask_worker_killed_mid_sweep_costs_only_its_chunks(study, uninterrupted,
                                                              tmp_path):
    distributed = pytest.importorskip("distributed")
    import logging
    import threading
    spec = load_sweep(study)
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster:
        with distributed.Client(cluster) as client:
            pids = client.run(os.getpid)
        killed = []

        def kill_one():
            deadline = time.monotonic() + 300
            while _parts(out) < 1 and time.monotonic() < deadline:
                time.sleep(0.002)
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)
        killer = threading.Thread(target=kill_one)
        killer.start()
        summary = run_sweep(spec, out, scheduler="dask", address=cluster.scheduler_address,
                            progress=False)
        killer.join()
    assert killed
    table = pq.read_table(out / "runs.parquet")
    assert table.column("index").to_pylist() == list(range(24))
    assert "error" not in summary["stop_reasons"]
    assert table.equals(uninterrupted)


def test_the_command_refuses_too_many_runs_and_a_bad_max_runs(study, tmp_path):
    from cli_run import run_cli
    status, out, err = run_cli("sweep", study, "--out", tmp_path / "o", "--max-runs", 10)
    assert status == 2 and out == "" and err.count("\n") == 1
    assert "24 runs is over the limit of 10 runs of a sweep" in err
    status, out, err = run_cli("sweep", study, "--max-runs", 0)
    assert status == 2 and err == "beltsync: --max-runs 0: must be at least 1\n"
