"""YAML reading that remembers where every value came from.

Diagrams are written by hand, so every error must name the file and line. PyYAML's
safe loader is used (it builds only plain data: no object-building tags), with two
changes: every mapping and sequence remembers the line of each of its entries, and a key
given twice in one mapping is an error instead of a silent overwrite.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from beltsync.errors import DiagramError

__all__ = ["LineDict", "LineList", "load_yaml", "line_of"]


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
        self.flatten_mapping(node)
        out = LineDict()
        out.line = node.start_mark.line + 1
        out.lines = {}
        for key_node, value_node in node.value:
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            if not isinstance(key, (str, int, float, bool)) or key is None:
                raise DiagramError(f"a key must be a plain name, got {key!r}",
                                   file=self.file, line=line)
            key = str(key) if not isinstance(key, str) else key
            if key in out:
                raise DiagramError(f"{key!r} is given twice (first on line "
                                   f"{out.lines[key]})", file=self.file, line=line)
            out[key] = self.construct_object(value_node, deep=True)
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
        try:
            text = Path(path).read_text(encoding="utf-8")
        except FileNotFoundError:
            raise DiagramError("no such file", file=name) from None
        except (OSError, UnicodeDecodeError) as error:
            raise DiagramError(f"cannot read the file ({error})", file=name) from None
    try:
        loader = _Loader(text)   # PyYAML's reader checks the characters here
    except yaml.reader.ReaderError as error:
        line = text.count("\n", 0, error.position) + 1 if isinstance(text, str) else None
        raise DiagramError(f"YAML syntax error: {error.reason} (character "
                           f"#x{error.character:04x})", file=name, line=line) from None
    loader.file = name
    try:
        data = loader.get_single_data()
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
