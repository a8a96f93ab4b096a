"""The interactive viewer from Python: :func:`view` serves ``penumbra view``'s page for a
scene, in background threads, and a notebook shows it inline."""

from __future__ import annotations

import html
import os
import warnings
import webbrowser
from typing import Any

from . import _penumbra
from ._scene import Scene, apply_builder_op, scene_recipe


class Viewer:
    """A running viewer of a scene: :attr:`url` (with its token) opens it; :meth:`close`
    stops it (so does leaving a ``with`` block). In a notebook it shows inline."""

    __slots__ = ("_native",)

    def __init__(self, native: _penumbra.NativeViewer):
        self._native = native

    @property
    def url(self) -> str:
        """The page's address, token included (anyone with it can use the viewer)."""
        return self._native.url

    @property
    def watching(self) -> bool:
        """Whether the scene's files are watched (a scene loaded from a file)."""
        return self._native.watching

    def close(self) -> None:
        """Stops rendering and serving; closing twice does nothing."""
        self._native.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _repr_html_(self) -> str:
        # An IFrame, as IPython.display.IFrame writes it, without depending on IPython.
        url = html.escape(self.url, quote=True)
        return f'<iframe src="{url}" width="100%" height="560" style="border:0" allowfullscreen></iframe>'

    def __repr__(self) -> str:
        state = "serving" if self._native.serving else "closed"
        return f"<penumbra.Viewer {state} at {self.url}>"


def view(
    scene: Scene,
    *,
    port: int = 0,
    open: bool = False,  # noqa: A002 - the CLI's flag name
    host: str = "127.0.0.1",
    threads: int | None = None,
    spp: int | None = None,
    output: str | os.PathLike | None = None,
    device: str = "cpu",
) -> Viewer:
    """Serves the interactive viewer of ``scene`` (docs/viewer.md) and returns it.

    The page renders progressively in background threads until :meth:`Viewer.close`. A scene
    loaded with :func:`load` is read again from its file and watched: saving it, or a file it
    reads, reloads the page's scene. A scene built in Python, or made from text, has no file
    to watch: a :class:`UserWarning` and the page say so. ``port=0`` takes a free port;
    ``open=True`` starts the system browser; ``host`` other than a loopback address lets
    other machines reach it (with the token). Saves go to ``output`` (its extension picks
    the format), else to the working directory. ``device`` is ``"cpu"``, ``"gpu"`` (the GPU
    backend, docs/gpu.md, with the scene uploaded once for every camera; what it lacks is a
    :class:`ValueError`) or ``"auto"`` (a hardware GPU where the scene allows it, else the
    CPU after a :class:`RuntimeWarning`), as for :func:`render`.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"expected a penumbra.Scene, got {type(scene).__name__}")
    port = int(port)
    if not 0 <= port <= 65535:
        raise ValueError(f"port={port}: give 0 (any free port) to 65535")
    serving: dict[str, Any] = {
        "host": host,
        "port": port,
        "threads": threads,
        "spp": spp,
        "device": device,
    }
    if output is not None:
        serving["output"] = os.fspath(output)
    recipe = scene_recipe(scene)
    if recipe[0] == "text":
        _, name, text, strict, *rest = recipe
        overrides = dict(rest[0]) if rest else {}
        if _read_from(name, text):
            native = _penumbra.view_file(name, text, strict, **overrides, **serving)
        else:
            native = _penumbra.view_text(name, text, strict, **overrides, **serving)
    elif recipe[0] == "builder":
        builder = _penumbra.NativeBuilder()
        for op, args in recipe[1]:
            apply_builder_op(builder, op, args)
        native = _penumbra.view_builder(builder, **serving)
    else:
        raise ValueError(f"unknown scene recipe kind {recipe[0]!r}")
    viewer = Viewer(native)
    if not viewer.watching:
        warnings.warn(
            "penumbra.view: a scene built in Python has no file to watch; edits are not reloaded",
            UserWarning,
            stacklevel=2,
        )
    if open:
        webbrowser.open(viewer.url)
    return viewer


def _read_from(name: str, text: str) -> bool:
    """Whether the recipe's text is the scene file ``name`` as :func:`load` read it: a file
    of another format (whose recipe text places it), or a ``.test`` file holding that text
    (not text given to :func:`loads` under a file's name)."""
    if not os.path.isfile(name):
        return False
    if not name.lower().endswith(".test"):
        return True
    try:
        with open(name, encoding="utf-8", errors="replace", newline="") as f:
            return f.read() == text
    except OSError:
        return False
