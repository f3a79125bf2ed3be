"""The PDF builder: headings, paragraphs, real tables, figures, page numbers.

Built on reportlab's platypus. Text is real text in an embedded TrueType font (DejaVu
Sans, shipped with matplotlib, so that Greek letters and degree signs are text too),
tables are drawn cell by cell (selectable, copyable), and figures are PNG images placed
at no more than 1/200 inch per pixel, so every figure prints at 200 dpi or finer.
Tables and figures are numbered in order and captioned; every page carries
"page N of M". Portrait A4 by default; a figure may ask for a landscape page.

:meth:`Document.write` builds the whole PDF into a temporary file beside the target and
moves it into place only when complete (:func:`beltsync.sim.results.write_atomic`).
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import escape

from reportlab.lib import colors
from reportlab.lib.enums import TA_CENTER, TA_LEFT, TA_RIGHT
from reportlab.lib.pagesizes import A4, landscape
from reportlab.lib.styles import ParagraphStyle
from reportlab.lib.units import mm
from reportlab.lib.utils import ImageReader
from reportlab.pdfbase import pdfmetrics
from reportlab.pdfbase.ttfonts import TTFont
from reportlab.pdfgen import canvas
from reportlab.platypus import (BaseDocTemplate, CondPageBreak, Frame, Image, KeepTogether,
                                ListFlowable, ListItem, NextPageTemplate, PageBreak,
                                PageTemplate, Paragraph, Spacer, Table, TableStyle)

from beltsync.sim.results import write_atomic

__all__ = ["Document", "FIGURE_DPI", "figure_size", "escape", "HIGHLIGHT"]

#: The coarsest resolution a figure is printed at (pixels per inch).
FIGURE_DPI = 200

#: Background of a highlighted table cell (a value outside tolerance).
HIGHLIGHT = colors.HexColor("#f6d5d3")
#: Background of cells outside tolerance whose cause is explained (not reproduced).
MARKED = colors.HexColor("#fbe3b0")

_PORTRAIT = A4
_LANDSCAPE = landscape(A4)
_MARGIN = 20 * mm
_MARGIN_LANDSCAPE = 14 * mm
_FOOTER = 10 * mm


def _fonts() -> dict:
    """Register DejaVu Sans (from matplotlib's data) and return the font names; the
    PDF base fonts if it cannot be found."""
    import matplotlib
    folder = Path(matplotlib.get_data_path()) / "fonts" / "ttf"
    files = {"regular": "DejaVuSans.ttf", "bold": "DejaVuSans-Bold.ttf",
             "italic": "DejaVuSans-Oblique.ttf", "mono": "DejaVuSansMono.ttf"}
    names = {"regular": "BeltsyncSans", "bold": "BeltsyncSans-Bold",
             "italic": "BeltsyncSans-Oblique", "mono": "BeltsyncMono"}
    if not all((folder / f).is_file() for f in files.values()):
        return {"regular": "Helvetica", "bold": "Helvetica-Bold",
                "italic": "Helvetica-Oblique", "mono": "Courier"}
    registered = pdfmetrics.getRegisteredFontNames()
    for key, name in names.items():
        if name not in registered:
            pdfmetrics.registerFont(TTFont(name, str(folder / files[key])))
    pdfmetrics.registerFontFamily(names["regular"], normal=names["regular"],
                                  bold=names["bold"], italic=names["italic"],
                                  boldItalic=names["bold"])
    return names


def _styles(fonts: dict) -> dict:
    body = ParagraphStyle("body", fontName=fonts["regular"], fontSize=9.5, leading=12.5,
                          spaceAfter=5, alignment=TA_LEFT)
    return {
        "title": ParagraphStyle("title", parent=body, fontName=fonts["bold"], fontSize=17,
                                leading=21, spaceAfter=6),
        "subtitle": ParagraphStyle("subtitle", parent=body, fontSize=10, leading=13,
                                   textColor=colors.HexColor("#444444"), spaceAfter=10),
        "h1": ParagraphStyle("h1", parent=body, fontName=fonts["bold"], fontSize=13,
                             leading=16, spaceBefore=10, spaceAfter=6, keepWithNext=1),
        "h2": ParagraphStyle("h2", parent=body, fontName=fonts["bold"], fontSize=10.5,
                             leading=13, spaceBefore=8, spaceAfter=4, keepWithNext=1),
        "body": body,
        "lead": ParagraphStyle("lead", parent=body, keepWithNext=1),
        "small": ParagraphStyle("small", parent=body, fontSize=8, leading=10, spaceAfter=3),
        "caption": ParagraphStyle("caption", parent=body, fontSize=8.5, leading=11,
                                  spaceBefore=3, spaceAfter=10,
                                  textColor=colors.HexColor("#222222")),
        "cell": ParagraphStyle("cell", parent=body, fontSize=7.5, leading=9, spaceAfter=0),
        "cell_right": ParagraphStyle("cell_right", parent=body, fontSize=7.5, leading=9,
                                     spaceAfter=0, alignment=TA_RIGHT),
        "cell_center": ParagraphStyle("cell_center", parent=body, fontSize=7.5, leading=9,
                                      spaceAfter=0, alignment=TA_CENTER),
        "mono": ParagraphStyle("mono", parent=body, fontName=fonts["mono"], fontSize=8,
                               leading=10),
    }


def figure_size(path: str | Path, max_width: float, max_height: float) -> tuple:
    """Width and height (pt) at which to place the image in `path`: as large as fits
    in `max_width` x `max_height` (pt) but never more than 72/FIGURE_DPI pt per pixel,
    so that it prints at FIGURE_DPI dpi or finer."""
    width_px, height_px = ImageReader(str(path)).getSize()
    scale = min(max_width / width_px, max_height / height_px, 72.0 / FIGURE_DPI)
    return width_px * scale, height_px * scale


class Document:
    """A report being assembled: add content in reading order, then :meth:`write`.

    Parameters
    ----------
    title : str
        Shown on the first page, in the footer and in the PDF's metadata.
    subject : str
        The PDF's subject metadata.
    prefix : str
        Put before the automatic numbers of tables and figures ("R" gives "Table R1"),
        so that they are told from labels given explicitly ("Table 3" of a paper).
    """

    def __init__(self, title: str, subject: str = "", prefix: str = ""):
        self.title = title
        self.subject = subject
        self.prefix = prefix
        self.fonts = _fonts()
        self.styles = _styles(self.fonts)
        self.story: list = []
        self.tables = 0
        self.figures = 0
        self.orientation = "portrait"

    # -- text ------------------------------------------------------------------------
    def heading(self, text: str, level: int = 1, page: str = "portrait") -> None:
        """A section (level 1) or subsection (level 2) heading; plain text.

        `page`: the orientation of the page it goes on (that of what follows it)."""
        self._ensure(page)
        style = self.styles["h1" if level == 1 else "h2"]
        if level == 1:
            self.story.append(CondPageBreak(60 * mm))
        self.story.append(Paragraph(escape(text), style))

    def paragraph(self, text: str, style: str = "body", markup: bool = False) -> None:
        """A paragraph of plain text (`markup`: reportlab's mini-HTML, trusted).
        Style ``"lead"`` keeps it on the page of what follows (a table's intro)."""
        self._ensure("portrait")
        self.story.append(Paragraph(text if markup else escape(text), self.styles[style]))

    def bullets(self, items: list, markup: bool = False) -> None:
        """A bulleted list of plain texts (or trusted markup)."""
        self._ensure("portrait")
        flow = [ListItem(Paragraph(i if markup else escape(i), self.styles["body"]),
                         leftIndent=12) for i in items]
        self.story.append(ListFlowable(flow, bulletType="bullet", start="\u2022",
                                       leftIndent=12, bulletFontName=self.fonts["regular"],
                                       bulletFontSize=8))

    def space(self, height_mm: float = 3) -> None:
        self.story.append(Spacer(1, height_mm * mm))

    # -- tables ----------------------------------------------------------------------
    def table(self, rows: list, caption: str, header_rows: int = 1,
              col_widths: list | None = None, align: list | None = None,
              highlight: list = (), bold: list = (), spans: list = (),
              font_size: float = 7.5, row_lines: list = (),
              label: str | None = None, marked: list = ()) -> str:
        """A numbered table with its caption above; returns its label.

        Parameters
        ----------
        rows : list of list
            Cells: plain strings (wrapped to the column width) or numbers already
            formatted as strings.
        caption : str
            What the table shows, with units (plain text).
        header_rows : int
            Rows repeated at the top of each page the table runs onto.
        col_widths : list of float, optional
            Fractions of the text width (summing to about 1).
        align : list of str, optional
            Per column ``"left"``, ``"right"`` or ``"center"`` (default: the first
            column left, the others right).
        highlight : list of (column, row)
            Cells shown on a red background (values outside tolerance).
        bold : list of (column, row)
            Cells in bold.
        spans : list of ((col0, row0), (col1, row1))
            Merged cells.
        font_size : float
            Size of the cells' text (pt).
        row_lines : list of int
            Rows above which a heavier rule is drawn (groups of rows).
        label : str, optional
            The table's label ("Table 3"); default the next automatic number.
        marked : list of (column, row)
            Cells shown on an amber background instead (outside tolerance, explained).
        """
        self._ensure("portrait")
        if label is None:
            self.tables += 1
            label = f"Table {self.prefix}{self.tables}"
        n_cols = max(len(r) for r in rows)
        align = align or (["left"] + ["right"] * (n_cols - 1))
        width = self._text_width()
        widths = [f * width for f in col_widths] if col_widths else None
        highlight, bold = set(highlight), set(bold)
        cells = []
        for r, row in enumerate(rows):
            line = []
            for c in range(n_cols):
                value = row[c] if c < len(row) else ""
                style = ParagraphStyle(
                    f"cell{c}", parent=self.styles["cell"], fontSize=font_size,
                    leading=font_size * 1.22,
                    fontName=self.fonts["bold"] if (r < header_rows or (c, r) in bold)
                    else self.fonts["regular"],
                    alignment={"left": TA_LEFT, "right": TA_RIGHT,
                               "center": TA_CENTER}[align[c] if r >= header_rows
                                                    else ("left" if align[c] == "left"
                                                          else "center")])
                line.append(Paragraph(escape(str(value)), style) if value != "" else "")
            cells.append(line)
        table = Table(cells, colWidths=widths, repeatRows=header_rows, hAlign="LEFT")
        commands = [
            ("GRID", (0, 0), (-1, -1), 0.25, colors.HexColor("#b8b8b8")),
            ("BACKGROUND", (0, 0), (-1, header_rows - 1), colors.HexColor("#e8ecf3")),
            ("VALIGN", (0, 0), (-1, -1), "MIDDLE"),
            ("TOPPADDING", (0, 0), (-1, -1), 1.5),
            ("BOTTOMPADDING", (0, 0), (-1, -1), 1.5),
            ("LEFTPADDING", (0, 0), (-1, -1), 2.5),
            ("RIGHTPADDING", (0, 0), (-1, -1), 2.5),
        ]
        for c, r in highlight:
            commands.append(("BACKGROUND", (c, r), (c, r), HIGHLIGHT))
        for c, r in marked:
            commands.append(("BACKGROUND", (c, r), (c, r), MARKED))
        for start, stop in spans:
            commands.append(("SPAN", start, stop))
        for r in row_lines:
            commands.append(("LINEABOVE", (0, r), (-1, r), 0.9, colors.HexColor("#555555")))
        table.setStyle(TableStyle(commands))
        head = Paragraph(f"<b>{escape(label)}.</b> {escape(caption)}",
                         self.styles["caption"])
        self.story.append(KeepTogether([head, table]) if len(rows) < 25 else head)
        if len(rows) >= 25:
            self.story.append(table)
        self.story.append(Spacer(1, 4 * mm))
        return label

    # -- figures ---------------------------------------------------------------------
    def figure(self, path: str | Path, caption: str, page: str = "portrait",
               max_height_fraction: float = 0.62, label: str | None = None) -> str:
        """A numbered figure (PNG) with its caption below; returns its label
        (`label`, or the next automatic number).

        `page` ``"landscape"`` puts it on a landscape page; landscape figures in a row
        share landscape pages, and any text after them starts a portrait page.
        """
        self._ensure(page)
        if label is None:
            self.figures += 1
            label = f"Figure {self.prefix}{self.figures}"
        width, height = self._text_width(), self._text_height()
        w, h = figure_size(path, width, height * max_height_fraction)
        image = Image(str(path), width=w, height=h)
        image.hAlign = "CENTER"
        text = Paragraph(f"<b>{escape(label)}.</b> {escape(caption)}",
                         self.styles["caption"])
        self.story.append(KeepTogether([image, text]))
        return label

    @staticmethod
    def figure_area(page: str = "portrait", max_height_fraction: float = 0.62) -> tuple:
        """The largest (width, height) in pt that :meth:`figure` gives a figure on a
        `page` (``"portrait"`` or ``"landscape"``) page, before the 200 dpi limit."""
        if page == "landscape":
            return (_LANDSCAPE[0] - 2 * _MARGIN_LANDSCAPE,
                    (_LANDSCAPE[1] - 2 * _MARGIN_LANDSCAPE - _FOOTER) * max_height_fraction)
        return (_PORTRAIT[0] - 2 * _MARGIN,
                (_PORTRAIT[1] - 2 * _MARGIN - _FOOTER) * max_height_fraction)

    def _ensure(self, page: str) -> None:
        """Continue on a page of orientation `page`, starting one if needed."""
        if page not in ("portrait", "landscape"):
            raise ValueError(f"page must be portrait or landscape, not {page!r}")
        if page != self.orientation:
            self.story.append(NextPageTemplate(page))
            self.story.append(PageBreak())
            self.orientation = page

    def _text_width(self) -> float:
        if self.orientation == "landscape":
            return _LANDSCAPE[0] - 2 * _MARGIN_LANDSCAPE
        return _PORTRAIT[0] - 2 * _MARGIN

    def _text_height(self) -> float:
        if self.orientation == "landscape":
            return _LANDSCAPE[1] - 2 * _MARGIN_LANDSCAPE - _FOOTER
        return _PORTRAIT[1] - 2 * _MARGIN - _FOOTER

    # -- output ----------------------------------------------------------------------
    def write(self, path: str | Path) -> int:
        """Build the PDF into `path` atomically; returns the number of pages."""
        pages = {}

        def build(handle):
            doc = BaseDocTemplate(handle, pagesize=_PORTRAIT, title=self.title,
                                  author="beltsync", subject=self.subject,
                                  creator="beltsync report")
            portrait = Frame(_MARGIN, _MARGIN + _FOOTER, _PORTRAIT[0] - 2 * _MARGIN,
                             _PORTRAIT[1] - 2 * _MARGIN - _FOOTER, id="portrait")
            wide = Frame(_MARGIN_LANDSCAPE, _MARGIN_LANDSCAPE + _FOOTER,
                         _LANDSCAPE[0] - 2 * _MARGIN_LANDSCAPE,
                         _LANDSCAPE[1] - 2 * _MARGIN_LANDSCAPE - _FOOTER, id="landscape")
            doc.addPageTemplates([
                PageTemplate("portrait", frames=[portrait], pagesize=_PORTRAIT),
                PageTemplate("landscape", frames=[wide], pagesize=_LANDSCAPE)])
            doc.build(list(self.story), canvasmaker=_numbered_canvas(self.title,
                                                                    self.fonts["regular"]))
            pages["n"] = doc.page

        write_atomic(path, build)
        return pages["n"]


def _numbered_canvas(footer: str, font: str):
    """A canvas class that writes ``footer`` and "page N of M" on every page."""

    class NumberedCanvas(canvas.Canvas):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self._pages = []

        def showPage(self):
            self._pages.append(dict(self.__dict__))
            self._startPage()

        def save(self):
            total = len(self._pages)
            for state in self._pages:
                self.__dict__.update(state)
                width, _ = self._pagesize
                margin = _MARGIN if width < _LANDSCAPE[0] else _MARGIN_LANDSCAPE
                self.setFont(font, 7.5)
                self.setFillColor(colors.HexColor("#555555"))
                self.drawString(margin, margin * 0.6, footer[:110])
                self.drawRightString(width - margin, margin * 0.6,
                                     f"page {self._pageNumber} of {total}")
                super().showPage()
            super().save()

    return NumberedCanvas
