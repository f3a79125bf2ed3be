"""The diagrams of a sweep: one file, or a choice of named diagrams swept like a parameter.

A choice is a diagram file, or a file with some of its blocks changed
(``{file: FILE, blocks: {guidance: {type: guidance_soft, catch_range:
catch_tolerance}}}``: the block's type and the parameters given replaced, a parameter
given as ``null`` removed, the others and the rest of the file as written). The change is made on the file's checked structure in memory, in every
process that runs the choice, so nothing is written to disk and composites and data
files are found from the file's own folder as usual.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from beltsync.diagram.datafiles import FilePlaces
from beltsync.diagram.flatten import flatten
from beltsync.diagram.resolve import load_model, resolve_spec
from beltsync.diagram.scopes import raw_overrides
from beltsync.diagram.spec import BlockSpec, load_spec
from beltsync.errors import DiagramError

__all__ = ["Choice", "load_choice"]


@dataclasses.dataclass(frozen=True)
class Choice:
    """One diagram of a sweep.

    Attributes
    ----------
    name : str or None
        Its name in the table's ``diagram`` column (None: the sweep has one diagram and
        no such column).
    file : str
        Absolute path of the diagram file.
    blocks : tuple of (str, tuple of (str, object))
        Blocks changed: ``(block, ((key, raw value), ...))``; ``type`` is a key like
        the parameters.
    """

    name: str | None
    file: str
    blocks: tuple = ()


@lru_cache(maxsize=64)
def _edited_spec(file: str, blocks: tuple):
    """The diagram structure of `file` with `blocks` changed (cached per process)."""
    spec = load_spec(file, kind="diagram")
    changed = dict(spec.blocks)
    for name, items in blocks:
        if name not in changed:
            raise DiagramError(f"no block {name!r} in the diagram (blocks: "
                               f"{', '.join(spec.blocks)})", file=file, field="blocks")
        block = changed[name]
        params = dict(block.params)
        kind = block.type
        for key, value in items:
            if key == "type":
                kind = value
            elif value is None:
                params.pop(key, None)
            else:
                params[key] = _as_yaml(value)
        changed[name] = BlockSpec(block.name, kind, params, block.line,
                                  {k: block.param_lines.get(k, block.line) for k in params},
                                  block.description)
    return dataclasses.replace(spec, blocks=changed)


def _as_yaml(value):
    """A value of the study (lists kept as tuples, to be hashable) as YAML gives it."""
    if isinstance(value, tuple):
        return [_as_yaml(v) for v in value]
    return value


def load_choice(choice: Choice, overrides: dict, check: bool = True,
                allow_paths: tuple = ()):
    """The resolved model of `choice` with `overrides` (as ``load_model`` takes them);
    its data files may be in `allow_paths` (resolved folders) besides their own folder.

    With ``check=False`` the algebraic-loop check is left to the run (which flattens the
    model again anyway)."""
    places = FilePlaces(allowed=tuple(allow_paths))
    if not choice.blocks:
        if check:
            return load_model(choice.file, overrides, allow_paths=list(allow_paths))
        return resolve_spec(load_spec(choice.file, kind="diagram"),
                            raw_overrides(overrides), [], places=places)
    model = resolve_spec(_edited_spec(choice.file, choice.blocks), raw_overrides(overrides),
                         [], places=places)
    if check:
        flatten(model)
    return model
