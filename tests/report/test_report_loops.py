"""The report's 'bode' section: a step entry's loop broken at its ``break:`` point, with
margins and bandwidth that have closed forms, and its one-line study errors."""

import math
import textwrap

import pypdf
import pytest

from beltsync.report.sections import number

from test_report_study import LOOP, assert_failed_cleanly, folder, run  # noqa: F401

STUDY = """\
study: loop_study
title: A first-order loop in frequency
step:
  - name: integrator loop
    diagram: lag.yaml
    break: plant.y
include: [bode]
"""


def write_study(folder, text):
    path = folder / "study.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def pdf_text(path) -> str:
    pages = [page.extract_text() for page in pypdf.PdfReader(str(path)).pages]
    return " ".join(" ".join(pages).split())


def test_the_bode_section_gives_the_loops_margins_and_bandwidth(folder):  # noqa: F811
    status, _, err = run("report", write_study(folder, STUDY), "-o",
                         folder / "out" / "report.pdf", "--quiet")
    assert status == 0, err
    text = pdf_text(folder / "out" / "report.pdf")
    assert "Loops in frequency: margins and bandwidth" in text
    assert "integrator loop: broken at plant.y" in text and "Bode plot of L" in text
    # L = k / s with k = 2 (LOOP): |L| = 1 at w = k, PM = 90 deg, no phase crossover;
    # T = k / (s + k) falls 3 dB (|T|^2 = 10^(-3/10)) at w = k sqrt(10^(3/10) - 1).
    # The report prints 5 significant digits; stability_margins' root finding and
    # control.bandwidth's root search are exact to far more
    k = 2.0
    crossover = f"{number(k, 5)} rad/s ({number(k / (2 * math.pi), 4)} Hz)"
    bandwidth = k * math.sqrt(10 ** 0.3 - 1)
    assert f"gain crossover (|L| = 1) {crossover}" in text
    assert "phase margin 90 deg" in text and "gain margin infinite" in text
    assert (f"-3 dB bandwidth of T = L / (1 + L) {number(bandwidth, 5)} rad/s "
            f"({number(bandwidth / (2 * math.pi), 4)} Hz)") in text
    assert "Section 5" not in text            # the paper's comparison: its study only


@pytest.mark.parametrize("text, line", [
    (STUDY.replace("    break: plant.y\n", ""), 6),          # bode needs a break
    (STUDY.replace("break: plant.y", "break: plant.q"), 6),  # no such output
    (STUDY.replace("break: plant.y", "break: plant"), 6),    # not block.port
])
def test_bad_break_points_give_one_line(folder, text, line):  # noqa: F811
    status, _, err = run("report", write_study(folder, text), "-o",
                         folder / "out" / "report.pdf", "--quiet")
    assert_failed_cleanly(folder, status, err, line)
