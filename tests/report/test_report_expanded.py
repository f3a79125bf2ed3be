"""The report's block-diagram section places, after a diagram with composites, the
diagram expanded, banded only where that prints it larger on the report's landscape
page; the PDF is read back with pypdf (an independent reader)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pypdf

from beltsync.diagram.draw import layout_data
from beltsync.diagram.drawing.fitting import print_scale
from beltsync.diagram.resolve import load_model
from beltsync.report import sections
from beltsync.report.document import Document

ROOT = Path(__file__).resolve().parents[2]


def test_expanded_engagement_is_placed_in_the_form_that_prints_larger(tmp_path):
    path = ROOT / "diagrams" / "engagement.yaml"
    model = load_model(path)
    study = SimpleNamespace(extensions={}, runs=[SimpleNamespace(diagram=path, model=model)],
                            includes=lambda section: section in ("diagram", "composites"))
    doc = Document("drawings")
    sections.diagrams(doc, SimpleNamespace(study=study, scratch=tmp_path))
    doc.write(tmp_path / "r.pdf")
    pages = pypdf.PdfReader(tmp_path / "r.pdf").pages
    text = [p.extract_text() for p in pages][1:]       # the first: the (empty) portrait
    # the heading shares its page with the diagram, the expanded diagram has its own
    assert len(text) == 2 and "Block diagram" in text[0] and "Figure 1." in text[0]
    assert "Figure 2." in text[1] and "with every composite block drawn inside" in text[1]
    # the form placed prints at least as large as the others on that page's figure area
    area = Document.figure_area("landscape", 0.85)
    scales = {b: print_scale(d["width"], d["height"], area)
              for b in (1, 2, 3) for d in [layout_data(model, True, bands=b)]}
    placed = 1 if "--bands 1" in text[1].replace("\n", " ") else 2
    assert scales[placed] == max(scales.values())
