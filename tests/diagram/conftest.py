"""Helpers for the diagram tests: write small YAML files into a temporary folder."""

import textwrap

import pytest


@pytest.fixture
def write(tmp_path):
    """write(name, text) -> path of a file in a fresh folder."""
    def _write(name, text):
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).lstrip())
        return path
    return _write
