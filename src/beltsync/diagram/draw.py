"""Drawing a model as a block diagram: a layered layout, PNG, SVG or PDF, and the layout
as data.

Signal flow runs left to right; feedback wires (red) leave their block to the right and
come back between the blocks, so loops stay tight. Collapsed, a composite is one box;
expanded (``expand=True``), it is a dashed frame around its own blocks with its ports
on the frame. The diagram's inputs and outputs are ports on the outer frame. How the
layout is made: :mod:`beltsync.diagram.drawing.layered`; what is drawn, in figure
coordinates: :func:`beltsync.diagram.drawing.scene.scene`. A drawing too wide for its
page is wrapped into bands stacked vertically (:mod:`beltsync.diagram.drawing.banding`;
when: :mod:`beltsync.diagram.drawing.fitting`).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from beltsync.diagram.drawing.fitting import choose_bands
from beltsync.diagram.drawing.scene import scene
from beltsync.diagram.tree import Subsystem

__all__ = ["draw_model", "layout_data", "FORMATS"]

#: File types `draw_model` writes.
FORMATS = (".png", ".svg", ".pdf")
#: Pixels per inch of PNG output: the engagement diagram at 16 cm wide stays sharp.
PNG_DPI = 200


def layout_data(model: Subsystem, expand: bool = False, page: str | None = None,
                max_aspect: float | None = None, bands: int | None = None) -> dict:
    """The drawing of `model` as data (figure coordinates, pt from the bottom left):
    boxes, ports, text boxes, wire polylines. See
    :func:`beltsync.diagram.drawing.scene.scene`; `page`, `max_aspect` and `bands`
    decide the banding (:func:`beltsync.diagram.drawing.fitting.choose_bands`)."""
    return scene(model, expand, choose_bands(model, expand, page, max_aspect, bands))


def draw_model(model: Subsystem, path: str | Path | None = None, expand: bool = False,
               dpi: int = PNG_DPI, page: str | None = None,
               max_aspect: float | None = None, bands: int | None = None):
    """Draw `model`; write it to `path` (.png, .svg or .pdf) if given. `page`,
    `max_aspect`, `bands`: as for :func:`layout_data`.

    The file is written to a temporary name and moved into place when complete. The
    figure's size is the layout's (1 pt of layout = 1 pt of figure).

    Returns
    -------
    matplotlib.figure.Figure
        Closed (and still usable for saving again) when `path` is given.
    """
    from beltsync.diagram.drawing.render import render   # matplotlib: only when drawing
    fig = render(layout_data(model, expand, page, max_aspect, bands))
    if path is not None:
        import matplotlib.pyplot as plt
        path = Path(path)
        if path.suffix.lower() not in FORMATS:
            raise ValueError(f"{path}: expected a .png, .pdf or .svg file")
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, tmp = tempfile.mkstemp(suffix=path.suffix, dir=path.parent)
        os.close(handle)
        try:
            fig.savefig(tmp, dpi=dpi, metadata=_metadata(path.suffix.lower()))
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(tmp, 0o666 & ~mask)      # as an ordinary new file (mkstemp: 0600)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
        plt.close(fig)
    return fig


def _metadata(suffix: str) -> dict | None:
    # no creation date: the same diagram gives the same SVG/PDF file
    if suffix == ".svg":
        return {"Date": None}
    if suffix == ".pdf":
        return {"CreationDate": None}
    return None
