"""`penumbra.view(scene)`: the viewer served from Python in background threads. The page is
served with the token and refused without it, a notebook gets an IFrame that its own page
may frame, a scene built in Python says it has nothing to watch (on the page too), a loaded
file is watched and an edit of it reloads the page's scene, and closing stops the server.

The page's messages are read with a minimal WebSocket client written here (RFC 6455's
handshake and unmasked server frames), so that no WebSocket package is needed."""

from __future__ import annotations

import base64
import json
import os
import socket
import struct
import time
import urllib.error
import urllib.request
import warnings
from collections.abc import Callable
from pathlib import Path
from urllib.parse import urlsplit

import pytest

import penumbra
from helpers import spheres_text


def built_scene() -> penumbra.Scene:
    b = penumbra.SceneBuilder().size(24, 16).camera(eye=(0, 0, 4), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
    b.sphere((0, 0, 0), 1.0, material=b.material(diffuse=0.5))
    return b.point_light((1, 1, 4)).settings(spp=16).build()


def fetch(url: str) -> tuple[int, str, str]:
    """Status, Content-Security-Policy and body of a GET."""
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.headers.get("Content-Security-Policy", ""), r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, "", e.read().decode()


class Page:
    """A page's WebSocket to a viewer, reading its JSON messages (frames are skipped)."""

    def __init__(self, url: str):
        parts = urlsplit(url)
        self.sock = socket.create_connection((parts.hostname, parts.port), timeout=30)
        key = base64.b64encode(os.urandom(16)).decode()
        request = (
            f"GET /ws?{parts.query} HTTP/1.1\r\nHost: {parts.netloc}\r\n"
            f"Origin: http://{parts.netloc}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        )
        self.sock.sendall(request.encode())
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(1)
            assert chunk, f"closed during the handshake: {head!r}"
            head += chunk
        assert head.startswith(b"HTTP/1.1 101"), head

    def _exact(self, n: int) -> bytes:
        out = b""
        while len(out) < n:
            chunk = self.sock.recv(n - len(out))
            assert chunk, "the viewer closed the socket"
            out += chunk
        return out

    def message(self) -> dict | None:
        """The next text message as JSON; None for a binary frame or a control frame."""
        b0, b1 = self._exact(2)
        n = b1 & 0x7F
        if n == 126:
            (n,) = struct.unpack(">H", self._exact(2))
        elif n == 127:
            (n,) = struct.unpack(">Q", self._exact(8))
        payload = self._exact(n)
        opcode = b0 & 0x0F
        assert opcode != 8, f"closed by the viewer: {payload!r}"
        return json.loads(payload) if opcode == 1 else None

    def until(self, want: Callable[[dict], bool], seconds: float = 30) -> dict:
        """The first message that ``want`` accepts, within ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            m = self.message()
            if m is not None and want(m):
                return m
        raise AssertionError(f"no such message within {seconds} s")

    def close(self) -> None:
        self.sock.close()


def test_a_built_scene_is_served_with_its_token_and_says_it_watches_nothing() -> None:
    with pytest.warns(UserWarning, match="no file to watch"):
        viewer = penumbra.view(built_scene(), port=0, threads=1)
    try:
        url = viewer.url
        parts = urlsplit(url)
        assert parts.hostname == "127.0.0.1" and parts.query.startswith("token=")
        token = parts.query.removeprefix("token=")
        status, csp, body = fetch(url)
        assert status == 200
        assert f"viewer.js?token={token}" in body
        # A notebook's page (another loopback port) may frame it; nothing else may.
        assert "frame-ancestors 'self' http://localhost:* http://127.0.0.1:*" in csp
        assert fetch(f"http://{parts.netloc}/?token={'0' * len(token)}")[0] == 403
        assert fetch(f"http://{parts.netloc}/")[0] == 403
        html = viewer._repr_html_()
        assert html.startswith("<iframe ") and f'src="{url}"' in html
        assert not viewer.watching
        assert "serving" in repr(viewer)
        # The page says so too.
        page = Page(url)
        status = page.until(lambda m: m["type"] == "status")
        assert "no file to watch" in status["unwatched"] and status["watched"] == 0
        page.close()
    finally:
        viewer.close()
    viewer.close()  # a second close does nothing
    assert "closed" in repr(viewer)
    with pytest.raises(OSError), socket.create_connection((parts.hostname, parts.port), timeout=2):
        pass


def test_a_loaded_file_is_watched_and_bad_arguments_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "spheres.test"
    path.write_text(spheres_text(width=24, height=16, spp=16))
    scene = penumbra.load(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with penumbra.view(scene, threads=1) as viewer:
            assert viewer.watching
            assert fetch(viewer.url)[0] == 200
            page = Page(viewer.url)
            first = page.until(lambda m: m["type"] == "status")
            assert first["unwatched"] is None and first["watched"] == 1
            assert (first["full_width"], first["full_height"]) == (24, 16)
            # An edit of the file reloads the page's scene (another size, so it shows).
            path.write_text(spheres_text(width=20, height=12, spp=16))
            notice = page.until(lambda m: m["type"] == "notice")
            assert notice["message"] == "scene reloaded", notice
            page.until(lambda m: m["type"] == "status" and m["full_width"] == 20 and m["full_height"] == 12)
            page.close()
    # Text given under no file's name has nothing to watch.
    with pytest.warns(UserWarning), penumbra.view(penumbra.loads(path.read_text()), threads=1) as v:
        assert not v.watching
    for bad in (-1, 65536):
        with pytest.raises(ValueError, match="port"):
            penumbra.view(scene, port=bad)
    with pytest.raises(ValueError, match="at least 1"):
        penumbra.view(scene, spp=0)
    with pytest.raises(ValueError, match="host"):
        penumbra.view(scene, host="not an address")
    with pytest.raises(TypeError):
        penumbra.view("scene.test")  # type: ignore[arg-type]
