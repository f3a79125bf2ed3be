"""`beltsync report`: the PDFs of the example study and of the paper's study.

The PDFs are read back with pypdf (an independent PDF reader), so these tests check
what a reader of the file gets: real text, the numbers of the simulations, page
numbers, and figures placed at 200 dpi or finer. The simulations the numbers are
compared with are run here, separately from the report (``simulate`` for the example
study, ``reproduce`` for the paper's), and formatted by the test itself.

Cost: the paper's report with 2 noise seeds is 15 engagements (~15 s on 2 cores with
the compiled path cached), the separate ``reproduce`` as many again; the example
study is two 3 s DC-motor runs.
"""

import math
import re
import warnings
from pathlib import Path

import numpy as np
import pypdf
import pytest
from pypdf.generic import ContentStream

from beltsync.analysis.summary import run_metrics
from beltsync.diagram.resolve import load_model
from beltsync_assembly_line.paper.reproduce import reproduce
from beltsync_assembly_line.paper.scenarios import load_scenarios
from beltsync.analysis.engagement import COLUMNS
from beltsync.report.build import make_report
from beltsync.report.document import FIGURE_DPI, figure_size
from beltsync.report.sections import number
from beltsync.report.study import load_study
from beltsync.sim.run import simulate

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "studies" / "dc_motor.yaml"
PAPER = ROOT / "studies" / "paper.yaml"
SEEDS = 2   # the fewest noise seeds that give a standard deviation


def pdf_pages(path: Path) -> list[str]:
    """The text of every page, as pypdf extracts it."""
    return [page.extract_text() for page in pypdf.PdfReader(str(path)).pages]


def flat(pages: list[str]) -> str:
    """All pages' text with runs of whitespace made single spaces."""
    return " ".join(" ".join(pages).split())


def image_resolutions(path: Path) -> list[float]:
    """Pixels per inch of every image as placed on its page: the image's width in
    pixels over the width (pt / 72) of the ``cm`` scaling drawn just before its
    ``Do`` (reportlab places each image with one such matrix, no rotation)."""
    reader = pypdf.PdfReader(str(path))
    out = []
    for page in reader.pages:
        xobjects = page["/Resources"].get("/XObject", {})
        scale = None
        for operands, operator in ContentStream(page.get_contents(), reader).operations:
            if operator == b"cm":
                scale = float(operands[0])
            elif operator == b"Do":
                image = xobjects[operands[0]].get_object()
                if image.get("/Subtype") == "/Image":
                    out.append(float(image["/Width"]) / (scale / 72.0))
    return out


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    out = tmp_path_factory.mktemp("example") / "example.pdf"
    path, pages = make_report(EXAMPLE, out, progress=False)
    return path, pages, pdf_pages(path)


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "paper.pdf"
    path, pages = make_report(PAPER, out, seeds=SEEDS, progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reference = reproduce(load_scenarios(), seeds=SEEDS, out=None, progress=False)
    return path, pages, pdf_pages(path), reference


# -- the example study ----------------------------------------------------------------
def test_example_names_title_and_runs(example):
    _, _, pages = example
    study = load_study(EXAMPLE)
    text = flat(pages)
    assert " ".join(study.title.split()) in text
    for run in study.runs:
        assert f"run '{run.name}'" in text


def test_example_numbers_equal_the_simulation(example):
    """Final, min and max of every logged signal of each run, as `simulate` gives them
    for the same diagram and overrides (formatted here with 6 significant digits, as
    the report documents), appear in the run's table row; and the step metrics of the
    speed output (overshoot and peak computed here from the samples)."""
    _, _, pages = example
    text = flat(pages)
    for run in load_study(EXAMPLE).runs:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = simulate(load_model(run.diagram, run.overrides), engine=run.engine)
        metrics = run_metrics(result)
        assert set(metrics) == {"speed", "voltage", "command"}
        for label, m in metrics.items():
            cells = " ".join(f"{m[k]:.6g}" for k in ("final", "min", "max"))
            assert re.search(rf"{label} \([^)]*\) {re.escape(run.name)} "
                             rf"{re.escape(cells)}", text), (label, run.name, cells)
        speed = np.asarray(result["speed"])
        final, peak = speed[-1], np.max(np.abs(speed))
        overshoot = 100 * (np.max(speed) - final) / final
        assert f"{overshoot:.6g} {peak:.6g}" in text, (run.name, overshoot, peak)


def test_example_pages_are_numbered(example):
    _, n, pages = example
    assert len(pages) == n
    for i, page in enumerate(pages, start=1):
        assert f"page {i} of {n}" in page


def test_example_figures_print_at_200_dpi_or_finer(example):
    path, _, _ = example
    resolutions = image_resolutions(path)
    # a block diagram and three signal figures
    assert len(resolutions) >= 4
    # 0.5 % below 200 allows for the rounding of the placed width to 1e-4 pt
    assert min(resolutions) >= FIGURE_DPI * 0.995, resolutions


def test_figure_size_never_exceeds_the_pixel_pitch(tmp_path):
    """A 1000 x 500 px image is placed at 1000 / 200 = 5 in = 360 pt when room allows,
    smaller when the width or height limit binds, never larger."""
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(10, 5), dpi=100)
    png = tmp_path / "f.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    assert figure_size(png, 1000, 1000) == pytest.approx((360.0, 180.0))
    assert figure_size(png, 180, 1000) == pytest.approx((180.0, 90.0))
    assert figure_size(png, 1000, 45) == pytest.approx((90.0, 45.0))


# -- the paper's study ----------------------------------------------------------------
def test_paper_table3_equals_reproduce(paper):
    """Every Table 3 row of the report (ours, paper, deviation; noise mean and std)
    equals `reproduce` for the same seeds, formatted with 3 decimals as `beltsync
    reproduce` prints them; and so does the agreement score."""
    _, _, pages, reference = paper
    text = flat(pages)

    def cells(values):
        return " ".join("-" if values[c] is None else f"{values[c]:.3f}" for c in COLUMNS)

    for row in reference["configurations"]:
        conf = row["conf"]
        assert f"{conf} ours {cells(row['ours'])} paper {cells(row['paper'])} " \
               f"ours - paper {cells(row['deviation'])}" in text, conf
        mean = {c: row["noise"][c]["mean"] for c in COLUMNS}
        std = {c: row["noise"][c]["std"] for c in COLUMNS}
        assert f"{conf} mean {cells(mean)} std {cells(std)}" in text, conf
    s = reference["score"]
    assert f"Agreement score: {s['within']} of {s['cells']} cells within tolerance" in text


def test_paper_explains_every_cell_outside_tolerance(paper):
    _, _, pages, reference = paper
    text = flat(pages)
    titles = {"theta1_min_deg": "θ1 min (deg)", "dtheta2_min_rad_s": "dθ2/dt min (rad/s)"}
    outside = [(row["conf"], c) for row in reference["configurations"] for c in COLUMNS
               if not row["within"][c]]
    for conf, column in outside:
        head = f"Configuration {conf}, "
        assert head in text, (conf, column)
        if column in titles:
            assert f"{head}{titles[column]}: ours" in text
    assert text.count(": ours ") >= len(outside)


def test_paper_table2_and_table1_come_from_the_files(paper):
    """Table 2's rows are the scenario file's values; Table 1's 'used' column holds
    the arm's parameters as the resolved diagram has them."""
    _, _, pages, _ = paper
    text = flat(pages)
    for c in load_scenarios().configurations:
        values = " ".join(f"{float(c.parameters[n]):.6g}" for n in c.parameters)
        assert f"{c.conf} {values} " in text, c.conf
    arm = load_model(ROOT / "diagrams" / "engagement.yaml").find(("manipulator", "arm"))
    assert f"link 1 mass m1 10 {arm.block.params.m1:.6g} kg manipulator.arm.m1" in text


def test_paper_sections_and_page_numbers(paper):
    _, n, pages, _ = paper
    text = flat(pages)
    for needle in ("Setup", "Figure 6.", "Table 1.", "Table 2.", "Figure 7.", "Figure 8.",
                   "Table 3.", "Noise spread over seeds", "Figure 9.", "Figure 15.",
                   "Modelling choices the paper leaves open", "catch_tolerance",
                   "controller.pi.derivative_time_constant",
                   # the studies behind Table 2: the ceiling, and the marks of the
                   # choices they made (issue 15)
                   "What choosing Table 2 can reach", "Chosen by the feedforward study",
                   "Chosen by the seed-mean study", "Examined for configuration 5"):
        assert needle in text, needle
    for i, page in enumerate(pages, start=1):
        assert f"page {i} of {n}" in page
    path = paper[0]
    assert min(image_resolutions(path)) >= FIGURE_DPI * 0.995  # as in the example test


def test_paper_shows_the_joint_speed_loop_in_frequency(paper):
    """Section 5's bandwidth claim in frequency: joint 1's loop broken at its measured
    speed is L = (2 zeta w s + w^2) / s^2 at rest (Eqs. 9, 18-20; docs/paper.md), so
    |L| = 1 at w_c = w sqrt(2 zeta^2 + sqrt(4 zeta^4 + 1)), PM = atan(2 zeta w_c / w),
    and T = L / (1 + L) falls 3 dB (|T|^2 = g = 10^(-3/10)) at w sqrt(x),
    g x^2 + (4 zeta^2 g - 2 g - 4 zeta^2) x + g - 1 = 0 (tests/api/test_api_bode.py)."""
    text = flat(paper[2])
    w, zeta = 2 * math.pi * 10, 0.707
    w_c = w * math.sqrt(2 * zeta ** 2 + math.sqrt(4 * zeta ** 4 + 1))
    g = 10 ** (-0.3)
    b = 4 * zeta ** 2 * g - 2 * g - 4 * zeta ** 2
    w_bw = w * math.sqrt((-b + math.sqrt(b * b - 4 * g * (g - 1))) / (2 * g))
    start = text.index("Loops in frequency: margins and bandwidth")
    section = text[start:text.index("Table 3.", start)]
    assert "broken at arm.theta_dot[0]" in section
    assert "Section 5 gives each joint-speed loop the bandwidth omega_c = 62.832 rad/s" \
        in section
    # the report prints 5 significant digits (4 for the phase margin in the text);
    # the arm's friction and numerical linearization move the numbers by ~1e-6
    # relative (tests/analysis/test_frequency.py), below the last printed digit
    assert f"gain crosses 0 dB at {number(w_c, 5)} rad/s" in section
    assert f"phase margin of {number(math.degrees(math.atan(2 * zeta * w_c / w)), 4)} deg" \
        in section
    assert f"falls 3 dB below its DC gain at {number(w_bw, 5)} rad/s" in section
    assert f"{number(w_bw / w, 3)} times omega_c" in section
    assert "Bode plot of L at arm.theta_dot[0]" in section


def test_paper_marks_the_fold_cells_and_explains_them(paper):
    """The four joint-2 speed minima are marked explained-not-reproduced, and the
    section's numbers are those of `fold_study` run here (issue 28)."""
    from beltsync_assembly_line.paper.fold import fold_study
    text = flat(paper[2])
    assert "amber cells are outside tolerance and explained, not reproduced" in text
    start = text.index("The joint-2 speed minima: explained, not reproduced")
    section = text[start:text.index("Noise spread over seeds", start)]
    rows = fold_study(load_scenarios(), seeds=0, progress=False)["configurations"]
    assert [r["conf"] for r in rows] == [1, 2, 3, 4]
    inward = [-r["r_dot"] for r in rows]
    needed = [-sum(r["implied_r_dot"]) / 2 for r in rows]
    # the section prints 1 decimal: the same runs give the same digits
    assert f"inward at {min(inward):.1f}-{max(inward):.1f} m/s" in section
    assert f"minima need {min(needed):.1f}-{max(needed):.1f} m/s" in section
    assert "Figure R" in section and "times faster" in section
