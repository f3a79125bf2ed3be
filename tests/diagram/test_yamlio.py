"""Line-aware YAML: lines recorded, duplicate keys and object tags refused."""

import pytest

from beltsync.diagram.yamlio import load_yaml
from beltsync.errors import DiagramError


def test_lines_recorded():
    data = load_yaml(text="a: 1\nb:\n  - x\n  - y\nc: {d: 2}\n")
    assert data.line_of("a") == 1 and data.line_of("b") == 2 and data.line_of("c") == 5
    assert data["b"].line_of(1) == 4


def test_duplicate_key():
    with pytest.raises(DiagramError, match=r"<string>:3: 'a' is given twice \(first on line 1\)"):
        load_yaml(text="a: 1\nb: 2\na: 3\n")


@pytest.mark.parametrize("text", [
    "a: !!python/object/apply:os.system ['echo hi']\n",
    "a: !custom 3\n",
    "a: !!python/name:os.system\n",
])
def test_tags_refused(text):
    with pytest.raises(DiagramError, match=r"<string>:1: YAML tag .* is not allowed"):
        load_yaml(text=text)


def test_syntax_error_has_line():
    with pytest.raises(DiagramError, match=r"<string>:3: YAML syntax error"):
        load_yaml(text="a: 1\nb: [1, 2\nc: 3\n")


def test_missing_file(tmp_path):
    with pytest.raises(DiagramError, match="no such file"):
        load_yaml(tmp_path / "nope.yaml")
