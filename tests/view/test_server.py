"""The server of ``beltsync serve`` without a browser: what it answers, what it
refuses, and how it follows its file (rebuilt on a save, a bad edit and a deleted
file shown as one line; a bug of beltsync as one line too, never a traceback)."""

from __future__ import annotations

import http.client
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import beltsync
from beltsync.api.serving import served_build
from beltsync.view.server import ViewServer, check_host, is_local_host

DATA = Path(__file__).parent / "data"      # the test diagram and its composites


@pytest.fixture
def files(tmp_path):
    for name in ("view_loop.yaml", "view_plant.yaml", "view_actuator.yaml"):
        shutil.copy(DATA / name, tmp_path / name)
    return tmp_path


def get(server, path, method="GET", host=None):
    connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    connection.request(method, path, headers={
        "Host": f"127.0.0.1:{server.port}" if host is None else host})
    response = connection.getresponse()
    body = response.read().decode()
    connection.close()
    return response.status, response.getheader("Content-Type"), body


@pytest.fixture
def server(files):
    import threading
    server = ViewServer(served_build(files / "view_loop.yaml", engine="python"), port=0,
                        poll=3600)          # the tests call check_files themselves
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server
    server.shutdown()
    thread.join(5)


def test_answers(server, files):
    status, kind, body = get(server, "/")
    assert status == 200 and kind.startswith("text/html") and "view_loop" in body
    status, kind, body = get(server, "/status")
    assert (status, json.loads(body)) == (200, {"version": 1, "error": None})
    result = beltsync.load(files / "view_loop.yaml").simulate(engine="python")
    status, _, body = get(server, "/signal?name=command")
    data = json.loads(body)
    assert status == 200 and np.array_equal(data["values"], result["command"])
    assert np.array_equal(data["time"], result.time)
    assert get(server, "/signal?name=pi.y")[0] == 200          # a block path too


@pytest.mark.parametrize("path, status, text", [
    ("/signal?name=nope", 404, "unknown signal 'nope'; logged: output, command, held"),
    ("/signal", 400, "give one signal: /signal?name=NAME"),
    ("/signal?name=a&name=b", 400, "give one signal: /signal?name=NAME"),
])
def test_bad_requests_get_one_line(server, path, status, text):
    got, kind, body = get(server, path)
    assert (got, json.loads(body)) == (status, {"error": text})
    assert kind.startswith("application/json")


def test_other_pages_methods_and_hosts(server):
    status, _, body = get(server, "/etc/passwd")
    assert status == 404 and body.count("\n") == 1 and "no page '/etc/passwd'" in body
    assert get(server, "/", method="POST")[0] == 405
    for host in ("evil.example", "evil.example:80", "192.168.1.7", "[2001:db8::1]:80", ""):
        status, _, body = get(server, "/", host=host)
        assert status == 403 and body.startswith("beltsync serve: refused") and \
            body.count("\n") == 1, host
    for host in ("localhost", "[::1]:9", "127.0.0.1"):
        assert get(server, "/status", host=host)[0] == 200


def test_only_loopback_addresses_are_served():
    for host in ("127.0.0.1", "::1", "localhost", "127.0.0.2", "[::1]"):
        assert is_local_host(host)
    for host in ("0.0.0.0", "::", "192.168.1.2", "example.com", "", "10.0.0.1"):
        assert not is_local_host(host)
        with pytest.raises(ValueError, match="answers this computer only"):
            check_host(host)
    with pytest.raises(ValueError):
        ViewServer(lambda version: None, host="0.0.0.0", port=0)


def test_follows_the_file(server, files):
    path = files / "view_loop.yaml"
    assert not server.check_files()                      # nothing changed
    text = path.read_text()
    path.write_text(text.replace("target: 1", "target: 3"))
    assert server.check_files()
    expected = beltsync.load(path).simulate(engine="python")["output"][-1, 0]
    assert json.loads(get(server, "/signal?name=output")[2])["values"][-1][0] == expected
    # a composite's file is watched too
    plant = files / "view_plant.yaml"
    plant.write_text(plant.read_text() + "# saved again\n")
    assert server.check_files()
    # a bad edit: its one line, at its line, in the page; the signals refuse politely
    path.write_text(text.replace("ki: 1", "ki: [1"))
    assert server.check_files()
    status, body = json.loads(get(server, "/status")[2]), get(server, "/")[2]
    assert status["error"].startswith(f"{path}:") and status["version"] == 4
    assert "error-line" in body and "Traceback" not in body
    assert get(server, "/signal?name=output")[0] == 409
    # gone while served, then back
    path.unlink()
    assert server.check_files()
    assert "the file is gone" in json.loads(get(server, "/status")[2])["error"]
    path.write_text(text)
    assert server.check_files()
    assert json.loads(get(server, "/status")[2])["error"] is None


def test_a_bug_is_one_line_in_the_page(files, monkeypatch):
    import beltsync.api.serving as serving

    def broken(*args, **kwargs):
        raise RuntimeError("something inside broke")
    monkeypatch.setattr(serving, "view_of", broken)
    built = served_build(files / "view_loop.yaml", engine="python")(1)
    assert built.error == ("internal error: RuntimeError: something inside broke; "
                           "please report")
    assert "Traceback" not in built.page and built.error in built.page
