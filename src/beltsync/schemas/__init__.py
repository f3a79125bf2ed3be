"""JSON Schemas of beltsync's files: diagram, composite block, study.

:func:`json_schema` builds a schema from the definitions that validate the files (what
``beltsync schema KIND`` prints). The package also ships them as files,
``beltsync/schemas/<kind>.schema.json``, for an editor to point at (see
``docs/diagrams.md``); a test checks that the files equal what :func:`json_schema`
builds (regenerate with ``python -m beltsync.schemas``).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["KINDS", "json_schema", "schema_file"]

KINDS = ("diagram", "block", "study")


def json_schema(kind: str) -> dict:
    """The JSON Schema of a `kind` file (``"diagram"``, ``"block"`` or ``"study"``).

    Raises
    ------
    ValueError
        For another kind.
    """
    if kind == "study":
        from beltsync.report.study_schema import study_schema
        return study_schema()
    if kind in ("diagram", "block"):
        from beltsync.diagram.schema import json_schema as diagram_schema
        return diagram_schema(kind)
    raise ValueError(f"unknown schema {kind!r}; expected one of {', '.join(KINDS)}")


def schema_file(kind: str) -> Path:
    """The shipped schema file of `kind`."""
    return Path(__file__).with_name(f"{kind}.schema.json")

