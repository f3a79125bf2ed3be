"""``python -m beltsync.schemas``: rewrite the shipped schema files from the
definitions (a maintainer's command, after changing what a file may hold)."""

import json

from beltsync.schemas import KINDS, json_schema, schema_file


def write_all() -> None:
    """Write ``<kind>.schema.json`` for every kind whose generator is present."""
    for kind in KINDS:
        try:
            schema = json_schema(kind)
        except ImportError:      # a kind whose generator this checkout does not have
            continue
        schema_file(kind).write_text(json.dumps(schema, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {schema_file(kind)}")


if __name__ == "__main__":      # importing the module (pkgutil, docs tools) writes nothing
    write_all()
