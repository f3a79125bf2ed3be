"""Exit statuses of whole commands, and the top-level guard of :func:`beltsync.cli.main`.

A run that ends at its stop time or condition exits 0; one that ends in trouble
(``flag``, ``nonfinite``, ``failed``) exits 3 after one stderr line naming the block or
signal and the time, its ``--out`` files written, unless ``--json`` (exit 0, the JSON
says why); ``report`` exits 3 when a study's run ends in trouble (the PDF written);
``sweep`` exits 0 (a failed run is a row, counted). An unexpected exception is one line
``beltsync: internal error: ...; please report it`` and status 70, and Python warnings
never reach stderr. Every case runs in-process (the CLI's code path, without the
interpreter start).
"""

import json
import textwrap
import warnings

import numpy as np
import pytest

from beltsync.cli import EXIT_INTERNAL, EXIT_TROUBLE

from test_cli import run

CHAIN = """\
diagram: chain
parameters: {{k: 1.0}}
blocks:
  c: {{type: constant, value: {value}}}
  g: {{type: gain, K: k}}
wires: [c.y -> g.u]
solver: {{method: ode4, step: 0.01, stop_time: 0.05}}
log: [g.y]
{extra}"""

# the integrator of x' = x^2, x(0) = 1 leaves every float at t = 1 s (x = 1 / (1 - t))
BLOW_UP = """\
diagram: blow_up
blocks:
  i: {type: integrator, initial: 1}
  m: {type: math_function, function: square}
wires: [i.y -> m.u, m.y -> i.u]
solver: {method: LSODA, step: 0.01, stop_time: 5}
log: [i.y]
"""


def diagram(tmp_path, value="1.0", extra="", name="d.yaml"):
    path = tmp_path / name
    path.write_text(CHAIN.format(value=value, extra=extra))
    return path


def one_line(err: str) -> str:
    """The one line of a failure; a compile's progress line before it is allowed (README:
    progress lines only), and is there or not by whether an earlier test compiled the
    same structure into the cache."""
    err = "".join(line for line in err.splitlines(keepends=True)
                  if not line.startswith("beltsync: compiling"))
    assert err.endswith("\n") and err.count("\n") == 1, repr(err)
    return err


def test_a_run_to_its_stop_time_or_condition_exits_0(tmp_path):
    status, out, err = run("simulate", diagram(tmp_path), "--engine", "python")
    assert (status, err) == (0, "") and "reached the stop time" in out
    stop = "stop: {signal: g.y, above: 0.5}\n"
    status, out, err = run("simulate", diagram(tmp_path, extra=stop), "--engine", "python")
    assert (status, err) == (0, "") and "g.y > 0.5 at t = 0 s" in out


@pytest.mark.parametrize("engine", ["python", "reference", "compiled"])
def test_overflow_at_t0_exits_3_naming_block_and_time_and_still_writes(tmp_path, engine):
    """constant 1e300 into gain 1e300 (issue 11): inf at t = 0 on every engine, named
    by block; the data is written with --out."""
    out_dir = tmp_path / "out"
    status, out, err = run("simulate", diagram(tmp_path, "1e300"), "--set", "k=1e300",
                           "--engine", engine, "--out", out_dir)
    assert status == EXIT_TROUBLE
    line = one_line(err)
    assert line.startswith(f"beltsync: {tmp_path / 'd.yaml'}: the run ended with nonfinite")
    assert "block 'g'" in line and "t = 0 s" in line
    assert {p.name for p in out_dir.iterdir()} >= {"chain.csv", "chain.npz", "chain.json"}
    assert json.loads((out_dir / "chain.json").read_text())["stop_reason"] == "nonfinite"


def test_a_raised_flag_exits_3_naming_the_signal_and_time(tmp_path):
    path = diagram(tmp_path, extra="fail_on: [g.y]\n")
    status, out, err = run("simulate", path, "--engine", "python")
    assert status == EXIT_TROUBLE
    assert "ended with flag: g.y was raised at t = 0 s" in one_line(err)


def test_lsoda_on_a_diverging_loop_ends_in_one_line_and_status_3(tmp_path):
    """issue 11: LSODA on a diverging loop ran for more than 60 s; now the solver's
    guard ends it (the step-count guard: far fewer than MAX_SECONDS) as failed."""
    path = tmp_path / "blow_up.yaml"
    path.write_text(BLOW_UP)
    status, out, err = run("simulate", path, "--engine", "python")
    assert status == EXIT_TROUBLE
    line = one_line(err)
    assert "ended with failed: LSODA gave up at t = " in line and "block 'i'" in line
    # the blow-up is at t = 1 s: the solver gives up just before it
    t = float(line.split("at t = ")[1].split()[0])
    assert 0.9 < t <= 1.0


def test_with_json_a_troubled_run_exits_0_and_the_json_says_why(tmp_path):
    status, out, err = run("simulate", diagram(tmp_path, "1e300"), "--set", "k=1e300",
                           "--engine", "python", "--json")
    assert (status, err) == (0, "")
    data = json.loads(out)
    assert data["stop_reason"] == "nonfinite" and "block 'g'" in data["message"]


STUDY = """\
study: tiny
title: two runs, one of them overflowing
runs:
  - name: fine
    diagram: d.yaml
  - name: overflow
    diagram: d.yaml
    set: {k: 1e300}
include: [metrics]
"""


def test_a_report_with_a_troubled_run_writes_the_pdf_and_exits_3(tmp_path):
    diagram(tmp_path, "1e300")
    (tmp_path / "tiny.yaml").write_text(STUDY)
    pdf = tmp_path / "tiny.pdf"
    status, out, err = run("report", tmp_path / "tiny.yaml", "-o", pdf, "--quiet")
    assert status == EXIT_TROUBLE and pdf.read_bytes().startswith(b"%PDF")
    assert "run 'overflow' ended with nonfinite" in one_line(err) and "block 'g'" in err
    assert out.startswith(f"wrote {pdf}")


def test_a_sweep_with_a_failed_run_exits_0_and_counts_it(tmp_path):
    pytest.importorskip("pyarrow")
    pytest.importorskip("tqdm")
    diagram(tmp_path, "1e300")
    (tmp_path / "s.yaml").write_text(textwrap.dedent("""\
        study: s
        sweep:
          diagram: d.yaml
          grid:
            k: [1.0, 1.0e+300]
        """))
    status, out, err = run("sweep", tmp_path / "s.yaml", "--out", tmp_path / "out",
                           "--jobs", "1", "--json")
    assert (status, err) == (0, "")
    summary = json.loads(out)
    assert summary["failures"] == 1
    assert summary["stop_reasons"] == {"nonfinite": 1, "stop_time": 1}


# -- the top-level guard -------------------------------------------------------------------
def test_an_unexpected_exception_is_one_line_and_status_70(tmp_path, monkeypatch):
    """A bug anywhere below the command (here: the connection table raising a
    multi-line KeyError) is one line, never a traceback."""
    import beltsync.diagram.check as check

    def broken(model):
        raise KeyError("line one\nline two")
    monkeypatch.setattr(check, "connection_table", broken)
    status, out, err = run("check", diagram(tmp_path))
    assert status == EXIT_INTERNAL and out == ""
    line = one_line(err)
    assert line.startswith("beltsync: internal error: KeyError: ")
    assert line.endswith("; please report it\n") and "Traceback" not in line


def test_warnings_never_reach_stderr_and_an_error_quotes_the_first(tmp_path, monkeypatch):
    import beltsync.diagram.check as check
    real = check.connection_table

    def noisy(model):
        with np.errstate(all="warn"):
            np.float64(1e300) * np.float64(1e300)            # numpy RuntimeWarning
        warnings.warn("a python-control style warning", UserWarning)
        return real(model)
    monkeypatch.setattr(check, "connection_table", noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("error")     # even where warnings are errors (as in tests)
        status, out, err = run("check", diagram(tmp_path))
    assert (status, err) == (0, "") and "g.u" in out

    def noisy_then_broken(model):
        noisy(model)
        raise ValueError("boom")
    monkeypatch.setattr(check, "connection_table", noisy_then_broken)
    status, out, err = run("check", diagram(tmp_path))
    line = one_line(err)
    assert status == EXIT_INTERNAL and "ValueError: boom" in line
    assert "after the warning RuntimeWarning: overflow encountered" in line


def test_a_warning_per_step_costs_no_memory(tmp_path, monkeypatch):
    """The guard counts warnings and keeps the first only: a million of them leave
    nothing behind (a list of records would hold them all)."""
    import beltsync.cli as cli
    seen = []
    original = cli._Warnings.show

    def spy(self, *a, **k):
        original(self, *a, **k)
        seen.append(self)
    monkeypatch.setattr(cli._Warnings, "show", spy)
    import beltsync.diagram.check as check
    real = check.connection_table

    def many(model):
        for k in range(1000):
            warnings.warn(f"warning {k}", RuntimeWarning)
        return real(model)
    monkeypatch.setattr(check, "connection_table", many)
    status, _, err = run("check", diagram(tmp_path))
    assert (status, err) == (0, "")
    counter = seen[0]
    assert counter.count == 1000 and counter.first == "RuntimeWarning: warning 0"
    assert sorted(vars(counter)) == ["count", "first"]


def test_a_command_module_that_fails_to_import_is_one_line(monkeypatch):
    """The guard covers building the parser too (it imports the commands' modules)."""
    import beltsync.cli as cli

    def broken(subparsers):
        raise ImportError("no module named 'pyarrow'\n(more)")
    monkeypatch.setattr("beltsync.cli.sweep.add_command", broken)
    status, out, err = run("blocks")
    assert status == EXIT_INTERNAL and out == ""
    assert one_line(err).startswith("beltsync: internal error: ImportError: no module")
    assert "beltsync.cli.sweep" in cli.COMMAND_MODULES      # the module patched above
