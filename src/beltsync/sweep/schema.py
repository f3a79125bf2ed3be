"""The JSON Schema of a study's ``sweep:`` section (part of ``beltsync schema study``,
built by :mod:`beltsync.report.study_schema`), from the forms :mod:`beltsync.sweep.spec`
reads."""

from __future__ import annotations

from beltsync.sweep.metrics import SETS
from beltsync.sweep.spec import MAX_RUNS, RESERVED_COLUMNS, SEED_LIMIT
from beltsync.sweep.values import MAX_VALUES, value_sources

__all__ = ["sweep_schema"]


def sweep_schema() -> dict:
    """The JSON Schema of a ``sweep:`` section (its shape: what needs the diagram, such
    as parameter paths and logged signals, is for :func:`load_sweep`)."""
    number = {"type": "number"}
    name = {"type": "string", "pattern": r"^\S+$"}
    value = {"type": ["number", "string"]}
    seed = {"type": "integer", "minimum": 0, "maximum": SEED_LIMIT - 1}
    diagram_file = {"type": "string", "minLength": 1}
    values = {"oneOf": [
        {"type": "array", "minItems": 1, "items": value},
        {"type": "object", "required": ["from", "to", "count"], "additionalProperties": False,
         "properties": {"from": number, "to": number,
                        "count": {"type": "integer", "minimum": 2, "maximum": MAX_VALUES}}},
        {"type": "object", "required": ["from", "to", "step"], "additionalProperties": False,
         "properties": {"from": number, "to": number,
                        "step": {"type": "number", "exclusiveMinimum": 0}}}] + [source.schema for source in value_sources().values()]}
    metric = {"type": "string", "pattern": r"^\s*(final|min|max)\s*\(.+\)\s*$"}
    choice = {"oneOf": [diagram_file, {
        "type": "object", "required": ["file", "blocks"], "additionalProperties": False,
        "properties": {"file": diagram_file, "blocks": {
            "type": "object", "minProperties": 1, "additionalProperties": {
                "type": "object", "minProperties": 1,
                "properties": {"type": {"type": "string"}},
                "additionalProperties": {"not": {"type": "object"}}}}}}]}
    return {
        "type": "object", "required": ["diagram"], "additionalProperties": False,
        "description": "run by beltsync sweep (docs/scaling.md)",
        "anyOf": [{"required": [k]} for k in ("grid", "random", "seeds")]
        + [{"properties": {"diagram": {"type": "object"}}}],
        "properties": {
            "diagram": {"oneOf": [diagram_file, {
                "type": "object", "minProperties": 1,
                "propertyNames": {"pattern": r"^[A-Za-z_]\w*$"},
                "additionalProperties": choice}]},
            "set": {"type": "object", "additionalProperties": value},
            "grid": {"type": "object", "minProperties": 1, "propertyNames": name,
                     "additionalProperties": values},
            "random": {"type": "object", "required": ["count", "ranges"],
                       "additionalProperties": False,
                       "properties": {"count": {"type": "integer", "minimum": 1},
                                      "seed": seed,
                                      "ranges": {"type": "object", "minProperties": 1,
                                                 "additionalProperties": {
                                                     "type": "array", "items": number,
                                                     "minItems": 2, "maxItems": 2}}}},
            "seeds": {"oneOf": [
                {"type": "array", "minItems": 1, "items": seed, "uniqueItems": True},
                {"type": "object", "required": ["count"], "additionalProperties": False,
                 "properties": {"first": seed, "count": {"type": "integer", "minimum": 1}}}]},
            "stop_time": {"type": "number", "exclusiveMinimum": 0},
            "chunk": {"type": "integer", "minimum": 1},
            "max_runs": {"type": "integer", "minimum": 1,
                         "description": f"allow more runs than {MAX_RUNS} on purpose"},
            "metrics": {"type": "array", "minItems": 1, "items": {"oneOf": [
                {"enum": list(SETS)}, metric,
                {"type": "object", "minProperties": 1, "maxProperties": 1,
                 "propertyNames": {"not": {"enum": list(RESERVED_COLUMNS)}},
                 "additionalProperties": metric}]}},
        },
    }
