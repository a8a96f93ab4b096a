"""Built scenes: :class:`Scene`, reading ``.test`` files and text, and the recipes that let a
scene be pickled and rebuilt in another process."""

from __future__ import annotations

import hashlib
import os
import struct
import warnings
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from . import _penumbra

# A builder recipe's calls: the name of a `NativeBuilder` method and its arguments.
BuilderOps = Sequence[tuple[str, tuple]]


class SceneWarning(UserWarning):
    """A non-fatal problem in a scene file (an unknown command, a skipped triangle...)."""


def warn_scene(messages: Iterable[str]) -> None:
    """Issues each message as a :class:`SceneWarning`, attributed to the caller of the public
    function that called this one."""
    for message in messages:
        warnings.warn(message, SceneWarning, stacklevel=3)


class Scene:
    """A built, immutable scene.

    Made by :func:`load`, :func:`loads` or :meth:`SceneBuilder.build`. It keeps its *recipe*
    (the scene text, or the builder's calls) so that it can be pickled and rebuilt elsewhere,
    for instance on a Dask worker; :attr:`content_hash` identifies that recipe.
    """

    __slots__ = ("_native", "_recipe", "_hash")

    def __init__(self, native: _penumbra.NativeScene, recipe: tuple):
        self._native = native
        self._recipe = recipe
        self._hash: str | None = None

    @property
    def width(self) -> int:
        """Image width in pixels."""
        return self._native.width

    @property
    def height(self) -> int:
        """Image height in pixels."""
        return self._native.height

    @property
    def spp(self) -> int:
        """Samples per pixel the scene asks for (``render`` may override it)."""
        return self._native.spp

    @property
    def gamma(self) -> float:
        """The scene's output encoding exponent (for :func:`save_png`)."""
        return self._native.gamma

    @property
    def output(self) -> str:
        """The image file name the scene names (``output`` command)."""
        return self._native.output

    @property
    def content_hash(self) -> str:
        """SHA-256 of the scene's recipe: equal hashes mean the same scene."""
        if self._hash is None:
            self._hash = hashlib.sha256(_recipe_bytes(self._recipe)).hexdigest()
        return self._hash

    def info(self) -> dict:
        """Settings, the camera's kind (``"pinhole"``, ``"thin lens"`` or ``"orthographic"``),
        primitive and light counts, bounds."""
        return self._native.info()

    def __reduce__(self):
        return (scene_from_recipe, (self._recipe,))

    def __repr__(self) -> str:
        return f"<penumbra.Scene {self.width}x{self.height}, {self.spp} spp, {self.content_hash[:12]}>"


def native_scene(scene: Any) -> _penumbra.NativeScene:
    """The extension's scene inside a :class:`Scene`; ``TypeError`` for anything else."""
    if isinstance(scene, Scene):
        return scene._native
    raise TypeError(f"expected a penumbra.Scene, got {type(scene).__name__}")


def scene_recipe(scene: Scene) -> tuple:
    """What :func:`scene_from_recipe` rebuilds ``scene`` from: plain data, picklable."""
    return scene._recipe


def scene_from_recipe(recipe: tuple) -> Scene:
    """Rebuilds a scene from its recipe (what a pickled :class:`Scene` is loaded by)."""
    kind = recipe[0]
    if kind == "text":
        # A fifth item holds the settings that replaced the file's (see `load`).
        _, name, text, strict, *rest = recipe
        overrides = dict(rest[0]) if rest else {}
        native, _warnings = _penumbra.load_text(name, text, strict, **overrides)
        return Scene(native, recipe)
    if kind == "builder":
        return replay_builder(recipe[1])
    raise ValueError(f"unknown scene recipe kind {kind!r}")


def apply_builder_op(native: _penumbra.NativeBuilder, op: str, args: tuple) -> Any:
    """Makes one recorded builder call on ``native``; returns what the call returns."""
    return getattr(native, op)(*args)


def replay_builder(ops: BuilderOps) -> Scene:
    """Builds the scene of a builder's recorded calls, as :meth:`SceneBuilder.build` did."""
    native = _penumbra.NativeBuilder()
    for op, args in ops:
        apply_builder_op(native, op, args)
    return Scene(native.build(), ("builder", tuple(ops)))


def _recipe_bytes(recipe: tuple) -> bytes:
    """A canonical byte string of a recipe (for hashing)."""
    out = bytearray()

    def put(x: Any) -> None:
        if isinstance(x, np.ndarray):
            a = np.ascontiguousarray(x)
            out.extend(b"A" + a.dtype.str.encode() + repr(a.shape).encode() + b":")
            out.extend(a.tobytes())
        elif isinstance(x, (tuple, list)):
            out.extend(b"(" + str(len(x)).encode() + b":")
            for y in x:
                put(y)
            out.extend(b")")
        elif isinstance(x, dict):
            put(sorted(x.items()))
        elif isinstance(x, str):
            b = x.encode()
            out.extend(b"S" + str(len(b)).encode() + b":" + b)
        elif isinstance(x, float):
            out.extend(b"F" + struct.pack("<d", x))
        else:
            out.extend(b"R" + repr(x).encode() + b";")

    put(recipe)
    return bytes(out)


def load(
    path: str | os.PathLike,
    *,
    strict: bool = False,
    size: tuple[int, int] | None = None,
    integrator: str | None = None,
    maxdepth: int | None = None,
    envmap: str | os.PathLike | None = None,
    camera: int | str | None = None,
    gltf_scene: int | None = None,
) -> Scene:
    """Reads and builds a ``.test`` scene file, a glTF 2.0 file (``.gltf`` or ``.glb``: its
    default scene and first camera, as ``penumbra render`` reads it), or a bare ``.obj`` /
    ``.ply`` mesh framed as ``penumbra render`` frames it (a camera from the +Z side, a white
    sky where nothing emits, path traced at 640x480, 64 spp). Other extensions raise
    ``ValueError``.

    The keywords replace the file's own settings, as ``penumbra render``'s flags do:
    ``size=(width, height)``, ``integrator`` (a scene-file name such as ``"pathtracer"``),
    ``maxdepth`` (-1 for unlimited), ``envmap`` (an equirectangular ``.hdr`` or ``.exr``
    replacing the environment, as the ``envmap`` command with scale 1 and no rotation), and
    for glTF files ``camera`` (an index among the scene's cameras, or a name) and
    ``gltf_scene`` (an index). Other formats refuse ``camera`` and ``gltf_scene``.

    Mesh files it names are resolved relative to the file. Unknown commands are warnings
    (:class:`SceneWarning`), or errors with ``strict=True``. Raises :class:`SceneError` (a
    ``ValueError``) naming file, line and command for bad input, ``FileNotFoundError`` for a
    missing file.
    """
    path = os.path.abspath(os.fspath(path))
    overrides: dict[str, Any] = {}
    if size is not None:
        width, height = size
        overrides["size"] = (int(width), int(height))
    if integrator is not None:
        overrides["integrator"] = str(integrator)
    if maxdepth is not None:
        overrides["maxdepth"] = int(maxdepth)
    if envmap is not None:
        # Absolute, so that the scene rebuilds the same in a process started elsewhere.
        overrides["envmap"] = os.path.abspath(os.fspath(envmap))
    native, text, warns = _penumbra.load_file(path, strict, camera=camera, gltf_scene=gltf_scene, **overrides)
    warn_scene(warns)
    recipe: tuple = ("text", path, text, bool(strict))
    if overrides:
        recipe += (tuple(sorted(overrides.items())),)
    return Scene(native, recipe)


def loads(
    text: str, *, name: str = "<string>", strict: bool = False, base_dir: str | os.PathLike | None = None
) -> Scene:
    """Builds a scene from ``.test`` text.

    ``name`` labels error messages; mesh files the text names are resolved relative to
    ``base_dir`` (default: the current directory).
    """
    if base_dir is not None:
        name = os.path.join(os.path.abspath(os.fspath(base_dir)), os.path.basename(name) or "scene.test")
    elif name != "<string>" and not os.path.isabs(name):
        name = os.path.abspath(name)
    native, warns = _penumbra.load_text(name, text, strict)
    warn_scene(warns)
    return Scene(native, ("text", name, text, bool(strict)))
