"""What ``beltsync bode`` gives of a frequency analysis: its JSON summary and its files
(``NAME_bode.png`` of the inputs-to-outputs response, ``NAME_loop.png`` of the loop,
``NAME_bode.json`` and ``NAME_bode.npz``, the arrays)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from beltsync.errors import BeltsyncError
from beltsync.sim.results import write_atomic

__all__ = ["summary_of", "write_files", "out_folder"]


def out_folder(text, what: str = "--out") -> Path:
    """Folder `text`, made if missing; BeltsyncError if it is a file."""
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise BeltsyncError(f"{what} {text}: is a file, not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


def summary_of(name: str, response: dict | None, loop: dict | None) -> dict:
    """What ``--json`` prints (less ``files``): the reports without their arrays."""
    # deferred: it imports matplotlib, python-control, scipy (heavy)
    from beltsync.analysis import frequency
    summary = {"diagram": name}
    if response is not None:
        summary["response"] = frequency.json_summary(response)
    if loop is not None:
        summary["loop"] = frequency.json_summary(loop)
    return summary


def write_files(name: str, response: dict | None, loop: dict | None, out: Path) -> list:
    """Write the figures, ``NAME_bode.json`` and ``NAME_bode.npz`` into folder `out`
    (which exists); returns their paths."""
    # deferred: it imports matplotlib, python-control, scipy (heavy)
    from beltsync.analysis import frequency
    summary = summary_of(name, response, loop)
    files, arrays = [], {}
    if response is not None:
        files.append(frequency.bode_figure(response, out / f"{name}_bode.png"))
        arrays.update({f"response_{k}": v for k, v in response["series"].items()})
    if loop is not None:
        files.append(frequency.bode_figure(loop, out / f"{name}_loop.png"))
        arrays.update({f"loop_{k}": v for k, v in loop["series"].items()})
    files.append(write_atomic(out / f"{name}_bode.json",
                              lambda handle: json.dump(summary, handle, indent=2),
                              text=True))
    files.append(write_atomic(out / f"{name}_bode.npz",
                              lambda handle: np.savez(handle, **arrays)))
    return files
