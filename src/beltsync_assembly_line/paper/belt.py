"""The paper's engagement outputs: Figures 9-13 of one run, with the belt drawn.

The generic layers do not know the belt; this module finds the diagram's belt block (a
block of type ``belt``) to draw the belt's outline in the geometry figure.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["belt_geometry", "engagement_files"]


def belt_geometry(model) -> dict | None:
    """``L``, ``rho`` and ``d`` (m) of the first belt block of a resolved model, for
    drawing the belt; None if the model has no belt block."""
    for _, block in model.leaves():
        if block.type.type_name == "belt":
            p = block.params
            return {"L": p.L, "rho": p.rho, "d": p.d}
    return None


def engagement_files(result, model, folder: Path, prefix: str = "") -> list[Path]:
    """Write Figures 9-13 of an engagement run (`result` a Run of the
    resolved `model`) into `folder`; returns the files."""
    from beltsync.analysis.figures import engagement_figures
    return engagement_figures(result, Path(folder), prefix=prefix, belt=belt_geometry(model))
