"""A `.test` scene (as `testfile.parse` reads it) as a Mitsuba 3 scene dict, for the subset the
suite uses. Whatever it meets that Mitsuba cannot express as penumbra means it raises
`ConversionError` naming the line: the scene is then measured against penumbra's own
reference, never approximated.

The correspondences (docs/scene-format.md against Mitsuba's plugin docs):

* `camera` -> `perspective` with the same look-at frame and `fov_axis y`; `lens R f` ->
  `thinlens` with aperture_radius R and focus_distance f (both: a disk in the view plane and a
  plane of focus perpendicular to the view). `filter box` (the default) -> rfilter `box`.
* `maxdepth N` -> `max_depth N + 1` (Mitsuba counts the camera's first hit); `russianroulette
  on` + `rrdepth k` -> `rr_depth k` (off: never); `nexteventestimation mis` +
  `importancesampling brdf` is Mitsuba's `path` (BSDF sampling and emitter sampling under MIS).
* `diffuse` (no specular, `brdf phong`) -> `twosided` `diffuse`: penumbra lights both sides of
  a surface alike, Mitsuba's diffuse alone is black behind.
* nonzero `transmission` -> smooth `dielectric` (int_ior = `ior`, ext_ior 1,
  specular_transmittance = the tint; both scale radiance by eta^2 across the interface).
* `emission` -> an `area` emitter on that mesh or sphere: one-sided on the counter-clockwise
  front of triangles (the winding kept, face normals) as penumbra's emissive triangles are,
  outward on spheres; the surface still reflects by its two-sided diffuse.
* `mesh FILE` -> Mitsuba `ply` shapes of the file's parts (meshes.py) under the same
  to_world; a file placed more than once -> one `shapegroup` per distinct material and an
  `instance` per placement.
* `diffusemap` (a `texture`, or an MTL `map_Kd`) -> the diffuse reflectance as a `bitmap`
  (filter_type bilinear, wrap_mode repeat / mirror / clamp; `srgb` -> Mitsuba's default
  decoding of an 8-bit sRGB file, `linear` -> raw), on surfaces with texture coordinates
  (written into the PLY parts; `meshes.write_ply` for their orientation); only with
  `mipmap off` (penumbra's MIP mapping has no Mitsuba counterpart; `off` is bilinear lookups
  at full resolution, which is what `bitmap` does). Any other map (specular, roughness,
  metallic, emission, alpha, normal, bump) is refused.
* `brdf pbr` with `metallic 1` -> `principled` with base_color, metallic 1 and roughness
  (both alpha = roughness^2, GGX, Schlick Fresnel F0 = base colour at the half vector; all
  other principled lobes are off at their defaults), inside `twosided` as penumbra shades
  both sides alike. One known difference remains and is not hidden: glTF (penumbra) takes
  the height-correlated Smith term G2 = 1 / (1 + Lambda(wo) + Lambda(wi)), Mitsuba's
  microfacet the separable G1(wo) G1(wi), which is smaller, more so as roughness grows
  (`bench/suite/smith.py` integrates both). A metallic below 1 is refused: principled's
  dielectric part (Disney diffuse, Fresnel of eta) is not glTF's Lambert + Schlick 0.04.
* `envmap FILE scale rot` -> `envmap` with that scale and to_world = rotate about +Y by rot
  (penumbra's orientation is Mitsuba's; `checks.envmap_orientation` asserts it and the sign of
  the rotation); `envcolor` -> `constant`. `envvisible off` is refused (Mitsuba's
  `hide_emitters` would also hide the area lights).
"""

import hashlib
import os

import numpy as np

from .meshes import read_mesh, write_ply
from .testfile import ConversionError

NEVER = 1 << 30  # rr_depth of a scene without Russian roulette


def rgb(v):
    return {"type": "rgb", "value": [float(x) for x in v]}


def bitmap(tex, where):
    """A Mitsuba `bitmap` texture of a penumbra `Texture` (bilinear, no MIP mapping)."""
    if not os.path.isfile(tex.path):
        raise ConversionError(f"{where}: texture file {tex.path} not found (penumbra keeps the constants)")
    d = {"type": "bitmap", "filename": tex.path, "filter_type": "bilinear", "wrap_mode": tex.wrap}
    if tex.space == "linear":
        d["raw"] = True
    elif not srgb_file(tex.path):
        raise ConversionError(f"{where}: {tex.path}: `srgb` on a file Mitsuba does not decode as sRGB")
    return d


_SRGB = {}


def srgb_file(path):
    """Whether Mitsuba decodes this file with the sRGB curve by default (8-bit PNG / JPEG)."""
    if path not in _SRGB:
        import mitsuba as mi

        from .render import bitmap_pool

        with bitmap_pool():
            b = mi.Bitmap(path)
        _SRGB[path] = bool(b.srgb_gamma()) and b.component_format() == mi.Struct.Type.UInt8
    return _SRGB[path]


def bsdf_of(m, where, uvs=True, mipmap=False):
    """The Mitsuba BSDF of a penumbra material, or ConversionError. `uvs`: whether the surface
    has texture coordinates (without, penumbra uses the constants); `mipmap`: the scene's
    `mipmap` setting."""
    if m.unconverted:
        raise ConversionError(f"{where}: not converted: {', '.join(m.unconverted)}")
    texture = m.diffusemap if uvs else None
    if texture is not None and mipmap:
        raise ConversionError(
            f"{where}: texture with `mipmap on` (penumbra's MIP mapping; Mitsuba's bitmap has none): use `mipmap off`"
        )
    if m.brdf == "pbr":
        if any(m.transmission) or any(m.specular) or any(m.emission):
            raise ConversionError(f"{where}: brdf pbr with transmission, specular or emission not converted")
        if m.metallic != 1:
            raise ConversionError(
                f"{where}: brdf pbr with metallic {m.metallic}: only metallic 1 is converted (principled's "
                "dielectric part is Disney diffuse + a dielectric Fresnel, not glTF's Lambert + Schlick 0.04)"
            )
        if not 0.05 <= m.roughness <= 1:
            raise ConversionError(f"{where}: brdf pbr roughness {m.roughness} outside [0.05, 1] not converted")
        base = bitmap(texture, where) if texture is not None else rgb(m.diffuse)
        return {
            "type": "twosided",
            "material": {"type": "principled", "base_color": base, "metallic": 1.0, "roughness": float(m.roughness)},
        }
    if any(m.transmission):
        if m.brdf == "ggx" and m.roughness >= 0.001 and m.ior != 1:
            raise ConversionError(f"{where}: rough dielectric (Walter GGX, height-correlated Smith) not converted")
        if any(m.emission):
            raise ConversionError(f"{where}: emissive dielectric")
        return {
            "type": "dielectric",
            "int_ior": float(m.ior),
            "ext_ior": 1.0,
            "specular_transmittance": rgb(m.transmission),
        }
    if any(m.specular):
        lobe = "Phong lobe ks (s+2)/(2 pi) cos^s" if m.brdf == "phong" else "GGX lobe with Schlick F0 = ks"
        raise ConversionError(f"{where}: the course's {m.brdf} BRDF (kd/pi + {lobe}) has no Mitsuba 3 equivalent")
    if m.brdf != "phong":
        raise ConversionError(f"{where}: brdf ggx without specular still has its Schlick lobe; not converted")
    reflectance = bitmap(texture, where) if texture is not None else rgb(m.diffuse)
    return {"type": "twosided", "material": {"type": "diffuse", "reflectance": reflectance}}


def with_material(shape, m, where, uvs=True, mipmap=False):
    shape["bsdf"] = bsdf_of(m, where, uvs, mipmap)
    if any(m.emission):
        shape["emitter"] = {"type": "area", "radiance": rgb(m.emission)}
    return shape


def transform(mi, matrix):
    return mi.ScalarTransform4f(np.asarray(matrix, dtype=np.float64).tolist())


def integrator_of(scene):
    s = {k: v[0] for k, v in scene.settings.items()}
    line = {k: v[1] for k, v in scene.settings.items()}
    where = scene.name
    if s.get("integrator") != "pathtracer":
        raise ConversionError(f"{where}: integrator {s.get('integrator', 'raytracer')!r}: only pathtracer is converted")
    if s.get("nexteventestimation") != "mis":
        raise ConversionError(
            f"{where}:{line.get('nexteventestimation', 0)}: nexteventestimation "
            f"{s.get('nexteventestimation', 'off')!r}: Mitsuba's path integrator is MIS; only `mis` is converted"
        )
    if s.get("importancesampling") not in ("brdf", "cosine"):
        raise ConversionError(f"{where}: importancesampling must be brdf (or cosine) to match Mitsuba's path")
    depth = int(s.get("maxdepth", 5))
    rr = s.get("russianroulette", "off") == "on"
    return {
        "type": "path",
        "max_depth": -1 if depth < 0 else depth + 1,
        "rr_depth": int(s.get("rrdepth", 1)) if rr else NEVER,
    }


def sensor_of(mi, scene, spp):
    eye, at, up, fovy = scene.camera
    w, h = scene.size
    f = scene.settings.get("filter", ("box", 0))[0]
    if f not in ("box", "box 0.5"):
        raise ConversionError(
            f"{scene.name}:{scene.settings['filter'][1]}: filter {f!r}: only the box filter is converted"
        )
    sensor = {
        "type": "perspective",
        "to_world": mi.ScalarTransform4f().look_at(origin=list(eye), target=list(at), up=list(up)),
        "fov": float(fovy),
        "fov_axis": "y",
        "film": {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": "box"}, "pixel_format": "rgb"},
        "sampler": {"type": "independent", "sample_count": spp},
    }
    radius, focus = scene.lens
    if radius > 0:
        sensor.update(type="thinlens", aperture_radius=float(radius), focus_distance=float(focus))
    return sensor


def mesh_parts(path, work_dir, cache):
    """[(material overrides, ply path, has normals, has uvs)] of a mesh file, its PLY parts
    written once."""
    if path in cache:
        return cache[path]
    os.makedirs(work_dir, exist_ok=True)
    stem = hashlib.sha1(path.encode()).hexdigest()[:10]
    out = []
    for k, part in enumerate(read_mesh(path)):
        ply = os.path.join(work_dir, f"{stem}_{k}.ply")
        write_ply(ply, part.positions, part.faces, part.normals, part.uvs)
        out.append((part.material, ply, part.normals is not None, part.uvs is not None))
    cache[path] = out
    return out


def part_material(base, overrides):
    """The material of a mesh part: the scene's state where the mesh is placed, overridden by
    its MTL (whose unconverted features add to the state's)."""
    d = {**base.__dict__, **overrides}
    d["unconverted"] = tuple(base.unconverted) + tuple(overrides.get("unconverted", ()))
    return base.__class__(**d)


def part_shapes(mi, shape, parts, to_world, mipmap):
    """Mitsuba `ply` shapes of a mesh's parts under the shape's material (MTL overrides)."""
    out = []
    for overrides, ply, has_normals, has_uvs in parts:
        m = part_material(shape.material, overrides)
        s = {"type": "ply", "filename": ply, "face_normals": not has_normals}
        if to_world is not None:
            s["to_world"] = to_world
        out.append(with_material(s, m, f"{shape.path} (mesh line {shape.line})", has_uvs, mipmap))
    return out


def environment_of(mi, scene):
    """The Mitsuba emitter of the scene's environment light, or None."""
    env = scene.environment
    if env is None:
        return None
    if not scene.envvisible:
        raise ConversionError(f"{scene.name}: envvisible off (Mitsuba's hide_emitters would also hide the area lights)")
    if env[0] == "envcolor":
        return {"type": "constant", "radiance": rgb(env[1])}
    _, path, scale, rotation = env
    if not os.path.isfile(path):
        raise ConversionError(f"{scene.name}: envmap file {path} not found")
    return {
        "type": "envmap",
        "filename": path,
        "scale": float(scale),
        "to_world": mi.ScalarTransform4f().rotate(axis=[0, 1, 0], angle=float(rotation)),
    }


def convert(mi, scene, spp, work_dir, flatten_instances=False):
    """The Mitsuba scene dict of a parsed `.test` scene (llvm or scalar variant set).

    `flatten_instances` writes the placements of a file used more than once as one merged
    mesh per material instead of `shapegroup` + `instance`: the same triangles, for scenes
    where Mitsuba's LLVM variant would trace one call body per instance on every render."""
    problems = [f"{scene.name}:{line}: {what}" for line, what in scene.unsupported]
    for s in scene.shapes:
        if s.kind != "mesh":
            try:
                where = f"{scene.name}:{s.line}"
                if s.kind == "sphere" and s.material.diffusemap is not None:
                    raise ConversionError(f"{where}: textured sphere (Mitsuba's sphere uv is not penumbra's)")
                bsdf_of(s.material, where, s.kind == "sphere" or s.uvs is not None, scene.mipmap)
            except ConversionError as e:
                problems.append(str(e))
    try:
        environment_of(mi, scene)
    except ConversionError as e:
        problems.append(str(e))
    if problems:
        # Each distinct reason once (by what follows the line number), in file order.
        seen, reasons = set(), []
        for p in problems:
            what = p.split(": ", 1)[-1]
            if what not in seen:
                seen.add(what)
                reasons.append(p)
        raise ConversionError("; ".join(reasons))
    out = {"type": "scene", "integrator": integrator_of(scene), "sensor": sensor_of(mi, scene, spp)}
    env = environment_of(mi, scene)
    if env is not None:
        out["environment"] = env
    tri_groups = {}  # (material, with uvs) -> [((F, 3, 3) triangles, (F, 3, 2) uvs or None)]
    for s in scene.shapes:
        if s.kind == "triangles":
            if s.normals is not None:
                raise ConversionError(f"{scene.name}:{s.line}: trinormal not converted")
            tri_groups.setdefault((s.material, s.uvs is not None), []).append((s.triangles, s.uvs))
    os.makedirs(work_dir, exist_ok=True)
    for k, ((m, with_uvs), tris) in enumerate(tri_groups.items()):
        t = np.concatenate([a for a, _ in tris])
        uv = np.concatenate([b for _, b in tris]).reshape(-1, 2) if with_uvs else None
        ply = os.path.join(work_dir, f"triangles_{k}.ply")
        write_ply(ply, t.reshape(-1, 3), np.arange(len(t) * 3).reshape(-1, 3), None, uv)
        out[f"triangles_{k}"] = with_material(
            {"type": "ply", "filename": ply, "face_normals": True},
            m,
            f"{scene.name} (triangles)",
            with_uvs,
            scene.mipmap,
        )
    uses = {}
    for s in scene.shapes:
        if s.kind == "mesh":
            uses.setdefault(s.path, []).append(s)
    parts_cache, groups, flat = {}, {}, {}
    for k, s in enumerate(scene.shapes):
        where = f"{scene.name}:{s.line}"
        if s.kind == "sphere":
            out[f"sphere_{k}"] = with_material(
                {"type": "sphere", "center": [float(x) for x in s.center], "radius": float(s.radius)},
                s.material,
                where,
                True,
                scene.mipmap,
            )
        elif s.kind == "mesh":
            parts = mesh_parts(s.path, work_dir, parts_cache)
            if len(uses[s.path]) == 1:
                for j, shape in enumerate(part_shapes(mi, s, parts, transform(mi, s.matrix), scene.mipmap)):
                    out[f"mesh_{k}_{j}"] = shape
                continue
            if any(s.material.emission) or any("emission" in p[0] and any(p[0]["emission"]) for p in parts):
                raise ConversionError(f"{where}: emissive instanced mesh (Mitsuba instances cannot emit)")
            key = (s.path, s.material)
            if flatten_instances:
                flat.setdefault(key, []).append(s)
                continue
            if key not in groups:
                gid = f"group_{len(groups)}"
                groups[key] = gid
                group = {"type": "shapegroup"}
                for j, shape in enumerate(part_shapes(mi, s, parts, None, scene.mipmap)):
                    group[f"part_{j}"] = shape
                out[gid] = group
            out[f"instance_{k}"] = {
                "type": "instance",
                "shapegroup": {"type": "ref", "id": groups[key]},
                "to_world": transform(mi, s.matrix),
            }
    for k, ((path, _), placed) in enumerate(flat.items()):
        parts = mesh_parts(path, work_dir, parts_cache)
        for j, shape in enumerate(part_shapes(mi, placed[0], merged(parts, placed, work_dir, k), None, scene.mipmap)):
            out[f"flat_{k}_{j}"] = shape
    return out


def merged(parts, placed, work_dir, k):
    """The parts of a mesh under every placement's matrix, each part one PLY file."""
    from .meshes import read_ply

    out = []
    for j, (overrides, ply, has_normals, has_uvs) in enumerate(parts):
        part = read_ply(ply)[0]
        pos, faces, nrm, uvs = [], [], [], []
        for n, s in enumerate(placed):
            a, t = s.matrix[:3, :3], s.matrix[:3, 3]
            pos.append(part.positions @ a.T + t)
            faces.append(part.faces + n * len(part.positions))
            if has_normals:
                nrm.append(part.normals @ np.linalg.inv(a))
            if has_uvs:
                # read back as Mitsuba's (u, 1 - v); write_ply flips again
                uvs.append(np.stack([part.uvs[:, 0], 1.0 - part.uvs[:, 1]], axis=1))
        path = os.path.join(work_dir, f"flat_{k}_{j}.ply")
        write_ply(
            path,
            np.concatenate(pos),
            np.concatenate(faces),
            np.concatenate(nrm) if has_normals else None,
            np.concatenate(uvs) if has_uvs else None,
        )
        out.append((overrides, path, has_normals, has_uvs))
    return out


def primitive_counts(scene_dict):
    """(triangles drawn, spheres) of a converted scene, instances counted: checked against
    `penumbra info` so that both renderers are known to hold the same geometry."""

    def faces(ply):
        with open(ply, "rb") as f:
            for line in f:
                t = line.split()
                if t[:2] == [b"element", b"face"]:
                    return int(t[2])
                if t == [b"end_header"]:
                    return 0
        return 0

    def count(shape):
        if shape.get("type") == "ply":
            return faces(shape["filename"]), 0
        if shape.get("type") == "sphere":
            return 0, 1
        return 0, 0

    groups = {k: v for k, v in scene_dict.items() if isinstance(v, dict) and v.get("type") == "shapegroup"}
    group_counts = {k: np.sum([count(s) for s in g.values() if isinstance(s, dict)], axis=0) for k, g in groups.items()}
    tris = spheres = 0
    for v in scene_dict.values():
        if not isinstance(v, dict):
            continue
        if v.get("type") == "instance":
            t, s = group_counts[v["shapegroup"]["id"]]
        else:
            t, s = count(v)
        tris, spheres = tris + int(t), spheres + int(s)
    return tris, spheres
