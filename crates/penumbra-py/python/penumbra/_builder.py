"""Scenes made from Python: :class:`SceneBuilder`."""

from __future__ import annotations

import os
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
    "mipmap": bool,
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


def _pair(name: str, v: float | Sequence[float]) -> tuple:
    if isinstance(v, (int, float)):
        return (float(v),) * 2
    t = tuple(float(x) for x in v)
    if len(t) != 2:
        raise ValueError(f"{name} must be a number or 2 numbers, got {len(t)}")
    return t


def _corners(name: str, a: Any, columns: int) -> tuple | None:
    """Three rows of ``columns`` numbers as a tuple of tuples (``None`` stays ``None``)."""
    if a is None:
        return None
    m = np.asarray(a, dtype=np.float64)
    if m.shape != (3, columns):
        raise ValueError(f"{name} must have shape (3, {columns}), got {m.shape}")
    return tuple(tuple(float(x) for x in row) for row in m)


def _texture_index(name: str, t: Any) -> int:
    if isinstance(t, (bool, np.bool_)) or not isinstance(t, (int, np.integer)):
        raise TypeError(f"{name} must be a texture index (from texture() or checkerboard()), got {type(t).__name__}")
    if t < 0:
        raise ValueError(f"{name} must be a texture index, got {t}")
    return int(t)


def _array(a: Any) -> Any:
    return None if a is None else np.array(a, copy=True)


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
        wood = b.texture("wood.png")                    # sRGB, repeating
        floor = b.material(diffuse_map=wood, brdf="pbr", roughness=0.6)
        b.mesh(vertices, faces, material=floor, uvs=uvs)  # uvs (V, 2)
        b.environment("sky.hdr", scale=1.5)
        b.point_light((2, 2, 4), color=1.0).settings(spp=16, max_depth=5)
        scene = b.build()

    What the methods return: a method that creates something later calls refer to returns
    its index (:meth:`material`, :meth:`texture`, :meth:`checkerboard`; :meth:`add_mesh` and
    :meth:`mesh`, the stored mesh's), and
    every other method, which sets state or adds an object nothing refers to, returns the
    builder, so that such calls chain. :meth:`build` returns the :class:`Scene`.

    Transforms are 4x4 affine matrices (row-major, acting on column vectors). Every call is
    recorded (arrays copied), so the built scene can be pickled and rebuilt on other machines.
    Texture and environment files are recorded by absolute path, not content: a machine that
    rebuilds the scene needs them at the same path, and :attr:`Scene.content_hash` does not
    change when a file does.

    The settings and their meanings are the ``.test`` format's (docs/scene-format.md): each
    method's docstring names the commands it stands for.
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

    def orthographic_camera(
        self, eye: Sequence[float], at: Sequence[float], up: Sequence[float], height: float
    ) -> SceneBuilder:
        """An orthographic camera (the ``orthocamera`` command): parallel rays along
        ``at - eye`` from the plane through ``eye`` perpendicular to them, over a view
        ``height`` world units high (its width follows from the image's aspect ratio). It
        replaces any camera set before; a thin lens (``lens`` of :meth:`settings` with a radius
        above 0) is refused when the scene is built. Bad parameters raise
        :class:`SceneError` here."""
        self._do("orthographic_camera", _vec("eye", eye), _vec("at", at), _vec("up", up), float(height))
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
        metallic: float = 0.0,
        opacity: float = 1.0,
        *,
        diffuse_map: int | None = None,
        specular_map: int | None = None,
        roughness_map: int | None = None,
        roughness_channel: str = "r",
        metallic_map: int | None = None,
        metallic_channel: str = "r",
        shininess_map: int | None = None,
        shininess_channel: str = "r",
        transmission_map: int | None = None,
        transmission_channel: str = "r",
        emission_map: int | None = None,
        alpha_map: int | None = None,
        alpha_mode: str | None = None,
        alpha_cutoff: float = 0.5,
        normal_map: int | None = None,
        bump_map: int | None = None,
        bump_scale: float = 1.0,
    ) -> int:
        """Registers a material (the course's lighting model; colours are a number or RGB) and
        returns its index for the shape calls. A nonzero ``transmission`` makes a dielectric of
        index of refraction ``ior`` (the ``transmission`` and ``ior`` commands).

        ``brdf`` is ``"phong"``, ``"ggx"`` or ``"pbr"`` (glTF's metallic-roughness model:
        ``diffuse`` is the base colour, ``roughness`` the perceptual roughness, ``metallic``
        in [0, 1] the metalness; the ``brdf`` and ``metallic`` commands).

        The ``*_map`` arguments bind a texture (an index from :meth:`texture` or
        :meth:`checkerboard`) that replaces the constant where the surface has texture
        coordinates, as ``diffusemap``, ``specularmap``, ``roughnessmap``, ``metallicmap``,
        ``shininessmap``, ``transmissionmap``, ``emissionmap``, ``alphamap``, ``normalmap``
        and ``bumpmap`` do: ``diffuse_map`` (the base colour under ``"pbr"``),
        ``specular_map`` and ``emission_map`` read colour; ``roughness_map``,
        ``metallic_map``, ``shininess_map`` and ``transmission_map`` one channel (``"r"``,
        ``"g"``, ``"b"`` or ``"a"``: ``roughness_channel``, ``metallic_channel``,
        ``shininess_channel``, ``transmission_channel``); ``shininess_map`` scales the Phong
        exponent (``shininess`` times the texel), ``transmission_map`` is ``"pbr"``'s
        transmission for all colours, replacing ``transmission``; ``normal_map`` is a
        tangent-space normal map (OpenGL convention; declare it ``color_space="linear"``);
        ``bump_map`` a height map tilting the normal by ``bump_scale`` times its change.

        Opacity is ``opacity`` (in [0, 1]) times ``alpha_map`` (its alpha channel where the
        texture has one, else red). ``alpha_mode="mask"`` makes a cut-out: a hole below
        ``alpha_cutoff`` (in [0, 1]), opaque at or above it (``alphamap NAME CUTOFF``);
        ``"blend"`` lets rays pass with probability 1 - opacity (stochastic transparency,
        ``alphamap NAME blend``, MTL ``d``). The default is ``"mask"`` with an ``alpha_map``
        (as ``alphamap NAME``) and ``"blend"`` without one (a constant ``opacity``).
        """
        if alpha_mode is None:
            alpha_mode = "mask" if alpha_map is not None else "blend"
        maps = []
        for slot, texture, channel in (
            ("diffuse", diffuse_map, ""),
            ("specular", specular_map, ""),
            ("roughness", roughness_map, str(roughness_channel)),
            ("metallic", metallic_map, str(metallic_channel)),
            ("shininess", shininess_map, str(shininess_channel)),
            ("transmission", transmission_map, str(transmission_channel)),
            ("emission", emission_map, ""),
            ("alpha", alpha_map, ""),
            ("normal", normal_map, ""),
            ("bump", bump_map, ""),
        ):
            if texture is not None:
                maps.append((slot, _texture_index(f"{slot}_map", texture), channel))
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
            float(metallic),
            float(opacity),
            maps,
            str(alpha_mode),
            float(alpha_cutoff),
            float(bump_scale),
        )

    def texture(
        self,
        path: str | os.PathLike,
        color_space: str = "srgb",
        wrap: str = "repeat",
        scale: float | Sequence[float] = 1.0,
        offset: float | Sequence[float] = 0.0,
    ) -> int:
        """Declares an image texture (PNG, JPEG or TGA; the ``texture`` command) and returns its
        index for :meth:`material`'s ``*_map`` arguments.

        ``color_space`` is ``"srgb"`` (colours: the sRGB curve is decoded) or ``"linear"``
        (data: roughness, metallic, normal, alpha, height); ``wrap`` is ``"repeat"``,
        ``"mirror"`` or ``"clamp"``. The image is looked up at ``uv * scale + offset`` (MTL's
        ``-s`` and ``-o``); uv (0, 0) is its bottom-left corner. A file used by several
        textures is decoded once. A missing file raises ``FileNotFoundError`` and one that
        cannot be decoded ``OSError`` (where a ``.test`` file only warns of a missing one)."""
        path = os.path.abspath(os.fspath(path))
        return self._do(
            "image_texture", path, str(color_space), str(wrap), _pair("scale", scale), _pair("offset", offset)
        )

    def checkerboard(self, even: Color, odd: Color, checks: float | Sequence[float] = 8.0) -> int:
        """Declares a procedural checkerboard texture of ``checks`` (u, v) checks over the unit
        square, colours ``even`` and ``odd`` (the ``checkerboard`` command); returns its
        index."""
        return self._do("checkerboard", _color("even", even), _color("odd", odd), _pair("checks", checks))

    def sphere(
        self,
        center: Sequence[float],
        radius: float,
        material: int = 0,
        transform: Any = None,
        ymin: float | None = None,
        ymax: float | None = None,
        phimax: float | None = None,
    ) -> SceneBuilder:
        """A sphere, optionally under a 4x4 transform (an ellipsoid if it does not scale
        uniformly). Its texture coordinates are its natural parameterisation (u around +Y,
        v = 1 at the north pole), as in the scene format.

        ``ymin``, ``ymax`` (heights relative to the centre) and ``phimax`` (degrees about +y)
        clip it to a partial sphere, pbrt-v4's ``zmin``, ``zmax`` and ``phimax`` about +y (the
        ``sphere x y z r ymin ymax [phimax]`` command), with pbrt's uv; clips that keep
        nothing raise ``ValueError``."""
        if ymin is None and ymax is None and phimax is None:
            self._do("sphere", _vec("center", center), float(radius), int(material), _matrix(transform))
            return self
        r = float(radius)
        lo = -r if ymin is None else float(ymin)
        hi = r if ymax is None else float(ymax)
        phi = 360.0 if phimax is None else float(phimax)
        self._do("partial_sphere", _vec("center", center), r, lo, hi, phi, int(material), _matrix(transform))
        return self

    def cylinder(
        self,
        base: Sequence[float],
        radius: float,
        height: float,
        material: int = 0,
        transform: Any = None,
        open: bool = False,
    ) -> SceneBuilder:
        """A cylinder along +y from the centre ``base`` of its base, capped at both ends unless
        ``open``, optionally under a 4x4 transform (the ``cylinder`` command)."""
        self._do(
            "round_solid",
            "cylinder",
            _vec("base", base),
            float(radius),
            float(height),
            bool(open),
            int(material),
            _matrix(transform),
        )
        return self

    def cone(
        self,
        base: Sequence[float],
        radius: float,
        height: float,
        material: int = 0,
        transform: Any = None,
        open: bool = False,
    ) -> SceneBuilder:
        """A cone with its base disk about ``base`` and its apex ``height`` above on +y, the
        base closed unless ``open``, optionally under a 4x4 transform (the ``cone``
        command)."""
        self._do(
            "round_solid",
            "cone",
            _vec("base", base),
            float(radius),
            float(height),
            bool(open),
            int(material),
            _matrix(transform),
        )
        return self

    def box(self, min: Sequence[float], max: Sequence[float], material: int = 0, transform: Any = None) -> SceneBuilder:
        """The box between corners ``min`` and ``max``, optionally under a 4x4 transform (the
        ``box`` command)."""
        self._do("cuboid", _vec("min", min), _vec("max", max), int(material), _matrix(transform))
        return self

    def disk(
        self,
        center: Sequence[float],
        normal: Sequence[float],
        radius: float,
        material: int = 0,
        transform: Any = None,
    ) -> SceneBuilder:
        """A disk about ``center`` facing ``normal`` (its front, the side it emits to),
        optionally under a 4x4 transform (the ``disk`` command)."""
        self._do(
            "disk",
            _vec("center", center),
            _vec("normal", normal),
            float(radius),
            int(material),
            _matrix(transform),
        )
        return self

    def polygon(self, vertices: Any, material: int = 0, transform: Any = None) -> SceneBuilder:
        """A planar polygon over ``vertices`` (V, 3) in order (counter-clockwise is front),
        convex or not; it must be simple, planar and have area, else ``ValueError`` says why
        (the ``polygon`` command)."""
        v = [_vec("vertices", p) for p in np.asarray(vertices, dtype=float).reshape(-1, 3)]
        self._do("polygon", v, int(material), _matrix(transform))
        return self

    def add_mesh(
        self,
        vertices: Any,
        faces: Any,
        normals: Any = None,
        name: str = "mesh",
        uvs: Any = None,
        uv_indices: Any = None,
    ) -> int:
        """Stores a triangle mesh (float (V, 3) vertices, integer (F, 3) faces, optional
        per-vertex normals (V, 3)) to be placed by :meth:`instance`; returns its index.

        Texture coordinates: ``uvs`` float (T, 2), one per vertex (T = V), or indexed per face
        corner by integer (F, 3) ``uv_indices`` (as OBJ's ``vt`` are)."""
        v = np.array(vertices, copy=True)
        f = np.array(faces, copy=True)
        return self._do("add_mesh", v, f, _array(normals), str(name), _array(uvs), _array(uv_indices))

    def instance(self, mesh: int, material: int = 0, transform: Any = None) -> SceneBuilder:
        """Places stored mesh ``mesh`` under a 4x4 transform (the mesh is stored once however
        often it is placed)."""
        self._do("instance", int(mesh), int(material), _matrix(transform))
        return self

    def mesh(
        self,
        vertices: Any,
        faces: Any,
        material: int = 0,
        transform: Any = None,
        normals: Any = None,
        uvs: Any = None,
        uv_indices: Any = None,
    ) -> int:
        """A triangle mesh placed once: :meth:`add_mesh` then :meth:`instance`. Returns the
        stored mesh's index (for more instances)."""
        m = self.add_mesh(vertices, faces, normals, uvs=uvs, uv_indices=uv_indices)
        self.instance(m, material, transform)
        return m

    def triangle(self, vertices: Any, material: int = 0, normals: Any = None, uvs: Any = None) -> SceneBuilder:
        """One world-space triangle: ``vertices`` (3, 3), optional per-corner ``normals``
        (3, 3) and texture coordinates ``uvs`` (3, 2) (the ``tri``, ``trinormal`` and
        ``tritex`` commands). A degenerate (zero-area) triangle is skipped, as they are."""
        self._do(
            "triangle",
            _corners("vertices", vertices, 3),
            int(material),
            _corners("normals", normals, 3),
            _corners("uvs", uvs, 2),
        )
        return self

    def point_light(
        self, position: Sequence[float], color: Color = 1.0, attenuation: Sequence[float] = (1.0, 0.0, 0.0)
    ) -> SceneBuilder:
        """A point light with OpenGL attenuation 1 / (c0 + c1 d + c2 d^2)."""
        self._do("point_light", _vec("position", position), _color("color", color), _vec("attenuation", attenuation))
        return self

    def spot_light(
        self,
        position: Sequence[float],
        direction: Sequence[float],
        color: Color = 1.0,
        inner_degrees: float = 0.0,
        outer_degrees: float = 45.0,
    ) -> SceneBuilder:
        """A spot light at ``position`` shining along ``direction`` (the ``spot`` command):
        radiant intensity ``color`` inside the inner cone, fading (KHR_lights_punctual's
        falloff) to nothing at the outer cone, and with the inverse square of the distance.
        The cones' half-angles are in degrees, ``0 <= inner <= outer <= 90``; the defaults
        are glTF's."""
        self._do(
            "spot_light",
            _vec("position", position),
            _vec("direction", direction),
            _color("color", color),
            float(inner_degrees),
            float(outer_degrees),
        )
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

    def environment(
        self,
        path: str | os.PathLike | None = None,
        *,
        color: Color | None = None,
        scale: float = 1.0,
        rotation: float = 0.0,
        visible: bool = True,
    ) -> SceneBuilder:
        """The environment light: an equirectangular ``.hdr`` (Radiance RGBE) or ``.exr`` image
        at ``path`` times ``scale`` (>= 0), turned by ``rotation`` degrees about +Y (the
        ``envmap`` command), or a constant ``color`` (``envcolor``); give one of them. With
        ``visible=False`` camera rays that miss see black while it still lights the scene
        (``envvisible off``). A later call replaces the environment."""
        if (path is None) == (color is None):
            raise ValueError("environment needs a path or a color (one of them)")
        if path is not None:
            self._do("environment_map", os.path.abspath(os.fspath(path)), float(scale), float(rotation))
        else:
            self._do("environment_color", _color("color", color))
        if not isinstance(visible, (bool, np.bool_)):
            raise TypeError(f"visible must be a bool, got {type(visible).__name__}")
        self._do("environment_visible", bool(visible))
        return self

    def settings(self, **kwargs: Any) -> SceneBuilder:
        """Render settings by keyword: ``spp``, ``max_depth``, ``output``, ``gamma``,
        ``integrator``, ``light_samples``, ``light_stratify``, ``nee``, ``russian_roulette``,
        ``rr_depth`` (the first bounce Russian roulette may end, >= 1), ``importance_sampling``,
        ``light_selection`` (``"power"`` or ``"bvh"``), ``accel``, ``lazy_build``, ``shadow_cache``,
        ``mipmap`` (bool, default on: trilinear MIP mapping at the ray footprint's level; off:
        bilinear lookups at full resolution),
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
