"""A diagram given as a dict, a Diagram or YAML text is resolved in memory: no file is
written on the way, and a mistake in a dict names the field (there are no lines)."""

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

import beltsync
from beltsync.diagram.yamlio import LineDict, LineList, from_plain
from beltsync.errors import BeltsyncError, DiagramError

from test_api_model import LAG_YAML


def _refuse(*args, **kwargs):
    raise AssertionError("a file was about to be written")


@pytest.fixture
def no_files_written(tmp_path, monkeypatch):
    """The working folder and the temporary folder are empty folders that must stay
    empty; the ways of making temporary files and writing text fail the test."""
    scratch = tmp_path / "tmp"
    work = tmp_path / "work"
    scratch.mkdir()
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    for name in ("TemporaryDirectory", "NamedTemporaryFile", "mkstemp", "mkdtemp"):
        monkeypatch.setattr(tempfile, name, _refuse)
    monkeypatch.setattr(Path, "write_text", _refuse)
    yield
    assert os.listdir(scratch) == [] and os.listdir(work) == []


def test_a_dict_a_builder_and_text_load_without_writing_a_file(no_files_written,
                                                              lag_diagram):
    models = [beltsync.load(lag_diagram.to_dict()), lag_diagram.load(),
              beltsync.load(LAG_YAML)]
    assert [m.file for m in models] == ["<dict>", "<dict>", "<string>"]
    runs = [m.simulate(engine="python")["y"] for m in models]
    assert all(np.array_equal(runs[0], run) for run in runs[1:])
    # a case with other overrides reloads the diagram: from memory too
    for model in models:
        batch = model.simulate_batch(set=[{"k": 2}, {"k": 1}], engine="python")
        assert batch.final["y"][0] == runs[0][-1, 0]
        # k = 1: y(2) = 0.5 (1 - exp(-2 * 2)), to ODE5's accuracy at h = 1e-3 (1e-9)
        assert batch.final["y"][1] == pytest.approx(0.5 * (1 - np.exp(-4)), abs=1e-9)


BASE = {"diagram": "x", "blocks": {"a": {"type": "gain", "K": 1},
                                   "c": {"type": "constant", "value": 1}},
        "wires": ["c.y -> a.u"]}


def _with(**changes):
    data = dict(BASE)
    data["blocks"] = {name: dict(body) for name, body in BASE["blocks"].items()}
    for key, value in changes.items():
        if key.startswith("a_"):
            data["blocks"]["a"][key[2:]] = value
        else:
            data[key] = value
    return data


loop = [1]
loop.append(loop)

BAD_DICTS = [
    (_with(a_type="nope"), "<dict>: blocks.a.type: unknown block type 'nope'"),
    (_with(a_K={1, 2}), "<dict>: blocks.a.K: expected text, a number, a boolean, a "
                        "list or a mapping, got set"),
    (_with(a_K="1/"), "<dict>: blocks.a.K: expression '1/': syntax error"),
    (_with(a_K=loop), "<dict>: blocks.a.K[1]: the value contains itself"),
    (_with(wires=["c.y - a.u"]), "<dict>: wires[0]: expected 'source.port -> "
                                 "target.port', got 'c.y - a.u'"),
    (_with(wires=["c.y -> a.v"]), "<dict>: wires[0]: a.v: block 'a' (gain) has no "
                                  "input 'v'"),
    (_with(blokcs={}), "<dict>: blokcs: unknown key 'blokcs'; did you mean 'blocks'?"),
    ({"diagram": "x", "blocks": {"a": {"type": "gain", True: 1}}},
     "<dict>: blocks.a: a key must be a plain name, got True"),
    (_with(log=["a.z"]), "<dict>: log.a.z: a.z: block 'a' has no output 'z'"),
    (_with(solver={"method": "ode7"}), "<dict>: solver.method: unknown solver 'ode7'"),
    (_with(parameters={"p": "1+"}), "<dict>: parameters.p: expression '1+': syntax "
                                    "error"),
]


@pytest.mark.parametrize("data,expected", BAD_DICTS)
def test_a_bad_dict_is_one_line_naming_the_field(data, expected):
    with pytest.raises(BeltsyncError) as caught:
        beltsync.load(data)
    message = str(caught.value)
    assert message.startswith(expected), message
    assert "\n" not in message


def test_a_bad_built_diagram_names_the_field():
    d = beltsync.Diagram("bad")
    d.add("ref", "step", step_time=0, final=1).add("plant", "integrater")
    d.connect("ref.y", "plant.u")
    with pytest.raises(DiagramError) as caught:
        d.load()
    assert str(caught.value).startswith("<dict>: blocks.plant.type: unknown block type "
                                        "'integrater'")


def test_a_file_and_text_keep_their_lines(tmp_path):
    """The same mistake in a file and in text: FILE:LINE as before, byte for byte."""
    bad = LAG_YAML.replace("wires:\n  - ref.y -> err.u1", "wires:\n  - ref.y -> err.u9")
    path = tmp_path / "lag_loop.yaml"
    path.write_text(bad)
    messages = []
    for source in (path, bad):
        with pytest.raises(DiagramError) as caught:
            beltsync.load(source)
        messages.append(str(caught.value))
    tail = (": wires[0]: err.u9: block 'err' (sum) has no input 'u9'; did you mean 'u2'? "
            "(inputs: u1, u2)")
    assert messages == [f"{path}:10{tail}", f"<string>:10{tail}"]


def test_from_plain_gives_the_loader_structures_without_lines():
    data = from_plain({"a": [1, np.float64(2.5), np.array([3, 4])], 7: (None, "x")})
    assert isinstance(data, LineDict) and data.line is None
    assert data == {"a": [1, 2.5, [3, 4]], "7": [None, "x"]}
    assert isinstance(data["a"], LineList) and data["a"].line_of(0) is None
    assert data.line_of("a") is None
