"""A reader of the `.test` subset that the suite's scenes use, into plain data for the Mitsuba
converter (`to_mitsuba.py`). penumbra itself reads the same text; this reader only has to agree
with docs/scene-format.md on what the commands mean. A command it does not know is an error
naming the line (never skipped), so a scene cannot silently lose part of itself on the Mitsuba
side. Commands it reads but the converter cannot express (motion, Phong/GGX specular lobes,
point lights, ...) are kept with their line so that the converter can name them."""

import math
import os
from dataclasses import dataclass, field

import numpy as np


class ConversionError(ValueError):
    """A scene feature that the Mitsuba converter cannot express faithfully."""


@dataclass(frozen=True)
class Material:
    """The material state in force when an object is declared (docs/scene-format.md)."""

    diffuse: tuple = (0.0, 0.0, 0.0)
    specular: tuple = (0.0, 0.0, 0.0)
    shininess: float = 1.0
    emission: tuple = (0.0, 0.0, 0.0)
    brdf: str = "phong"
    roughness: float = 1.0
    ior: float = 1.5
    transmission: tuple = (0.0, 0.0, 0.0)
    metallic: float = 0.0
    diffusemap: "Texture | None" = None  # the bound base-colour texture
    # Other bound maps or MTL features, as (where, what): the converter refuses them.
    unconverted: tuple = ()


@dataclass(frozen=True)
class Texture:
    """An image texture as `texture NAME FILE [srgb|linear] [repeat|mirror|clamp]` declares it
    (or an MTL `map_Kd`: sRGB, repeat)."""

    path: str
    space: str = "srgb"
    wrap: str = "repeat"


@dataclass
class Shape:
    """One object: `triangles` (world-space corners, (F, 3, 3), counter-clockwise front),
    `sphere` (world centre and radius) or `mesh` (a file under `matrix`)."""

    kind: str
    material: Material
    line: int
    matrix: np.ndarray = field(default_factory=lambda: np.eye(4))
    triangles: np.ndarray | None = None
    normals: np.ndarray | None = None  # (F, 3, 3) shading normals of `trinormal` triangles
    uvs: np.ndarray | None = None  # (F, 3, 2) texture coordinates of `tritex` triangles
    center: np.ndarray | None = None
    radius: float = 0.0
    path: str = ""


@dataclass
class Scene:
    """Everything the converter needs from a `.test` file."""

    name: str
    size: tuple = (0, 0)
    camera: tuple | None = None  # (eye, at, up, fovy)
    lens: tuple = (0.0, 1.0)  # (aperture radius, focus distance)
    settings: dict = field(default_factory=dict)
    shapes: list = field(default_factory=list)
    # The environment light: ("envmap", path, scale, rotation degrees) or ("envcolor", rgb).
    environment: tuple | None = None
    envvisible: bool = True
    mipmap: bool = True
    # (line, what) for each feature read but not expressible in Mitsuba (the converter raises).
    unsupported: list = field(default_factory=list)


# Commands that set an integrator setting: name -> number of arguments.
SETTINGS = {
    "maxdepth": 1,
    "integrator": 1,
    "nexteventestimation": 1,
    "importancesampling": 1,
    "russianroulette": 1,
    "rrdepth": 1,
    "spp": 1,
    "gamma": 1,
    "sampler": 1,
    "output": 1,
    "lightsamples": 1,
    "lightstratify": 1,
    "accel": 1,
    "lazybuild": 1,
    "shadowcache": 1,
    "lightselection": 1,
}
# Commands with no effect on the image of a path-traced scene (capacity hints; `ambient` is a
# term of the `raytracer` integrator only).
IGNORED = {"maxverts", "maxvertnorms", "ambient"}
# Read, but not expressible in Mitsuba 3 as penumbra means them.
NOT_CONVERTED = {
    "point": "point light with the course's attenuation",
    "directional": "directional light",
    "attenuation": "point-light attenuation",
    "quadLight": "quadLight (a black, non-reflecting emitter)",
    "motionTranslate": "motion blur (Mitsuba 3 has none)",
    "motionRotate": "motion blur (Mitsuba 3 has none)",
    "motionScale": "motion blur (Mitsuba 3 has none)",
    "adaptivedepth": "adaptive depth (raytracer only)",
}
# Texture bindings other than the base colour's: the converter refuses a material with one.
OTHER_MAPS = ("specularmap", "roughnessmap", "metallicmap", "emissionmap", "alphamap", "normalmap", "bumpmap")


def rotation(axis, degrees):
    a = np.asarray(axis, dtype=np.float64)
    n = np.linalg.norm(a)
    if n == 0:
        raise ValueError("zero rotation axis")
    x, y, z = a / n
    t = math.radians(degrees)
    c, s, k = math.cos(t), math.sin(t), 1 - math.cos(t)
    m = np.eye(4)
    m[:3, :3] = [
        [c + x * x * k, x * y * k - z * s, x * z * k + y * s],
        [y * x * k + z * s, c + y * y * k, y * z * k - x * s],
        [z * x * k - y * s, z * y * k + x * s, c + z * z * k],
    ]
    return m


def translation(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


def scaling(v):
    return np.diag([v[0], v[1], v[2], 1.0])


def apply(matrix, points):
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def parse(text, path):
    """The `Scene` of `.test` text; `path` names it in errors and anchors `mesh` paths."""
    scene = Scene(name=os.path.basename(path))
    base = os.path.dirname(os.path.abspath(path))
    mat = {}
    stack = [np.eye(4)]
    vertices, vertex_normals, vertex_uvs = [], [], []
    textures = {}  # name -> Texture, or None for a procedural one
    bound = {}  # map command -> (line, texture name) of the maps other than the diffuse one

    def material():
        other = tuple(f"{base_name}:{line}: {cmd} {name}" for cmd, (line, name) in sorted(bound.items()))
        return Material(**mat, unconverted=other)

    base_name = os.path.basename(path)

    for number, raw in enumerate(text.splitlines(), start=1):
        tokens = raw.split("#", 1)[0].split()
        if not tokens:
            continue
        cmd, args = tokens[0], tokens[1:]
        where = f"{path}:{number}: {cmd}"

        def nums(count, args=args, where=where):
            if len(args) != count:
                raise ConversionError(f"{where}: expected {count} arguments, got {len(args)}")
            return [float(a) for a in args]

        if cmd in SETTINGS:
            if len(args) != SETTINGS[cmd]:
                raise ConversionError(f"{where}: expected {SETTINGS[cmd]} argument(s)")
            scene.settings[cmd] = (args[0], number)
        elif cmd in IGNORED:
            continue
        elif cmd in NOT_CONVERTED:
            scene.unsupported.append((number, f"{cmd}: {NOT_CONVERTED[cmd]}"))
        elif cmd == "size":
            w, h = nums(2)
            scene.size = (int(w), int(h))
        elif cmd == "camera":
            v = nums(10)
            scene.camera = (np.array(v[0:3]), np.array(v[3:6]), np.array(v[6:9]), v[9])
        elif cmd == "lens":
            scene.lens = tuple(nums(2))
        elif cmd == "filter":
            scene.settings["filter"] = (" ".join(args), number)
        elif cmd == "shutter":
            t0, t1 = nums(2)
            if t0 != t1:
                scene.unsupported.append((number, "shutter: motion blur (Mitsuba 3 has none)"))
        elif cmd in ("diffuse", "specular", "emission", "transmission"):
            mat[cmd] = tuple(nums(3))
        elif cmd in ("shininess", "roughness", "ior", "metallic"):
            mat[cmd] = nums(1)[0]
        elif cmd == "texture":
            if not 2 <= len(args) <= 4:
                raise ConversionError(f"{where}: expected 2 to 4 arguments")
            opts = args[2:]
            space = next((o for o in opts if o in ("srgb", "linear")), "srgb")
            wrap = next((o for o in opts if o in ("repeat", "mirror", "clamp")), "repeat")
            if len(opts) != sum(o in ("srgb", "linear", "repeat", "mirror", "clamp") for o in opts):
                raise ConversionError(f"{where}: unknown texture options {opts}")
            textures[args[0]] = Texture(os.path.normpath(os.path.join(base, args[1])), space, wrap)
        elif cmd == "checkerboard":
            if len(args) not in (7, 9):
                raise ConversionError(f"{where}: expected 7 or 9 arguments")
            textures[args[0]] = None  # procedural: refused where a material binds it
        elif cmd == "diffusemap":
            if len(args) != 1:
                raise ConversionError(f"{where}: expected 1 argument")
            if args[0] == "none":
                mat.pop("diffusemap", None)
            elif args[0] not in textures:
                raise ConversionError(f"{where}: texture {args[0]!r} not declared")
            elif textures[args[0]] is None:
                scene.unsupported.append(
                    (number, f"diffusemap {args[0]}: procedural checkerboard (footprint-filtered)")
                )
            else:
                mat["diffusemap"] = textures[args[0]]
        elif cmd in OTHER_MAPS:
            if not args:
                raise ConversionError(f"{where}: expected a texture name")
            if args[0] == "none":
                bound.pop(cmd, None)
            else:
                bound[cmd] = (number, args[0])
        elif cmd == "mipmap":
            if args not in (["on"], ["off"]):
                raise ConversionError(f"{where}: expected on or off")
            scene.mipmap = args[0] == "on"
        elif cmd == "envmap":
            if not 1 <= len(args) <= 3:
                raise ConversionError(f"{where}: expected 1 to 3 arguments")
            extra = [float(a) for a in args[1:]] + [1.0, 0.0][len(args) - 1 :]
            scene.environment = ("envmap", os.path.normpath(os.path.join(base, args[0])), extra[0], extra[1])
        elif cmd == "envcolor":
            scene.environment = ("envcolor", tuple(nums(3)))
        elif cmd == "envvisible":
            if args not in (["on"], ["off"]):
                raise ConversionError(f"{where}: expected on or off")
            scene.envvisible = args[0] == "on"
        elif cmd == "vertextex":
            vertex_uvs.append(nums(5))
        elif cmd == "tritex":
            idx = [int(a) for a in args]
            if len(idx) != 3 or max(idx) >= len(vertex_uvs) or min(idx) < 0:
                raise ConversionError(f"{where}: bad vertex indices {args}")
            corners = np.array([vertex_uvs[i] for i in idx], dtype=np.float64)
            shape = Shape("triangles", material(), number, triangles=apply(stack[-1], corners[:, :3])[None])
            shape.uvs = corners[None, :, 3:]
            scene.shapes.append(shape)
        elif cmd == "brdf":
            mat["brdf"] = args[0]
        elif cmd == "vertex":
            vertices.append(nums(3))
        elif cmd == "vertexnormal":
            vertex_normals.append(nums(6))
        elif cmd in ("tri", "trinormal"):
            idx = [int(a) for a in args]
            pool = vertices if cmd == "tri" else vertex_normals
            if len(idx) != 3 or max(idx) >= len(pool) or min(idx) < 0:
                raise ConversionError(f"{where}: bad vertex indices {args}")
            corners = np.array([pool[i] for i in idx], dtype=np.float64)
            m = stack[-1]
            shape = Shape("triangles", material(), number, triangles=apply(m, corners[:, :3])[None])
            if cmd == "trinormal":
                inv_t = np.linalg.inv(m[:3, :3]).T
                shape.normals = (corners[:, 3:] @ inv_t.T)[None]
            scene.shapes.append(shape)
        elif cmd == "sphere":
            x, y, z, r = nums(4)
            m = stack[-1]
            a = m[:3, :3]
            scale = abs(np.linalg.det(a)) ** (1 / 3)
            if not np.allclose(a.T @ a, scale * scale * np.eye(3), rtol=1e-6, atol=1e-9):
                scene.unsupported.append((number, "sphere under a non-uniform scale (an ellipsoid)"))
            center = apply(m, np.array([[x, y, z]]))[0]
            scene.shapes.append(Shape("sphere", material(), number, center=center, radius=r * scale))
        elif cmd == "mesh":
            if len(args) != 1:
                raise ConversionError(f"{where}: expected 1 argument")
            full = os.path.normpath(os.path.join(base, args[0]))
            scene.shapes.append(Shape("mesh", material(), number, matrix=stack[-1].copy(), path=full))
        elif cmd == "translate":
            stack[-1] = stack[-1] @ translation(nums(3))
        elif cmd == "scale":
            stack[-1] = stack[-1] @ scaling(nums(3))
        elif cmd == "rotate":
            v = nums(4)
            stack[-1] = stack[-1] @ rotation(v[:3], v[3])
        elif cmd == "pushTransform":
            stack.append(stack[-1].copy())
        elif cmd == "popTransform":
            if len(stack) == 1:
                raise ConversionError(f"{where}: pop of the last transform")
            stack.pop()
        else:
            raise ConversionError(f"{where}: command not handled by the suite's Mitsuba converter")
    if scene.camera is None or scene.size == (0, 0):
        raise ConversionError(f"{path}: no camera or size")
    return scene
