"""What a command imports (issue 21: start-up): each command loads only the libraries
it needs, checked in a fresh interpreter by the modules it leaves in ``sys.modules``
(a correctness check of where imports happen; how long they take is measured by
``beltsync bench --startup``, never here)."""

from __future__ import annotations

import ast
import subprocess
import sys

import pytest

#: The libraries whose import costs most of a start-up (python-control brings
#: scipy.signal and matplotlib.pyplot with it).
HEAVY = ("numpy", "yaml", "scipy", "control", "matplotlib", "numba")

SCRIPT = """
import sys
from beltsync.cli import main
try:
    main({argv!r})
except SystemExit:
    pass
print(sorted({{m.split('.')[0] for m in sys.modules}} & set({heavy!r})), file=sys.stderr)
"""


def loaded_by(*argv) -> set:
    """The libraries of HEAVY that ``beltsync ARGV`` has imported when it ends."""
    done = subprocess.run([sys.executable, "-c", SCRIPT.format(argv=list(argv),
                                                               heavy=HEAVY)],
                          capture_output=True, text=True, timeout=120)
    return set(ast.literal_eval(done.stderr.strip().splitlines()[-1]))


@pytest.mark.parametrize("argv, needed", [
    (("--help",), set()),                          # the parser of every command
    (("blocks",), {"numpy"}),                      # the registry: numpy only
    (("check", "engagement"), {"numpy", "yaml"}),  # a diagram loaded and checked
    (("simulate", "dc_motor", "--engine", "python", "--stop-time", "0.01"),
     {"numpy", "yaml"}),                           # a fixed-step run, uncompiled
])
def test_a_command_imports_only_what_it_needs(argv, needed):
    assert loaded_by(*argv) == needed


def test_the_overlay_runs_of_a_second_process_are_this_ones(monkeypatch):
    """The step analysis's nonlinear runs, forked beside the linear analysis, are the
    very numbers of the same runs made in this process (bit for bit: the same function
    on the same model), and close() leaves no process behind. (The fork is forced:
    whether a core is idle depends on the machine's load.)"""
    import numpy as np

    import beltsync
    from beltsync.analysis import overlay
    from beltsync.analysis.overlay import StepRuns, step_runs
    if sys.platform != "linux":
        pytest.skip("the second process is forked (Linux only)")
    monkeypatch.setattr(overlay, "_spare_core", lambda: True)
    model = beltsync.load("joint_speed_loop").resolved
    pending = StepRuns(model, "theta_dot", 0.01, 0.005)
    assert pending._process is not None
    here = step_runs(model, "theta_dot", 0.01, 0.005)
    there = pending.result()
    assert len(there) == len(here) == 2
    for (t1, v1, r1, m1), (t2, v2, r2, m2) in zip(there, here):
        assert np.array_equal(t1, t2) and np.array_equal(v1, v2) and (r1, m1) == (r2, m2)
    pending.close()
    assert pending._process is None


def test_bench_startup_refuses_no_repeats():
    from cli_run import run_cli
    status, out, err = run_cli("bench", "--startup", "--repeats", "0")
    assert (status, out) == (2, "")
    assert err == "beltsync: --repeats 0: must be at least 1\n"
