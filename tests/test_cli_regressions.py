"""Issue 11's classes that had no test through whole commands: a device as the file of
every subcommand, and huge texts in a study. (Overflow at t = 0 on the reference engine
and LSODA on a diverging loop are in tests/test_cli_status.py; two log labels ``a.b`` /
``a_b`` in tests/api/test_api_model.py; hostile figure text in tests/test_figtext.py.)
"""

import os
import resource
import time

import pytest

from test_cli import run


def peak_rss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024   # Linux: KiB


def one_line(err: str) -> str:
    assert err.endswith("\n") and err.count("\n") == 1, repr(err)
    return err


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
@pytest.mark.parametrize("argv", [
    ["check", "/dev/zero"], ["draw", "/dev/zero", "--layout-json"],
    ["simulate", "/dev/zero"], ["step", "/dev/zero"], ["bode", "/dev/zero"],
    ["report", "/dev/zero"], ["sweep", "/dev/zero"],
    ["reproduce", "--scenarios", "/dev/zero", "--seeds", "0"]])
def test_dev_zero_as_the_file_is_refused_at_once(argv):
    """issue 11: /dev/zero as the file grew to 5 GB; every command reading a YAML file
    reads at most MAX_FILE_BYTES + 1 bytes of it (1 MB: 100 MB of extra peak memory and
    10 s are far above that and far below a blow-up)."""
    before, started = peak_rss(), time.perf_counter()
    status, out, err = run(*argv)
    assert status == 2 and out == ""
    assert one_line(err).startswith("beltsync: /dev/zero: the file is larger than")
    assert time.perf_counter() - started < 10.0
    assert peak_rss() - before < 100 * 2 ** 20


DIAGRAM = """\
diagram: d
blocks:
  c: {type: constant, value: 1}
  g: {type: gain, K: 2}
wires: [c.y -> g.u]
solver: {method: ode4, step: 0.01, stop_time: 0.05}
log: [g.y]
"""
HUGE = " ".join(["word"] * 20000)


@pytest.mark.parametrize("where", ["name", "title"])
def test_a_20000_word_run_name_or_title_is_refused_in_one_line(tmp_path, where):
    """issue 11: a 20000-word run name made multi-GB images, then (figures shortened)
    a report table cell taller than a page (reportlab's LayoutError, an internal
    error); a 20000-word title a 79-page PDF. Both are now held to a limit at load."""
    (tmp_path / "d.yaml").write_text(DIAGRAM)
    name, title = (HUGE, "t") if where == "name" else ("a", HUGE)
    (tmp_path / "s.yaml").write_text(f'study: s\ntitle: "{title}"\nruns:\n'
                                     f'  - name: "{name}"\n    diagram: d.yaml\n'
                                     "include: [metrics]\n")
    status, out, err = run("report", tmp_path / "s.yaml", "-o", tmp_path / "s.pdf",
                           "--quiet")
    field = "runs[0].name" if where == "name" else "title"
    assert status == 2 and not (tmp_path / "s.pdf").exists()
    assert f": {field}: 99,999 characters, over the limit of" in one_line(err)


def test_names_and_titles_at_their_limits_make_a_report(tmp_path):
    """The longest allowed run name (200 characters, one unbroken word) and title
    (2,000) still give a PDF: the table cells fit on a page."""
    (tmp_path / "d.yaml").write_text(DIAGRAM)
    (tmp_path / "s.yaml").write_text(
        f'study: s\ntitle: "{"t" * 2000}"\nruns:\n  - name: "{"x" * 200}"\n'
        f'    diagram: d.yaml\n  - name: "{"y " * 99}y"\n    diagram: d.yaml\n'
        "include: [parameters, signals, metrics]\n")
    status, out, err = run("report", tmp_path / "s.yaml", "-o", tmp_path / "s.pdf",
                           "--quiet")
    assert (status, err) == (0, "")
    assert (tmp_path / "s.pdf").read_bytes().startswith(b"%PDF")


LAG_LOOP = """\
diagram: lag
inputs: {u: [e.u1]}
outputs: {y: plant.y}
blocks:
  e: {type: sum, signs: "+-"}
  plant: {type: transfer_function, num: [1000], den: [1, 1000]}
wires: [e.y -> plant.u, plant.y -> e.u2]
solver: {method: ode5, step: 0.001, stop_time: 0.05}
"""


@pytest.mark.parametrize("stop_time", ["1e-320", "1e-300"])
def test_a_stop_time_too_short_to_sample_is_refused(tmp_path, stop_time):
    """Found by `make fuzz` (step on a stateless loop, --stop-time 1e-320): the step
    metrics' sample spacing underflowed to zero (ZeroDivisionError, exit 70); above the
    subnormal range the responses overflowed. Stop times below MIN_STEP_STOP_TIME are
    refused in one line; the smallest allowed one samples and exits 0."""
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_LOOP)
    status, out, err = run("step", str(path), "--stop-time", stop_time)
    assert status == 2 and out == ""
    assert one_line(err).startswith(f"beltsync: {path}: the stop time {float(stop_time)!r} s "
                                    "is too short to sample")
    status, out, err = run("step", str(path), "--stop-time", "1e-284", "--json")
    assert status == 0, err


def test_a_huge_stop_time_is_sampled_or_refused_in_one_line(tmp_path):
    """Found by `make fuzz` (--stop-time 1e308): the ratio of the stop time to the
    metrics' sample spacing overflowed to inf (OverflowError, exit 70). The linear
    responses now take the sample cap; the nonlinear overlay's run is then refused by
    the step limit, in one line."""
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_LOOP)
    status, out, err = run("step", str(path), "--stop-time", "1e308")
    assert status == 2 and out == ""
    assert "steps" in one_line(err)
    status, out, err = run("step", str(path), "--stop-time", "1e308", "--no-overlay",
                           "--json")
    assert status == 0, err


RECIPROCAL_CHAIN = """\
diagram: loop
blocks:
  src: {type: clock}
  err: {type: sum, signs: ++}
  b0: {type: zero_order_hold, sample_time: 0.002}
  b1: {type: integrator, initial: 2}
  b2: {type: integrator, initial: 2}
  b3: {type: math_function, function: reciprocal}
wires: [src.y -> err.u1, err.y -> b0.u, b0.y -> b1.u, b1.y -> b2.u, b2.y -> b3.u,
        src.y -> err.u2]
solver: {method: RK45, step: 0.001, stop_time: 0.05}
outputs: {y: b3.y}
"""


def test_a_loop_analysis_python_control_cannot_evaluate_is_one_line(tmp_path):
    """Found by `make fuzz`: ``bode --break`` on a diagram whose reciprocal block is not
    finite where python-control's static iteration starts (an integrator's state at 0
    during the equilibrium search) ended in python-control's bare "algebraic loop
    detected" RuntimeError (exit 70); the loop analysis now says it in one line naming
    the file, as the linearization did."""
    path = tmp_path / "d.yaml"
    path.write_text(RECIPROCAL_CHAIN)
    status, out, err = run("bode", str(path), "--points", "20", "--break", "b0.y")
    assert status == 2 and out == ""
    assert one_line(err).startswith(f"beltsync: {path}: python-control cannot evaluate")
