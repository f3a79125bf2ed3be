"""The JSON Schema of a study file, built from the study loader's own definitions
(:mod:`beltsync.report.study`: its keys, sections, engines and name rule) and the study
extensions' schemas of their keys (:mod:`beltsync.report.extensions`), so that an
editor's checks and the loader's agree on the file's shape.

The schema checks shape only; what needs the diagrams (an override the diagram refuses,
a parameter that does not exist) is for the loader.
"""

from __future__ import annotations

from beltsync.report import study
from beltsync.sweep.schema import sweep_schema

__all__ = ["study_schema"]

_TEXT = {"type": ["string", "number", "boolean"]}     # the loader reads scalars as text
_OVERRIDE = {"not": {"type": ["null", "object"]},
             "description": "a number, a list or an expression (as --set)"}


def _entry(kind: str) -> dict:
    properties = {
        "name": _TEXT,
        "diagram": {"type": "string", "minLength": 1,
                    "description": "the diagram file, relative to the study file"},
        "set": {"type": "object", "additionalProperties": _OVERRIDE,
                "description": "overrides: name or block.param -> value"},
        "description": _TEXT,
        "output": {"type": "string"},
        "engine": {"enum": list(study.ENGINES)},
        "figures": {"type": "array", "items": {"type": "integer"}},
        "break": {"type": "string", "minLength": 1,
                  "description": "a loop's break point (block.port[k]) for 'bode'"},
    }
    return {"type": "object", "required": ["name", "diagram"],
            "properties": {k: properties[k] for k in study.ENTRY_KEYS[kind]},
            "additionalProperties": False}


def study_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a study file."""
    choice_properties = {"choice": _TEXT, "why": _TEXT, "param": _TEXT, "value": _TEXT,
                         "unit": _TEXT, "diagram": {"type": "string", "minLength": 1}}
    from beltsync.report.extensions import study_extensions
    properties = {
        "study": {"type": "string", "pattern": study.NAME_PATTERN,
                  "description": "the study's name (the report's file name)"},
        "title": _TEXT,
        "description": _TEXT,
        "runs": {"type": "array", "minItems": 1, "items": _entry("runs")},
        "step": {"type": "array", "minItems": 1, "items": _entry("step")},
        "choices": {"type": "array", "items": {
            "type": "object", "required": ["choice", "why"],
            "properties": {k: choice_properties[k] for k in study.CHOICE_KEYS},
            "additionalProperties": False,
            "oneOf": [{"required": ["param"], "not": {"required": ["value"]}},
                      {"required": ["value"], "not": {"required": ["param"]}}]}},
        "units": {"type": "object", "additionalProperties": {"type": "string"}},
        "include": {"type": "array", "minItems": 1,
                    "items": {"enum": list(study.sections())}},
        "sweep": sweep_schema(),
        **{key: extension.schema() for key, extension in study_extensions().items()},
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://beltsync.invalid/schemas/study.schema.json",
        "title": "beltsync study file",
        "type": "object",
        "required": ["study", "title"],
        # a report study names its sections; a study with a sweep only is run by
        # `beltsync sweep` (the report refuses it, saying so)
        "anyOf": [{"required": ["include"]}, {"required": ["sweep"]}],
        "properties": {k: properties[k] for k in study.study_keys()},
        "additionalProperties": False,
    }
