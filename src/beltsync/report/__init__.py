"""PDF reports of studies: ``beltsync report [STUDY.yaml] [-o FILE.pdf]``.

``study.py`` reads a study file (which diagrams to run, with which overrides, and which
sections to include); ``compute.py`` runs it; ``document.py`` is the PDF builder
(reportlab platypus: paragraphs, real tables, figures, page numbers); ``plots.py``
draws block diagrams at page scale and logged signals of several runs;
``sections.py`` writes the sections any study can include and ``paper_report.py``
those of the paper's study (Tables 1-3, Figures 7-15, the modelling choices).
``build.py`` ties them together and writes the PDF atomically. See docs/reports.md.
"""
