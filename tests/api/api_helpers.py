"""Helpers of the public-API tests (a module of its own: tests/diagram has a conftest
too, so ``from conftest import`` would be ambiguous)."""

from pathlib import Path

from cli_run import run_cli as cli  # noqa: F401 (re-exported to the api tests)

ROOT = Path(__file__).resolve().parents[2]


