"""penumbra: a ray tracer, from Python.

Load or build a scene, render it to a numpy array, save it::

    import penumbra
    scene = penumbra.load("scenes/classic.test")
    image = penumbra.render(scene, spp=16)          # float32 (height, width, 3), linear
    penumbra.save_png(image, "classic.png", gamma=scene.gamma)

Ray queries against a triangle mesh, in the style of embreex and trimesh::

    mesh = penumbra.TriangleMesh(vertices, faces)
    hits = mesh.intersect(origins, directions)      # hits.t, hits.prim, hits.uv, hits.normal
    blocked = mesh.occluded(origins, directions)    # bool (N,)

Rendering on a Dask cluster, bit-identical to the local render: :mod:`penumbra.distributed`.
"""

from __future__ import annotations

import hashlib
import os
import struct
import warnings as _warnings
from typing import Any, Iterable, Sequence, Union

import numpy as np

from . import _penumbra
from ._penumbra import (
    DEFAULT_MAX_MEMORY,
    PASS_SAMPLES,
    Accumulator,
    Hits,
    SceneError,
    TriangleMesh,
    __version__,
)

__all__ = [
    "DEFAULT_MAX_MEMORY",
    "PASS_SAMPLES",
    "Accumulator",
    "Hits",
    "Scene",
    "SceneBuilder",
    "SceneError",
    "SceneWarning",
    "TriangleMesh",
    "load",
    "loads",
    "passes",
    "render",
    "render_tile_sums",
    "save_exr",
    "save_png",
    "__version__",
]

Color = Union[float, Sequence[float]]


class SceneWarning(UserWarning):
    """A non-fatal problem in a scene file (an unknown command, a skipped triangle...)."""


def _warn(messages: Iterable[str]) -> None:
    for m in messages:
        _warnings.warn(m, SceneWarning, stacklevel=3)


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
        """Settings, primitive and light counts, bounds."""
        return self._native.info()

    def __reduce__(self):
        return (_from_recipe, (self._recipe,))

    def __repr__(self) -> str:
        return f"<penumbra.Scene {self.width}x{self.height}, {self.spp} spp, {self.content_hash[:12]}>"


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


def _from_recipe(recipe: tuple) -> Scene:
    """Rebuilds a scene from its recipe (used by pickle)."""
    kind = recipe[0]
    if kind == "text":
        _, name, text, strict = recipe
        native, _w = _penumbra.load_text(name, text, strict)
        return Scene(native, recipe)
    if kind == "builder":
        return _replay(recipe[1])
    raise ValueError(f"unknown scene recipe kind {kind!r}")


def load(path: Union[str, os.PathLike], strict: bool = False) -> Scene:
    """Reads and builds a ``.test`` scene file.

    Mesh files it names are resolved relative to the file. Unknown commands are warnings
    (:class:`SceneWarning`), or errors with ``strict=True``. Raises :class:`SceneError` (a
    ``ValueError``) naming file, line and command for bad input, ``FileNotFoundError`` for a
    missing file.
    """
    path = os.path.abspath(os.fspath(path))
    native, text, warns = _penumbra.load_file(path, strict)
    _warn(warns)
    return Scene(native, ("text", path, text, bool(strict)))


def loads(text: str, name: str = "<string>", strict: bool = False, base_dir: Union[str, os.PathLike, None] = None) -> Scene:
    """Builds a scene from ``.test`` text.

    ``name`` labels error messages; mesh files the text names are resolved relative to
    ``base_dir`` (default: the current directory).
    """
    if base_dir is not None:
        name = os.path.join(os.path.abspath(os.fspath(base_dir)), os.path.basename(name) or "scene.test")
    elif name != "<string>" and not os.path.isabs(name):
        name = os.path.abspath(name)
    native, warns = _penumbra.load_text(name, text, strict)
    _warn(warns)
    return Scene(native, ("text", name, text, bool(strict)))


def _color(name: str, c: Color) -> tuple:
    if isinstance(c, (int, float)):
        return (float(c),) * 3
    t = tuple(float(x) for x in c)
    if len(t) != 3:
        raise ValueError(f"{name} must be a number or 3 numbers, got {len(t)}")
    return t


def _vec(name: str, v: Sequence[float]) -> tuple:
    t = tuple(float(x) for x in v)
    if len(t) != 3:
        raise ValueError(f"{name} must be 3 numbers, got {len(t)}")
    return t


def _matrix(m: Any) -> Any:
    if m is None:
        return None
    return np.array(m, dtype=np.float64, copy=True)


_SETTINGS = {
    "spp": int,
    "max_depth": int,
    "output": str,
    "gamma": float,
    "integrator": str,
    "light_samples": int,
    "light_stratify": bool,
    "nee": str,
    "russian_roulette": bool,
    "rr_depth": int,
    "importance_sampling": str,
    "accel": str,
    "lazy_build": bool,
    "shadow_cache": bool,
    "adaptive_depth": float,
    "sampler": str,
    "filter": str,
    "filter_radius": float,
    "lens": tuple,
    "shutter": tuple,
}


class SceneBuilder:
    """Makes a scene from Python: image size, camera, materials, spheres, triangle meshes from
    numpy arrays, lights and settings, then :meth:`build`.

    Example::

        b = penumbra.SceneBuilder()
        b.size(320, 240)
        b.camera(eye=(0, 0, 4), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
        red = b.material(diffuse=(1, 0, 0), specular=0.2, shininess=20)
        b.sphere((0, 0, 0), 1.0, material=red)
        b.mesh(vertices, faces, material=red)          # numpy (V, 3) and (F, 3)
        b.point_light((2, 2, 4), color=1.0)
        b.settings(spp=16, max_depth=5)
        scene = b.build()

    Transforms are 4x4 affine matrices (row-major, acting on column vectors). Every call is
    recorded (arrays copied), so the built scene can be pickled and rebuilt on other machines.
    """

    def __init__(self) -> None:
        self._ops: list[tuple[str, tuple]] = []
        self._native = _penumbra.NativeBuilder()
        self._materials = 0
        self._meshes = 0
        self._built = False

    def _do(self, op: str, *args: Any) -> Any:
        if self._built:
            raise RuntimeError("this builder has already built its scene")
        result = _apply(self._native, op, args)
        self._ops.append((op, args))
        return result

    def size(self, width: int, height: int) -> "SceneBuilder":
        """Sets the image size in pixels."""
        self._do("size", int(width), int(height))
        return self

    def camera(self, eye: Sequence[float], at: Sequence[float], up: Sequence[float], fovy: float) -> "SceneBuilder":
        """A pinhole camera at ``eye`` looking at ``at``; ``fovy`` is the vertical field of view
        in degrees."""
        self._do("camera", _vec("eye", eye), _vec("at", at), _vec("up", up), float(fovy))
        return self

    def material(
        self,
        diffuse: Color = 0.0,
        specular: Color = 0.0,
        shininess: float = 1.0,
        emission: Color = 0.0,
        ambient: Color = 0.2,
        brdf: str = "phong",
        roughness: float = 1.0,
        ior: float = 1.5,
        transmission: Color = 0.0,
    ) -> int:
        """Registers a material (the course's lighting model; colours are a number or RGB) and
        returns its index for the shape calls. A nonzero ``transmission`` makes a dielectric of
        index of refraction ``ior`` (the ``transmission`` and ``ior`` commands)."""
        return self._do(
            "material",
            _color("ambient", ambient),
            _color("diffuse", diffuse),
            _color("specular", specular),
            float(shininess),
            _color("emission", emission),
            str(brdf),
            float(roughness),
            float(ior),
            _color("transmission", transmission),
        )

    def sphere(self, center: Sequence[float], radius: float, material: int = 0, transform: Any = None) -> "SceneBuilder":
        """A sphere, optionally under a 4x4 transform (an ellipsoid if it does not scale
        uniformly)."""
        self._do("sphere", _vec("center", center), float(radius), int(material), _matrix(transform))
        return self

    def add_mesh(self, vertices: Any, faces: Any, normals: Any = None, name: str = "mesh") -> int:
        """Stores a triangle mesh (float (V, 3) vertices, integer (F, 3) faces, optional
        per-vertex normals (V, 3)) to be placed by :meth:`instance`; returns its index."""
        v = np.array(vertices, copy=True)
        f = np.array(faces, copy=True)
        n = None if normals is None else np.array(normals, copy=True)
        return self._do("add_mesh", v, f, n, str(name))

    def instance(self, mesh: int, material: int = 0, transform: Any = None) -> "SceneBuilder":
        """Places stored mesh ``mesh`` under a 4x4 transform (the mesh is stored once however
        often it is placed)."""
        self._do("instance", int(mesh), int(material), _matrix(transform))
        return self

    def mesh(self, vertices: Any, faces: Any, material: int = 0, transform: Any = None, normals: Any = None) -> int:
        """A triangle mesh placed once: :meth:`add_mesh` then :meth:`instance`. Returns the mesh
        index (for more instances)."""
        m = self.add_mesh(vertices, faces, normals)
        self.instance(m, material, transform)
        return m

    def point_light(self, position: Sequence[float], color: Color = 1.0, attenuation: Sequence[float] = (1.0, 0.0, 0.0)) -> "SceneBuilder":
        """A point light with OpenGL attenuation 1 / (c0 + c1 d + c2 d^2)."""
        self._do("point_light", _vec("position", position), _color("color", color), _vec("attenuation", attenuation))
        return self

    def directional_light(self, direction: Sequence[float], color: Color = 1.0) -> "SceneBuilder":
        """A light at infinity; ``direction`` points toward the light."""
        self._do("directional_light", _vec("direction", direction), _color("color", color))
        return self

    def quad_light(self, corner: Sequence[float], edge_ab: Sequence[float], edge_ac: Sequence[float], radiance: Color = 1.0) -> "SceneBuilder":
        """A one-sided parallelogram area light."""
        self._do(
            "quad_light", _vec("corner", corner), _vec("edge_ab", edge_ab), _vec("edge_ac", edge_ac), _color("radiance", radiance)
        )
        return self

    def settings(self, **kwargs: Any) -> "SceneBuilder":
        """Render settings by keyword: ``spp``, ``max_depth``, ``output``, ``gamma``,
        ``integrator``, ``light_samples``, ``light_stratify``, ``nee``, ``russian_roulette``,
        ``rr_depth`` (the first bounce Russian roulette may end, >= 1), ``importance_sampling``, ``accel``, ``lazy_build``, ``shadow_cache``,
        ``adaptive_depth``, ``sampler`` (``"stratified"`` or ``"sobol"``), ``filter`` (``"box"``,
        ``"tent"``, ``"gaussian"``, ``"mitchell"``), ``filter_radius`` (pixels, after
        ``filter``), ``lens`` (``(aperture_radius, focus_distance)``), ``shutter``
        (``(open, close)``), as the scene format's commands of those names."""
        for k, v in kwargs.items():
            if k not in _SETTINGS:
                raise TypeError(f"unknown setting {k!r} (known: {', '.join(_SETTINGS)})")
            want = _SETTINGS[k]
            if want is bool and not isinstance(v, (bool, np.bool_)):
                raise TypeError(f"setting {k} must be a bool, got {type(v).__name__}")
            self._do("setting", k, want(v))
        return self

    def build(self) -> Scene:
        """Builds the scene (acceleration structures included). The builder is spent.

        Warns (:class:`SceneWarning`) where the settings leave part of the content out, as
        :func:`load` does: ``analyticdirect`` with emissive spheres under a non-uniform
        scale, which it cannot integrate."""
        if self._built:
            raise RuntimeError("this builder has already built its scene")
        _warn(self._native.advisories())
        native = self._native.build()
        self._built = True
        return Scene(native, ("builder", tuple(self._ops)))


def _apply(native: _penumbra.NativeBuilder, op: str, args: tuple) -> Any:
    return getattr(native, op)(*args)


def _replay(ops: Sequence[tuple[str, tuple]]) -> Scene:
    native = _penumbra.NativeBuilder()
    for op, args in ops:
        _apply(native, op, args)
    return Scene(native.build(), ("builder", tuple(ops)))


def _native(scene: Any) -> _penumbra.NativeScene:
    if isinstance(scene, Scene):
        return scene._native
    raise TypeError(f"expected a penumbra.Scene, got {type(scene).__name__}")


def render(
    scene: Scene,
    spp: int | None = None,
    seed: int = 0,
    threads: int | None = None,
    progress: bool = True,
    max_memory: int | None = DEFAULT_MAX_MEMORY,
) -> np.ndarray:
    """Renders ``scene``: float32 (height, width, 3) linear radiance.

    ``spp`` overrides the scene's samples per pixel; ``seed`` picks the sample pattern;
    ``threads`` defaults to all cores (the image does not depend on it). A progress bar is
    drawn on stderr when it is a terminal and ``progress`` is true. The GIL is released while
    rendering; Ctrl-C stops the render within a tile and raises ``KeyboardInterrupt``.

    An image whose render buffers (48 bytes a pixel) would take more than ``max_memory`` bytes
    (default :data:`DEFAULT_MAX_MEMORY`, 4 GiB; ``None`` for no limit) raises ``ValueError``
    before anything is allocated, naming the scene's ``size`` line when it came from a file.
    """
    limit = None if max_memory is None else int(max_memory)
    if limit is not None and limit < 0:
        raise ValueError(f"max_memory must be a number of bytes (or None for no limit), got {max_memory!r}")
    return _penumbra.render(_native(scene), spp, int(seed), threads, bool(progress), limit)


def passes(spp: int) -> list[tuple[int, int]]:
    """The canonical passes (start, end) of a render of ``spp`` samples per pixel."""
    return _penumbra.passes(int(spp))


def render_tile_sums(
    scene: Scene, x0: int, y0: int, x1: int, y1: int, sample_start: int, sample_end: int, spp: int, seed: int = 0, threads: int | None = None
) -> tuple[np.ndarray, int]:
    """Per-pass sums of the samples [sample_start, sample_end) of the tile [x0, x1) x [y0, y1):
    float64 (passes, y1 - y0, x1 - x0, 3), and the rays traced. The range must be whole
    canonical passes (:func:`passes`). Add them with :class:`Accumulator` pass by pass, in
    order, to reproduce :func:`render` bit for bit."""
    return _penumbra.render_tile_sums(_native(scene), x0, y0, x1, y1, sample_start, sample_end, spp, seed, threads)


def save_png(image: np.ndarray, path: Union[str, os.PathLike], gamma: float = 1.0) -> None:
    """Writes float (height, width, 3) linear radiance as 8-bit PNG: encoded as c^(1/gamma),
    clamped to [0, 1], rounded, exactly as the ``penumbra`` CLI does. Atomic: the file is
    written under a temporary name, flushed and renamed."""
    _penumbra.save_png(image, os.fspath(path), float(gamma))


def save_exr(image: np.ndarray, path: Union[str, os.PathLike]) -> None:
    """Writes float (height, width, 3) linear radiance as an OpenEXR file (32-bit float B, G, R
    scanlines, no compression, values as they are: no gamma, no clamping), by the library's
    writer, as the ``penumbra`` CLI does. Atomic, as :func:`save_png`."""
    _penumbra.save_exr(image, os.fspath(path))


def __getattr__(name: str) -> Any:
    # `penumbra.distributed` imports dask: loaded on first use only.
    if name == "distributed":
        import importlib

        return importlib.import_module(".distributed", __name__)
    raise AttributeError(f"module 'penumbra' has no attribute {name!r}")
