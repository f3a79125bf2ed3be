"""JSON Schema of diagram and composite-block files, for editors and other tools.

Built from the definitions the loader checks files with: the keys of each section
(:data:`~beltsync.diagram.spec.DIAGRAM_KEYS` and friends), the patterns of names and
signal references (:data:`~beltsync.diagram.spec.NAME_PATTERN`,
:data:`~beltsync.diagram.spec.REFERENCE_PATTERN`), the reserved names and the limits of
:mod:`beltsync.diagram.limits`, and one entry per built-in block type
(:func:`block_type_entries`: the parameter names it takes, each described with its unit
and domain, so an editor completes and explains them and flags a misspelt one). It
describes the *shape* of a file; what needs more than a parameter's name (does the
port exist, does the size fit, is the value in its domain) is checked by the loader
only.

An editor with the YAML language server validates a file that starts with::

    # yaml-language-server: $schema=diagram.schema.json
"""

from __future__ import annotations

import re

from beltsync.diagram.limits import (MAX_NAME_LENGTH, MAX_REFERENCE_LENGTH,
                                     MAX_TEXT_LENGTH, SEED_LIMIT)
from beltsync.diagram.loops import MAX_LOOP_ITERATIONS, MIN_TOLERANCE
from beltsync.diagram.spec import (BLOCK_KEYS, CONDITION_KEYS, DIAGRAM_KEYS, LOCAL_REFERENCE_PATTERN,
                                   LOOP_KEYS, NAME_PATTERN, REFERENCE_PATTERN, RESERVED,
                                   SOLVER_KEYS, STOP_KEYS)
from beltsync.primitives.base import block_types

__all__ = ["json_schema", "KINDS", "block_type_entries"]

KINDS = ("diagram", "block")

# "(?![\s\S])" is the end of the text in both Python's and ECMAScript's regular
# expressions (Python's "$" would also match before a final newline).
_END = r"(?![\s\S])"


def _anchored(pattern: str) -> str:
    # named groups are Python's spelling only; the schema needs none
    return "^(?:" + re.sub(r"\(\?P<\w+>", "(?:", pattern) + ")" + _END


_NAME = {"type": "string", "pattern": _anchored(NAME_PATTERN), "maxLength": MAX_NAME_LENGTH}
_REFERENCE = {"type": "string", "pattern": _anchored(REFERENCE_PATTERN),
              "maxLength": MAX_REFERENCE_LENGTH}
_TEXT = {"type": ["string", "null"], "maxLength": MAX_TEXT_LENGTH}
# A parameter value: a number, true/false, an expression or word, or a (nested) list.
_VALUE = {"$ref": "#/$defs/value"}
_VALUE_DEF = {"anyOf": [{"type": ["number", "boolean"]},
                        {"type": "string", "maxLength": MAX_TEXT_LENGTH},
                        {"type": "array", "items": {"$ref": "#/$defs/value"}}]}
_PORT = {"type": "string", "pattern": _anchored(LOCAL_REFERENCE_PATTERN),
         "maxLength": MAX_REFERENCE_LENGTH}
_WIRE_TEXT = {"type": "string",
              "pattern": _anchored(f"{LOCAL_REFERENCE_PATTERN}->{LOCAL_REFERENCE_PATTERN}")}


def _mapping(values: dict, names: dict | None = None, **extra) -> dict:
    out = {"type": "object", "additionalProperties": values,
           "propertyNames": names or {"$ref": "#/$defs/name"}}
    out.update(extra)
    return out


def shipped_packages() -> set:
    """The top-level packages whose block types the shipped schemas describe: beltsync
    and the block libraries its own distribution declares (entry point group
    ``beltsync.blocks``: the paper's application), never another distribution's."""
    import importlib.metadata
    packages = {"beltsync"}
    for point in importlib.metadata.entry_points(group="beltsync.blocks"):
        if point.dist is not None and point.dist.name == "beltsync":
            packages.add(point.value.split(":")[0].split(".")[0])
    return packages


def block_type_entries() -> list:
    """One ``if``/``then`` entry per block type of the distribution (beltsync's and its
    own block libraries', :func:`shipped_packages`; not those of other installed
    libraries, so the shipped files do not depend on what is installed): a block whose
    ``type`` is the type's name takes only its parameters (and ``type``,
    ``description``), each described by its unit, domain and text."""
    entries = []
    packages = shipped_packages()
    for name, kind in block_types().items():
        if kind.__module__.split(".")[0] not in packages:
            continue
        properties = {}
        for par in kind.params:
            described = f"{par.description} ({par.unit}; {par.domain})"
            if par.choices:
                described += ": " + ", ".join(par.choices)
            properties[par.name] = {"allOf": [_VALUE], "description": described}
        entries.append({
            "if": {"properties": {"type": {"const": name}}, "required": ["type"]},
            "then": {"description": kind.summary(), "properties": properties,
                     "propertyNames": {"enum": ["type", "description",
                                                *(p.name for p in kind.params)]}},
        })
    return entries


def _definitions() -> dict:
    non_reserved = {"allOf": [{"$ref": "#/$defs/name"}, {"not": {"enum": list(RESERVED)}}]}
    block_body = {
        "type": "object",
        "required": ["type"],
        "properties": {"type": {"$ref": "#/$defs/name"},
                       "description": {"$ref": "#/$defs/text"}},
        "additionalProperties": _VALUE,
        "propertyNames": {"$ref": "#/$defs/name"},
        "allOf": block_type_entries(),
    }
    wire = {"oneOf": [
        {"$ref": "#/$defs/wire_text"},
        {"type": "object", "required": ["from", "to"], "additionalProperties": False,
         "properties": {"from": {"$ref": "#/$defs/port"},
                        "to": {"oneOf": [{"$ref": "#/$defs/port"},
                                         {"type": "array",
                                          "items": {"$ref": "#/$defs/port"}}]}}},
    ]}
    ports = {"oneOf": [{"$ref": "#/$defs/port"},
                       {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/port"}}]}
    number = {"anyOf": [{"type": "number"},
                        {"type": "string", "maxLength": MAX_TEXT_LENGTH}]}
    solver = {"type": ["object", "null"], "additionalProperties": False,
              "properties": {key: ({"type": "string"} if key == "method" else number)
                             for key in SOLVER_KEYS if key != "zero_crossing"}}
    solver["properties"]["zero_crossing"] = {
        "description": "variable-step solvers: locate zero crossings (on, the "
                       "default) or not (off); fixed-step solvers never do",
        "oneOf": [{"enum": ["on", "off"]}, {"type": "boolean"}]}
    stop_properties = {key: number for key in STOP_KEYS}
    stop_properties["signal"] = {"$ref": "#/$defs/reference"}
    stop = {"oneOf": [{"type": "null"},
                      {"type": "object", "additionalProperties": False,
                       "required": ["signal"], "properties": stop_properties,
                       "oneOf": [{"required": ["below"], "not": {"required": ["above"]}},
                                 {"required": ["above"], "not": {"required": ["below"]}}]}]}
    expression = {"type": "string", "maxLength": MAX_TEXT_LENGTH}
    loop_properties = {
        "signal": {"oneOf": [{"$ref": "#/$defs/reference"},
                             {"type": "array", "minItems": 1,
                              "items": {"$ref": "#/$defs/reference"}}]},
        "tolerance": {"anyOf": [{"type": "number", "minimum": MIN_TOLERANCE,
                                 "exclusiveMaximum": 1}, expression]},
        "max_iterations": {"anyOf": [{"type": "integer", "minimum": 1,
                                      "maximum": MAX_LOOP_ITERATIONS}, expression]},
    }
    loops = {"type": ["array", "null"],
             "items": {"type": "object", "additionalProperties": False,
                       "required": ["signal"],
                       "properties": {key: loop_properties[key] for key in LOOP_KEYS}}}
    return {
        "algebraic_loops": loops,
        "name": _NAME, "reference": _REFERENCE, "port": _PORT, "text": _TEXT,
        "value": _VALUE_DEF,
        "wire_text": _WIRE_TEXT,
        "parameters": {"oneOf": [{"type": "null"},
                                 _mapping(_VALUE, non_reserved)]},
        "blocks": _mapping(block_body, non_reserved, minProperties=1),
        "wires": {"type": ["array", "null"], "items": wire},
        "inputs": {"oneOf": [{"type": "null"}, _mapping(ports)]},
        "outputs": {"oneOf": [{"type": "null"}, _mapping({"$ref": "#/$defs/port"})]},
        "solver": solver,
        **{key: {"description": f"{key}d subsystem (docs/diagrams.md, 'Enabled and "
                                "triggered subsystems'): adds the input port "
                                f"'{key}' (one element)",
                 "type": ["object", "null"], "additionalProperties": False,
                 "properties": {name: {"enum": list(choices)}
                                for name, choices in allowed.items()}}
           for key, allowed in CONDITION_KEYS.items()},
        "stop": stop,
        "fail_on": {"type": ["array", "null"], "items": {"$ref": "#/$defs/reference"}},
        "log": {"oneOf": [{"type": "null"},
                          {"type": "array", "items": {"$ref": "#/$defs/reference"}},
                          _mapping({"$ref": "#/$defs/reference"})]},
        "seed": {"anyOf": [{"type": "integer", "minimum": 0, "maximum": SEED_LIMIT - 1},
                           {"type": "string", "maxLength": MAX_TEXT_LENGTH}]},
    }


def json_schema(kind: str) -> dict:
    """The JSON Schema (draft 2020-12) of a diagram file (``kind="diagram"``) or of a
    composite-block file (``kind="block"``), as a JSON-ready dict.

    Raises
    ------
    ValueError
        For any other `kind`.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}; expected one of {', '.join(KINDS)}")
    keys = DIAGRAM_KEYS if kind == "diagram" else BLOCK_KEYS
    properties = {}
    for key in keys:
        if key == kind:
            properties[key] = {"$ref": "#/$defs/name"}
        elif key == "description":
            properties[key] = {"$ref": "#/$defs/text"}
        else:
            properties[key] = {"$ref": f"#/$defs/{key}"}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": f"beltsync {'diagram' if kind == 'diagram' else 'composite block'}",
        "description": ("A beltsync block diagram (docs/diagrams.md)" if kind == "diagram"
                        else "A beltsync composite block (docs/diagrams.md)"),
        "type": "object",
        "required": [kind, "blocks"],
        "additionalProperties": False,
        "properties": properties,
        "$defs": _definitions(),
    }
