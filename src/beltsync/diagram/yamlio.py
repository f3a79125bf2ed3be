"""YAML reading that remembers where every value came from.

Diagrams are written by hand, so every error must name the file and line. PyYAML's
safe loader is used (it builds only plain data: no object-building tags), with these
changes:

- every mapping and sequence remembers the line of each of its entries;
- a key given twice in one mapping is an error instead of a silent overwrite;
- merge keys (``<<: *defaults``) are supported as YAML defines them: the keys written
  in the mapping itself win over merged ones, and of several merged mappings the first
  listed wins; a merged key is not a duplicate;
- a key that YAML 1.1 reads as a boolean (unquoted ``on``, ``off``, ``yes``, ``no``,
  ``true``, ``false``) is refused with a message naming it: quote it to use the word;
- a file is read up to :data:`~beltsync.diagram.limits.MAX_FILE_BYTES` bytes, and its
  nodes are counted with every alias expanded before any value is built
  (:data:`~beltsync.diagram.limits.MAX_YAML_NODES`), so that neither a device such as
  ``/dev/zero`` nor an alias "bomb" can exhaust the memory.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from beltsync.diagram.limits import MAX_FILE_BYTES, MAX_YAML_NODES, over
from beltsync.errors import DiagramError

__all__ = ["LineDict", "LineList", "load_yaml", "line_of", "from_plain"]


class LineDict(dict):
    """A dict that knows the line of each key (``lines[key]``) and its own ``line``."""

    line: int = 0
    lines: dict

    def line_of(self, key, default: int | None = None) -> int | None:
        return self.lines.get(key, default if default is not None else self.line)


class LineList(list):
    """A list that knows the line of each item (``lines[i]``) and its own ``line``."""

    line: int = 0
    lines: list

    def line_of(self, index, default: int | None = None) -> int | None:
        try:
            return self.lines[index]
        except (IndexError, TypeError):
            return default if default is not None else self.line


def from_plain(data, file: str = "<dict>"):
    """Plain data (dicts, lists, scalars, as a program builds them) as the
    :func:`load_yaml` structures, with no lines: what the loader reads from a file, made
    without writing one.

    Keys are names (text; integers and floats are written as text, as YAML reads them);
    values are text, numbers, booleans, ``None``, lists or tuples, mappings, or numpy
    arrays and scalars (as their lists and numbers). The values are counted with shared
    ones counted at each use, against the same limit as a file's
    (:data:`~beltsync.diagram.limits.MAX_YAML_NODES`).

    Parameters
    ----------
    data : object
        The diagram's structure (``{"diagram": "lag", "blocks": {...}}``).
    file : str
        The name errors give instead of a file (``<dict>``).

    Raises
    ------
    DiagramError
        ``FILE: FIELD: what is wrong`` (the field path, ``blocks.a.k`` or
        ``wires[2]``, where a file's error gives a line) for a key that is not a name,
        a value of another type, a value that contains itself, or too many values.
    """
    count = [0]
    on_path: set = set()

    def convert(value, where: str):
        count[0] += 1
        if count[0] > MAX_YAML_NODES:
            raise DiagramError(f"the mapping has more than {MAX_YAML_NODES:,} values "
                               "(the limit)", file=file, field=where or None)
        if value is None or isinstance(value, (str, bool, int, float)):
            return value
        if hasattr(value, "tolist") and not isinstance(value, (dict, list, tuple)):
            return convert(value.tolist(), where)
        if not isinstance(value, (dict, list, tuple)):
            raise DiagramError(f"expected text, a number, a boolean, a list or a mapping, "
                               f"got {type(value).__name__}", file=file,
                               field=where or None)
        if id(value) in on_path:
            raise DiagramError("the value contains itself", file=file, field=where or None)
        on_path.add(id(value))
        if isinstance(value, dict):
            out = LineDict()
            out.line, out.lines = None, {}
            for key, item in value.items():
                if isinstance(key, bool) or not isinstance(key, (str, int, float)):
                    raise DiagramError(f"a key must be a plain name, got {key!r}",
                                       file=file, field=where or None)
                key = key if isinstance(key, str) else str(key)
                out[key] = convert(item, f"{where}.{key}" if where else key)
        else:
            out = LineList(convert(item, f"{where}[{i}]") for i, item in enumerate(value))
            out.line, out.lines = None, []
        on_path.discard(id(value))
        return out
    try:
        return convert(data, "")
    except RecursionError:
        raise DiagramError("the mapping is nested too deeply", file=file) from None


def line_of(container, key, default: int | None = None) -> int | None:
    """Line of `key` in `container` if it records lines, else `default`."""
    if isinstance(container, (LineDict, LineList)):
        return container.line_of(key, default)
    return default


class _Loader(yaml.SafeLoader):
    """Safe loader that records lines and rejects duplicate keys."""

    file: str = "<string>"

    def construct_object(self, node, deep=False):
        # An explicit standard tag can make PyYAML's constructors fail with plain Python
        # errors (``!!float abc``, ``!!bool maybe``, ``!!seq {a: 1}``): report those as
        # one line at the node.
        try:
            return super().construct_object(node, deep=deep)
        except (DiagramError, yaml.YAMLError, RecursionError):
            raise
        except Exception as error:  # noqa: BLE001 - any constructor failure
            what = f" {node.value!r}" if isinstance(node, yaml.ScalarNode) else ""
            tag = node.tag.replace("tag:yaml.org,2002:", "!!")
            detail = " ".join(str(error).split())
            raise DiagramError(f"cannot read the value{what} as {tag} ({detail})",
                               file=self.file, line=node.start_mark.line + 1) from None

    def construct_mapping(self, node, deep=False):
        if not isinstance(node, yaml.MappingNode):
            raise DiagramError("expected a mapping", file=self.file,
                               line=node.start_mark.line + 1)
        own = sum(1 for key_node, _ in node.value
                  if key_node.tag != "tag:yaml.org,2002:merge")
        self.flatten_mapping(node)   # merged pairs first, then the mapping's own
        n_merged = len(node.value) - own
        out = LineDict()
        out.line = node.start_mark.line + 1
        out.lines = {}
        merged: dict = {}
        for index, (key_node, value_node) in enumerate(node.value):
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            if isinstance(key, bool):
                raise DiagramError(f"the key {key_node.value!r} is read by YAML as the "
                                   f"boolean {str(key).lower()}; quote it "
                                   f"('{key_node.value}') to use it as a name",
                                   file=self.file, line=line, field=key_node.value)
            if not isinstance(key, (str, int, float)) or key is None:
                raise DiagramError(f"a key must be a plain name, got {key!r}",
                                   file=self.file, line=line)
            key = str(key) if not isinstance(key, str) else key
            value = self.construct_object(value_node, deep=True)
            if index < n_merged:
                # flatten_mapping lists later merged mappings first: the last write of
                # a merged key is the first mapping listed, which wins
                merged[key] = (value, line)
                continue
            if key in out:
                raise DiagramError(f"{key!r} is given twice (first on line "
                                   f"{out.lines[key]})", file=self.file, line=line)
            out[key] = value
            out.lines[key] = line
        for key, (value, line) in merged.items():
            if key not in out:
                out[key] = value
                out.lines[key] = line
        return out

    def construct_sequence(self, node, deep=False):
        out = LineList(self.construct_object(child, deep=True) for child in node.value)
        out.line = node.start_mark.line + 1
        out.lines = [child.start_mark.line + 1 for child in node.value]
        return out


_Loader.add_constructor("tag:yaml.org,2002:map", lambda loader, node:
                        loader.construct_mapping(node, deep=True))
_Loader.add_constructor("tag:yaml.org,2002:seq", lambda loader, node:
                        loader.construct_sequence(node, deep=True))


def _reject_tag(loader, tag_suffix, node):
    raise DiagramError(f"YAML tag {node.tag!r} is not allowed (diagrams hold plain data "
                       "only)", file=loader.file, line=node.start_mark.line + 1)


_Loader.add_multi_constructor("!", _reject_tag)
_Loader.add_multi_constructor("tag:yaml.org,2002:python/", _reject_tag)


def load_yaml(path: str | Path | None = None, text: str | None = None):
    """Read YAML from `path` (or from `text`) into LineDict / LineList / scalars.

    Raises
    ------
    DiagramError
        For a missing or unreadable file, a YAML syntax error, a duplicate key or a tag
        that would build an object, naming the file and line.
    """
    name = str(path) if path is not None else "<string>"
    if text is None:
        text = _read_bounded(path, name)
    elif len(text) > MAX_FILE_BYTES:
        raise over("document size in characters", len(text), MAX_FILE_BYTES, file=name)
    try:
        loader = _Loader(text)   # PyYAML's reader checks the characters here
    except yaml.reader.ReaderError as error:
        line = text.count("\n", 0, error.position) + 1 if isinstance(text, str) else None
        raise DiagramError(f"YAML syntax error: {error.reason} (character "
                           f"#x{error.character:04x})", file=name, line=line) from None
    loader.file = name
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_expanded_size(node, name)
        data = loader.construct_document(node)
    except DiagramError:
        raise
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = error.problem or error.context or "syntax error"
        raise DiagramError(f"YAML syntax error: {problem}", file=name, line=line) from None
    except RecursionError:
        raise DiagramError("YAML nested too deeply", file=name) from None
    except yaml.YAMLError as error:
        detail = " ".join(str(error).split())   # one line
        raise DiagramError(f"YAML error: {detail}", file=name) from None
    finally:
        loader.dispose()
    return data


def _read_bounded(path, name: str) -> str:
    """The text of `path`, reading at most MAX_FILE_BYTES + 1 bytes."""
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise DiagramError("no such file", file=name) from None
    except IsADirectoryError:
        raise DiagramError("is a folder, not a file", file=name) from None
    except OSError as error:
        raise DiagramError(f"cannot read the file ({error.strerror or error})",
                           file=name) from None
    if len(raw) > MAX_FILE_BYTES:
        raise DiagramError(f"the file is larger than the limit of {MAX_FILE_BYTES:,} "
                           "bytes", file=name)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = raw.count(b"\n", 0, error.start) + 1
        raise DiagramError(f"cannot read the file (not UTF-8 text: byte "
                           f"0x{raw[error.start]:02x})", file=name, line=line) from None


def _check_expanded_size(root, name: str) -> None:
    """Refuse a document whose nodes, every alias expanded, exceed MAX_YAML_NODES, or
    that refers to itself (an alias inside its own anchor)."""
    sizes: dict = {}
    on_path: set = set()

    def size(node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in on_path:
            raise DiagramError("a YAML alias refers to a node that contains it",
                               file=name, line=node.start_mark.line + 1)
        on_path.add(key)
        total = 1
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        else:
            children = ()
        for child in children:
            total += size(child)
            if total > MAX_YAML_NODES:
                raise DiagramError(f"the document has more than {MAX_YAML_NODES:,} "
                                   "values with its aliases expanded (the limit)",
                                   file=name, line=child.start_mark.line + 1)
        on_path.discard(key)
        sizes[key] = total
        return total
    try:
        size(root)
    except RecursionError:
        raise DiagramError("YAML nested too deeply", file=name) from None
