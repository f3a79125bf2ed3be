"""User text in figures is drawn literally and shortened (issue 11, "Text is text"):
``$...$`` and ``\\undefinedmacro`` neither raise nor turn into math, and a 20000-word
name gives a figure of ordinary size."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from beltsync.analysis.figures import engagement_figures, signal_figures  # noqa: E402
from beltsync.analysis.step_figures import step_figures  # noqa: E402
from beltsync.figtext import TEXT_LIMIT, literal, shorten  # noqa: E402
from beltsync.report.plots import signal_figure  # noqa: E402

HOSTILE = [r"$\undefinedmacro$", r"\undefinedmacro", "$x^2$ and $", "a$b$c", r"\$5",
           "tab\there\nnewline"]
HUGE = " ".join(["word"] * 20000)


def test_shorten_keeps_one_line_and_the_limit():
    assert shorten("a  b\n\tc") == "a b c"
    out = shorten(HUGE)
    assert len(out) == TEXT_LIMIT and out.endswith("\u2026")
    assert shorten("x" * 10, 10) == "x" * 10          # at the limit: kept whole
    assert shorten(None) == ""


@pytest.mark.parametrize("text", HOSTILE)
def test_literal_text_is_drawn_as_written(text):
    """matplotlib shows exactly the (one-line) text: its rendered string, with math
    parsing on as for any title, equals the input."""
    fig, ax = plt.subplots()
    artist = ax.set_title(literal(text))
    fig.canvas.draw()                                 # would raise on bad mathtext
    shown, is_math = artist._preprocess_math(artist.get_text())
    assert not is_math
    assert shown == shorten(text)
    plt.close(fig)


class _Result:
    """What the figure functions read of a Run."""

    def __init__(self, signals):
        self.time = np.linspace(0.0, 1.0, 11)
        self.signals = signals

    def __getitem__(self, label):
        return self.signals[label]


def _size_px(path):
    from PIL import Image
    with Image.open(path) as im:
        return im.size


@pytest.mark.parametrize("text", [*HOSTILE[:3], HUGE])
def test_signal_figures_with_hostile_labels(tmp_path, text):
    """Log label, run name and unit as a user may write them: the figures are written
    and stay page-sized (at most 2000 x 1000 px at 200 dpi for a 6 x 3.4 inch figure
    with its labels)."""
    # (a log label becomes a file name too: a huge one is refused at load, issue 11)
    label = text if len(text) < 100 else "y"
    result = _Result({label: np.arange(11.0), "b": np.ones((11, 2))})
    files = signal_figures(result, tmp_path)
    files.append(signal_figure([(text, result)], label, text, tmp_path / "run.png"))
    for path in files:
        width, height = _size_px(path)
        assert width < 2000 and height < 1000, (path, width, height)


def test_engagement_figures_with_a_hostile_run_name(tmp_path):
    t = np.linspace(0.0, 1.0, 11)
    result = _Result({"tip_position": np.c_[t, t], "tip_speed": t})
    for path in engagement_figures(result, tmp_path, title=HOSTILE[0] + HUGE):
        width, height = _size_px(path)
        assert width < 2000 and height < 1500, (path, width, height)


def test_step_figures_with_hostile_units_and_labels(tmp_path):
    n = 11
    linear = np.zeros((2, 2, n))
    linear[0, 0] = linear[1, 1] = np.linspace(0, 1, n)
    report = {"series": {"time": np.linspace(0, 1, n), "linear": linear},
              "units": {"input": HOSTILE[0], "output": HUGE, "time": "$s$"},
              "inputs": [r"$\alpha$", "u[1]"], "outputs": ["y[0]", HOSTILE[1]],
              "step": [[{"rise_time": 0.1, "overshoot": 1.0}] * 2] * 2}
    for path in step_figures(report, tmp_path):
        width, height = _size_px(path)
        assert width < 2000 and height < 1500, (path, width, height)
