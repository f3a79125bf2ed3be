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
