"""docs/figure6.html, the interactive Figure 6 of the docs, is what its command writes
now: `beltsync view diagrams/engagement.yaml --engine python -o docs/figure6.html`
(configuration 1, seeded noise: the same numbers every run)."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np

import beltsync

ROOT = Path(__file__).resolve().parents[2]


def test_the_docs_view_is_current():
    page = (ROOT / "docs" / "figure6.html").read_text()
    data = json.loads(re.search(r'<script type="application/json" id="beltsync-data">'
                                r"(.*?)</script>", page, re.S).group(1))
    result = beltsync.load(ROOT / "diagrams" / "engagement.yaml").simulate(engine="python")
    assert data["message"] == result.message and data["n_times"] == result.time.size
    time = np.frombuffer(base64.b64decode(data["time"]), "<f8")
    assert np.array_equal(time, result.time)
    for label in result.labels:
        values = np.frombuffer(base64.b64decode(data["series"][label]["data"]), "<f8")
        assert np.array_equal(values.reshape(result[label].shape), result[label]), label
    assert [s["key"] for s in data["states"]] == ["", "manipulator", "belt", "guidance",
                                                  "controller", "*"]
    assert "/work/" not in page and "/home/" not in page     # no machine's paths
    from beltsync.view.page import asset
    for name in ("view.js", "view.css", "uPlot.iife.min.js"):   # today's script and style
        assert asset(name) in page, name
