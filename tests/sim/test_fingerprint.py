"""The compiled code's fingerprint (beltsync.sim.codegen.fingerprint) depends on what
the sources say, not on where they are: two copies of the package give the same
fingerprint (a wheel installed elsewhere reuses the cache), an edit of a primitive in
one copy changes it."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import beltsync
import beltsync_assembly_line

SCRIPT = """
from beltsync_assembly_line.blocks.arm import TwoLinkArm
from beltsync.sim.codegen import fingerprint
import beltsync, beltsync_assembly_line
assert beltsync.__file__.startswith({root!r}), beltsync.__file__
assert beltsync_assembly_line.__file__.startswith({root!r}), beltsync_assembly_line.__file__
print(fingerprint({{TwoLinkArm}}))
"""


def fingerprint_in(root: Path) -> str:
    done = subprocess.run([sys.executable, "-c", SCRIPT.format(root=str(root))],
                          capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(root), "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_the_fingerprint_follows_the_contents_not_the_place(tmp_path):
    copies = []
    for name in ("one", "two"):
        root = tmp_path / name
        for package in (beltsync, beltsync_assembly_line):     # the toolbox and the paper's
            shutil.copytree(Path(package.__file__).parent, root / package.__name__,
                            ignore=shutil.ignore_patterns("__pycache__"))
        copies.append(root)
    first, second = (fingerprint_in(root) for root in copies)
    assert len(first) == 40 and first == second
    arm = copies[1] / "beltsync_assembly_line" / "blocks" / "arm.py"
    arm.write_text(arm.read_text() + "\n# an edit\n")
    assert fingerprint_in(copies[1]) != first


def test_the_modules_of_a_kernel_are_followed_through_its_helpers():
    """A guidance law's output calls damped_inverse_solve_tuple (guidance.py), which calls
    the arm's tip_jacobian_tuple (arm_model.py): every module on that chain is compiled
    into the kernel (registered with numba) and enters the fingerprint, whichever block
    types a process compiled before (the law alone failed to compile in a fresh worker);
    another package's modules are taken where a block module names one of their
    functions (collections.namedtuple) and not followed further."""
    from beltsync.sim.codegen import kernel_modules
    from beltsync_assembly_line.blocks.guidance_laws import PnGuidance
    names = kernel_modules({PnGuidance})
    for module in ("beltsync_assembly_line.blocks.guidance_laws",
                   "beltsync_assembly_line.blocks.guidance",
                   "beltsync_assembly_line.blocks.arm_model",
                   "beltsync.primitives.base"):
        assert module in names, module
    assert {name.split(".")[0] for name in names} == {"beltsync", "beltsync_assembly_line",
                                                      "collections"}, names
