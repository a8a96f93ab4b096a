"""Scenes made from Python: :class:`SceneBuilder`."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _penumbra
from ._scene import Scene, apply_builder_op, warn_scene

Color = float | Sequence[float]

# The settings `SceneBuilder.settings` takes, and the type each value is converted to.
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
    "light_selection": str,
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


class SceneBuilder:
    """Makes a scene from Python: image size, camera, materials, spheres, triangle meshes from
    numpy arrays, lights and settings, then :meth:`build`.

    Example::

        b = penumbra.SceneBuilder()
        b.size(320, 240).camera(eye=(0, 0, 4), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
        red = b.material(diffuse=(1, 0, 0), specular=0.2, shininess=20)
        b.sphere((0, 0, 0), 1.0, material=red)
        b.mesh(vertices, faces, material=red)          # numpy (V, 3) and (F, 3)
        b.point_light((2, 2, 4), color=1.0).settings(spp=16, max_depth=5)
        scene = b.build()

    What the methods return: a method that creates something later calls refer to returns
    its index (:meth:`material`; :meth:`add_mesh` and :meth:`mesh`, the stored mesh's), and
    every other method, which sets state or adds an object nothing refers to, returns the
    builder, so that such calls chain. :meth:`build` returns the :class:`Scene`.

    Transforms are 4x4 affine matrices (row-major, acting on column vectors). Every call is
    recorded (arrays copied), so the built scene can be pickled and rebuilt on other machines.
    """

    def __init__(self) -> None:
        self._ops: list[tuple[str, tuple]] = []
        self._native = _penumbra.NativeBuilder()
        self._built = False

    def _do(self, op: str, *args: Any) -> Any:
        if self._built:
            raise RuntimeError("this builder has already built its scene")
        result = apply_builder_op(self._native, op, args)
        self._ops.append((op, args))
        return result

    def size(self, width: int, height: int) -> SceneBuilder:
        """Sets the image size in pixels."""
        self._do("size", int(width), int(height))
        return self

    def camera(self, eye: Sequence[float], at: Sequence[float], up: Sequence[float], fovy: float) -> SceneBuilder:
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

    def sphere(self, center: Sequence[float], radius: float, material: int = 0, transform: Any = None) -> SceneBuilder:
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

    def instance(self, mesh: int, material: int = 0, transform: Any = None) -> SceneBuilder:
        """Places stored mesh ``mesh`` under a 4x4 transform (the mesh is stored once however
        often it is placed)."""
        self._do("instance", int(mesh), int(material), _matrix(transform))
        return self

    def mesh(self, vertices: Any, faces: Any, material: int = 0, transform: Any = None, normals: Any = None) -> int:
        """A triangle mesh placed once: :meth:`add_mesh` then :meth:`instance`. Returns the
        stored mesh's index (for more instances)."""
        m = self.add_mesh(vertices, faces, normals)
        self.instance(m, material, transform)
        return m

    def point_light(
        self, position: Sequence[float], color: Color = 1.0, attenuation: Sequence[float] = (1.0, 0.0, 0.0)
    ) -> SceneBuilder:
        """A point light with OpenGL attenuation 1 / (c0 + c1 d + c2 d^2)."""
        self._do("point_light", _vec("position", position), _color("color", color), _vec("attenuation", attenuation))
        return self

    def directional_light(self, direction: Sequence[float], color: Color = 1.0) -> SceneBuilder:
        """A light at infinity; ``direction`` points toward the light."""
        self._do("directional_light", _vec("direction", direction), _color("color", color))
        return self

    def quad_light(
        self, corner: Sequence[float], edge_ab: Sequence[float], edge_ac: Sequence[float], radiance: Color = 1.0
    ) -> SceneBuilder:
        """A one-sided parallelogram area light."""
        self._do(
            "quad_light",
            _vec("corner", corner),
            _vec("edge_ab", edge_ab),
            _vec("edge_ac", edge_ac),
            _color("radiance", radiance),
        )
        return self

    def settings(self, **kwargs: Any) -> SceneBuilder:
        """Render settings by keyword: ``spp``, ``max_depth``, ``output``, ``gamma``,
        ``integrator``, ``light_samples``, ``light_stratify``, ``nee``, ``russian_roulette``,
        ``rr_depth`` (the first bounce Russian roulette may end, >= 1), ``importance_sampling``,
        ``light_selection`` (``"power"`` or ``"bvh"``), ``accel``, ``lazy_build``, ``shadow_cache``,
        ``adaptive_depth``, ``sampler``
        (``"stratified"`` or ``"sobol"``), ``filter`` (``"box"``, ``"tent"``, ``"gaussian"``,
        ``"mitchell"``), ``filter_radius`` (pixels, after ``filter``), ``lens``
        (``(aperture_radius, focus_distance)``), ``shutter`` (``(open, close)``), as the scene
        format's commands of those names."""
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
        warn_scene(self._native.advisories())
        native = self._native.build()
        self._built = True
        return Scene(native, ("builder", tuple(self._ops)))
