"""Running sweeps: rows against independent single runs, failures as rows, the same
table on both schedulers, and a bounded, ordered stream."""

import textwrap
from pathlib import Path

import pytest

pa = pytest.importorskip("pyarrow")
pytest.importorskip("tqdm")

import pyarrow.csv as pcsv  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

from beltsync_assembly_line.bench.fused_engagement import run_fused  # noqa: E402
from beltsync_assembly_line.bench.fused_model import parameters_from_model  # noqa: E402
from beltsync.diagram.resolve import load_model  # noqa: E402
from beltsync.sweep import load_sweep, run_sweep  # noqa: E402
from beltsync.sweep.schedulers import drive  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
ENGAGEMENT = ROOT / "diagrams" / "engagement.yaml"

# 8 runs: two start points (the second out of the arm's reach, so its runs fail), two
# belt speeds, two seeds; 0.3 s is past configuration 1's catch (0.24 s); chunks of 3 so
# that chunks can finish out of order.
STUDY = """\
study: small
sweep:
  diagram: {diagram}
  grid:
    x_P0: [-0.5, -3.0]
    v_belt: [0.5, 2.5]
  seeds: [1, 2]
  stop_time: 0.3
  chunk: 3
  metrics: [table3]
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = tmp_path_factory.mktemp("study") / "small.yaml"
    path.write_text(textwrap.dedent(STUDY).format(diagram=ENGAGEMENT.as_posix()))
    return load_sweep(path)


@pytest.fixture(scope="module")
def local(study, tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    summary = run_sweep(study, out, scheduler="local", jobs=2, progress=False)
    return summary, out


def _rows(folder):
    return pq.read_table(folder / "runs.parquet").to_pylist()


def test_one_row_per_run_in_order_and_csv_equals_parquet(local):
    summary, out = local
    rows = _rows(out)
    assert [r["index"] for r in rows] == list(range(8)) and summary["runs"] == 8
    csv = pcsv.read_csv(out / "runs.csv").to_pylist()
    assert len(csv) == 8
    for a, b in zip(rows, csv):
        for key in a:
            assert a[key] == b[key], (key, a[key], b[key])
    assert summary["stop_reasons"] == {r: sum(row["stop_reason"] == r for row in rows)
                                       for r in {row["stop_reason"] for row in rows}}
    assert not list(out.glob("*.partial"))


def test_the_failed_runs_are_rows_with_their_reason(local):
    rows = _rows(local[1])
    failed = [r for r in rows if r["x_P0"] == -3.0]
    assert len(failed) == 4 and local[0]["failures"] == 4
    for row in failed:
        assert row["stop_reason"] == "error" and row["stop_time"] is None
        assert "theta2_0" in row["message"] and "arccos" in row["message"]
        assert row["caught"] is None and row["seed"] in (1, 2)


def test_the_rows_are_the_runs_made_alone(local):
    """Each reachable run against the hand-fused kernel (independent code) with the
    row's own parameters: the sweep applied the grid and seeds to the right runs. The
    tolerances are those of tests/bench/test_fused_engagement.py (round-off only)."""
    for row in _rows(local[1]):
        if row["x_P0"] != -0.5:
            continue
        model = load_model(ENGAGEMENT, {"x_P0": row["x_P0"], "v_belt": row["v_belt"],
                                        "seed": float(row["seed"])})
        fused = run_fused(parameters_from_model(model, stop_time=0.3))
        assert row["stop_reason"] == fused["stop_reason"]
        # the generic compiled path against the hand-fused kernel, with the bounds of
        # tests/bench/test_fused_engagement.py (CATCH_RTOL, EXTREME_RTOL: round-off of
        # the same arithmetic in another order)
        assert row["stop_time"] == pytest.approx(fused["stop_time"], rel=1e-9)
        for name in ("theta1_max_deg", "dtheta2_max_rad_s", "vP_max_m_s"):
            assert row[name] == pytest.approx(fused[name], rel=1e-11), name


def test_dask_gives_the_same_table(study, local, tmp_path):
    pytest.importorskip("distributed")
    summary = run_sweep(study, tmp_path, scheduler="dask", jobs=2, progress=False)
    assert summary["workers"] == 2 and summary["scheduler"] == "dask"
    assert pq.read_table(tmp_path / "runs.parquet").equals(
        pq.read_table(local[1] / "runs.parquet"))
    assert (tmp_path / "runs.csv").read_bytes() == (local[1] / "runs.csv").read_bytes()


class _Reversed:
    """A scheduler that always finishes the chunk submitted last (the reverse of the
    sweep's order), and counts the chunks submitted."""

    name, workers = "fake", 2

    def __init__(self):
        self.submitted = 0

    def submit(self, spec, batch):
        import concurrent.futures
        future = concurrent.futures.Future()
        future.set_result([{"index": c.index, "stop_reason": "fake"} for c in batch])
        future.order = batch[0].index
        self.submitted += 1
        return future

    def wait(self, futures):
        return {max(futures, key=lambda f: f.order)}


def test_chunks_are_written_as_they_finish_and_memory_is_a_window(study):
    """Each chunk is handed on as it finishes (a crash loses only the running ones;
    the part files put the table in order), every run once, and no more than two
    chunks per worker are in flight."""
    import dataclasses
    spec = dataclasses.replace(study, chunk=1)          # 8 chunks of one run
    scheduler = _Reversed()
    written, held = [], []

    def write(rows):
        written.append([r["index"] for r in rows])
        held.append(scheduler.submitted - (len(written) - 1))   # held before this write

    drive(spec, scheduler, write)
    # by hand: 0..3 submitted, the last (3) finishes and 4 takes its place, which
    # finishes next, ... up to 7; then 2, 1, 0
    assert [i for chunk in written for i in chunk] == [3, 4, 5, 6, 7, 2, 1, 0]
    assert max(held) == 2 * scheduler.workers          # the window, never more


def test_a_chunk_whose_worker_dies_is_rows_with_an_error(study):
    class Dying(_Reversed):
        def submit(self, spec, batch):
            import concurrent.futures
            future = concurrent.futures.Future()
            future.set_exception(RuntimeError("worker killed"))
            future.order = batch[0].index
            return future

        def wait(self, futures):
            return set(futures)

    rows = []
    drive(study, Dying(), rows.extend)
    assert sorted(r["index"] for r in rows) == list(range(study.size))
    assert all(r["stop_reason"] == "error" and "worker killed" in r["message"]
               for r in rows)


def test_a_chunk_whose_worker_was_lost_is_run_again(study):
    """A lost worker (the local pool broken, a retry given) costs only its chunk's
    time: the chunk is run again and its rows are the runs', not errors; a chunk that
    keeps losing its worker is error rows after ATTEMPTS tries."""
    import concurrent.futures

    from beltsync.sweep.schedulers import ATTEMPTS

    class Losing(_Reversed):
        def __init__(self, losses):
            super().__init__()
            self.losses, self.tries = losses, {}

        def submit(self, spec, batch):
            first = batch[0].index
            self.tries[first] = self.tries.get(first, 0) + 1
            if self.tries[first] <= self.losses.get(first, 0):
                future = concurrent.futures.Future()
                future.set_exception(RuntimeError("lost"))
                future.order = first
                return future
            return super().submit(spec, batch)

        def retry(self, spec, batch, error):
            return self.submit(spec, batch)

        def wait(self, futures):
            return set(futures)

    rows = []
    scheduler = Losing({0: 1, 3: ATTEMPTS})
    drive(study, scheduler, rows.extend)
    assert sorted(r["index"] for r in rows) == list(range(study.size))
    reasons = {r["index"]: r["stop_reason"] for r in rows}
    assert scheduler.tries[0] == 2 and reasons[0] == "fake"          # lost once: rerun
    assert scheduler.tries[3] == ATTEMPTS and reasons[3] == "error"  # lost every time
    assert all(reasons[i] == "fake" for i in range(study.size) if not 3 <= i < 6)
