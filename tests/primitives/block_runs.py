"""Helpers for tests of block families: run a small diagram on every engine."""

from __future__ import annotations

import textwrap

import numpy as np

from beltsync.diagram.resolve import load_model
from beltsync.sim.run import simulate

ENGINES = ("compiled", "python", "reference")


def load_text(tmp_path, text: str, name: str = "d"):
    """The model of the diagram `text` (YAML), written to ``tmp_path/name.yaml``."""
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text).lstrip())
    return load_model(path)


def run_engines(model, engines=ENGINES, **options) -> dict:
    """``{engine: Run}``; the compiled run must not fall back."""
    results = {}
    for engine in engines:
        results[engine] = simulate(model, engine=engine, **options)
        assert results[engine].engine == engine      # a compiled run that fell back: python
    return results


def assert_engines_agree(results: dict, atol: float = 1e-9) -> None:
    """Every logged signal of every engine equals the reference run's to `atol`:
    the issue's criterion for a block on the fast path (1e-9)."""
    reference = results["reference"]
    for engine, result in results.items():
        assert result.stop_reason == reference.stop_reason, engine
        np.testing.assert_array_equal(result.time, reference.time)
        for label in reference.signals:
            np.testing.assert_allclose(result[label], reference[label], rtol=0, atol=atol,
                                       err_msg=f"{engine}: {label}")
