"""The local server of ``beltsync serve``: the view of a diagram, rebuilt when its
files change.

It serves this computer only: it listens on a loopback address (127.0.0.1 by
default; :func:`check_host` refuses any other) and answers only requests whose
``Host`` header names a loopback address, so a web page elsewhere cannot reach it
through a DNS name that points here (DNS rebinding). What it answers:

- ``GET /``: the view (:func:`beltsync.view.page.view_page`), or, while the diagram
  cannot be loaded, the page with the one-line error at its line
  (:func:`beltsync.view.page.error_page`);
- ``GET /status``: ``{"version": N, "error": null or the line}`` (JSON); the page asks
  for it every second and reloads when the version changes;
- ``GET /signal?name=NAME``: a logged signal as JSON (``time``, ``values``, ``label``),
  404 with ``{"error": ...}`` for a name that is not logged.

A watcher thread looks at the files the diagram was read from (its own and its
composites') every `poll` seconds; when one changes (or disappears, or comes back) it
builds the view again and bumps the version. Nothing is restarted.
"""

from __future__ import annotations

import ipaddress
import json
import os
import socket
import threading
from dataclasses import dataclass, field
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import parse_qs, urlsplit

__all__ = ["Built", "ViewServer", "check_host", "is_local_host"]


@dataclass
class Built:
    """One build of the view: the page, the files it came from, and a way to look up
    a logged signal (``signal(name) -> dict``, KeyError with a one-line message), or
    the `error` line when the diagram could not be loaded or run."""

    page: str
    files: list = field(default_factory=list)
    signal: object = None
    error: str | None = None


def is_local_host(host: str) -> bool:
    """Whether `host` (a name or address, no port) is this computer's loopback."""
    host = host.strip().strip("[]").lower()
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_host(host: str) -> str:
    """`host` if it is a loopback address or ``localhost``; ValueError (one line)
    otherwise."""
    if not is_local_host(host):
        raise ValueError(f"--host {host!r}: beltsync serve answers this computer only; "
                         "give a loopback address (127.0.0.1, ::1 or localhost)")
    return host


def _host_of(header: str) -> str:
    """The host part of a ``Host`` header (``[::1]:8000`` -> ``::1``)."""
    header = header.strip()
    if header.startswith("["):
        return header[1:header.find("]")] if "]" in header else header
    return header.rsplit(":", 1)[0] if header.count(":") == 1 else header


def _signature(files: list) -> tuple:
    """(path, mtime_ns, size) of each file, None for a missing one."""
    out = []
    for path in files:
        try:
            stat = os.stat(path)
            out.append((path, stat.st_mtime_ns, stat.st_size))
        except OSError:
            out.append((path, None))
    return tuple(out)


class ViewServer:
    """The view of one diagram, served and rebuilt when its files change.

    Parameters
    ----------
    build : callable
        ``build(version) -> Built``; called once at start and again after every
        change. It must not raise (a diagram's error is a :class:`Built` with
        `error`).
    host : str
        A loopback address (:func:`check_host`).
    port : int
        0: any free port (see :attr:`port` after start).
    poll : float
        Seconds between looks at the files.
    tell : callable, optional
        Called with a line of text when the view is rebuilt.
    """

    def __init__(self, build, host: str = "127.0.0.1", port: int = 8765,
                 poll: float = 0.5, tell=None):
        check_host(host)
        self._build, self._poll, self._tell = build, poll, tell or (lambda text: None)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self.version = 1
        self.built = build(self.version)
        self._watched = _signature(self.built.files)
        family_v6 = ":" in host
        handler = _handler(self)
        server_class = _V6Server if family_v6 else ThreadingHTTPServer
        self.httpd = server_class((host, port), handler)
        self.host, self.port = host, self.httpd.server_address[1]
        self._watcher = threading.Thread(target=self._watch, daemon=True,
                                         name="beltsync-serve-watch")

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    def serve_forever(self) -> None:
        """Serve until :meth:`shutdown` (or KeyboardInterrupt)."""
        self._watcher.start()
        try:
            self.httpd.serve_forever(poll_interval=0.2)
        finally:
            self._stop.set()
            self.httpd.server_close()

    def shutdown(self) -> None:
        self._stop.set()
        self.httpd.shutdown()

    def current(self) -> tuple:
        with self._lock:
            return self.version, self.built

    def _watch(self) -> None:
        while not self._stop.wait(self._poll):
            self.check_files()

    def check_files(self) -> bool:
        """Rebuild if a watched file changed; whether it did."""
        now = _signature([entry[0] for entry in self._watched])
        if now == self._watched:
            return False
        built = self._build(self.version + 1)
        with self._lock:
            self.version += 1
            # a failed build keeps watching the files of the last good one as well
            files = list(dict.fromkeys(built.files + ([] if built.error is None else
                                                      [e[0] for e in self._watched])))
            self.built = built
            self._watched = _signature(files)
        self._tell(built.error or f"rebuilt the view (version {self.version})")
        return True


class _V6Server(ThreadingHTTPServer):
    address_family = socket.AF_INET6


def _handler(server: ViewServer):
    class Handler(BaseHTTPRequestHandler):
        server_version = "beltsync-serve"

        def log_message(self, format, *args):      # quiet: no line per request
            pass

        def _send(self, status: int, body: str, kind: str) -> None:
            data = body.encode("utf-8")
            self.send_response(status)
            self.send_header("Content-Type", f"{kind}; charset=utf-8")
            self.send_header("Content-Length", str(len(data)))
            self.send_header("Cache-Control", "no-store")
            self.send_header("X-Content-Type-Options", "nosniff")
            self.end_headers()
            if self.command != "HEAD":
                self.wfile.write(data)

        def _json(self, status: int, value) -> None:
            self._send(status, json.dumps(value, allow_nan=False), "application/json")

        def _refuse(self) -> bool:
            host = _host_of(self.headers.get("Host", ""))
            if is_local_host(host) and is_local_host(self.client_address[0]):
                return False
            self._send(HTTPStatus.FORBIDDEN, f"beltsync serve: refused: Host {host!r} is "
                       "not this computer (only 127.0.0.1, ::1 and localhost are "
                       "served)\n", "text/plain")
            return True

        def do_GET(self):
            if self._refuse():
                return
            url = urlsplit(self.path)
            version, built = server.current()
            if url.path in ("/", "/index.html"):
                self._send(HTTPStatus.OK, built.page, "text/html")
            elif url.path == "/status":
                self._json(HTTPStatus.OK, {"version": version, "error": built.error})
            elif url.path == "/signal":
                self._signal(built, parse_qs(url.query).get("name", []))
            else:
                self._send(HTTPStatus.NOT_FOUND, f"beltsync serve: no page {url.path!r} "
                           "(there are /, /status and /signal?name=NAME)\n", "text/plain")

        do_HEAD = do_GET

        def _signal(self, built: Built, names: list) -> None:
            if built.error is not None:
                self._json(HTTPStatus.CONFLICT, {"error": built.error})
            elif len(names) != 1:
                self._json(HTTPStatus.BAD_REQUEST,
                           {"error": "give one signal: /signal?name=NAME"})
            else:
                try:
                    self._json(HTTPStatus.OK, built.signal(names[0]))
                except KeyError as error:
                    self._json(HTTPStatus.NOT_FOUND, {"error": str(error.args[0])})

        def _not_allowed(self):
            if not self._refuse():
                self._send(HTTPStatus.METHOD_NOT_ALLOWED,
                           "beltsync serve: only GET is answered\n", "text/plain")

        do_POST = do_PUT = do_DELETE = do_PATCH = _not_allowed

    return Handler
