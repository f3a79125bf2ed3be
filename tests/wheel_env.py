"""A fresh virtual environment holding the wheel built from this checkout, as a user's
``pip install .`` makes it, for the tests that run the installed commands
(tests/test_wheel.py, tests/test_readme_commands.py).

Offline: the wheel is built without build isolation (setuptools from the test
environment, the ``test`` extra) and installed with ``--no-index --no-deps``; its
dependencies are the test environment's own packages, seen through a ``.pth`` file (a
plain path entry: the test environment's own ``.pth`` files, such as an editable
install of beltsync, are not run, so only the wheel's beltsync is importable).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: What a wheel is built from: the files a ``pip install .`` of a clean clone reads.
SHIPPED = ("pyproject.toml", "setup.py", "README.md", "src", "blocks", "diagrams",
           "studies")


def clean_env(**extra) -> dict:
    """This process's environment without what would let the checkout's beltsync or
    its composite blocks leak in, headless, plus `extra`."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "BELTSYNC_LIBRARY")}
    env.update(MPLBACKEND="Agg", PYTHONNOUSERSITE="1", **extra)
    return env


def install_wheel(base: Path) -> tuple[Path, Path]:
    """Build the wheel of this checkout under folder `base`, install it into a new
    virtual environment there; returns (its bin folder, an empty working folder)."""
    source = base / "source"
    source.mkdir()
    for name in SHIPPED:
        item = ROOT / name
        if item.is_dir():
            shutil.copytree(item, source / name, ignore=shutil.ignore_patterns(
                "__pycache__", "*.egg-info", "*.pyc", "*.nbi", "*.nbc"))
        else:
            shutil.copy2(item, source / name)
    dist = base / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-build-isolation",
                    "--no-deps", "--no-index", "--wheel-dir", str(dist), str(source)],
                   check=True, env=clean_env(), capture_output=True, text=True)
    (wheel,) = dist.glob("beltsync-*.whl")
    target = base / "venv"
    venv.EnvBuilder(with_pip=False).create(target)
    python = target / ("Scripts" if os.name == "nt" else "bin") / "python"
    site = Path(subprocess.run([str(python), "-c",
                                "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               check=True, capture_output=True, text=True).stdout.strip())
    ours = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
    (site / "test-environment.pth").write_text("".join(f"{p}\n" for p in sorted(ours)))
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                    "--quiet", "--no-index", "--no-deps", str(wheel)],
                   check=True, env=clean_env(), capture_output=True, text=True)
    work = base / "elsewhere"
    work.mkdir()
    return python.parent, work
