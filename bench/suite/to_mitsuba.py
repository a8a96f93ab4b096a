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
"""

import hashlib
import os

import numpy as np

from .meshes import read_mesh, write_ply
from .testfile import ConversionError

NEVER = 1 << 30  # rr_depth of a scene without Russian roulette


def rgb(v):
    return {"type": "rgb", "value": [float(x) for x in v]}


def bsdf_of(m, where):
    """The Mitsuba BSDF of a penumbra material, or ConversionError."""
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
    return {"type": "twosided", "material": {"type": "diffuse", "reflectance": rgb(m.diffuse)}}


def with_material(shape, m, where):
    shape["bsdf"] = bsdf_of(m, where)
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
    """[(material overrides, ply path, has normals)] of a mesh file, its PLY parts written once."""
    if path in cache:
        return cache[path]
    os.makedirs(work_dir, exist_ok=True)
    stem = hashlib.sha1(path.encode()).hexdigest()[:10]
    out = []
    for k, part in enumerate(read_mesh(path)):
        ply = os.path.join(work_dir, f"{stem}_{k}.ply")
        write_ply(ply, part.positions, part.faces, part.normals)
        out.append((part.material, ply, part.normals is not None))
    cache[path] = out
    return out


def part_shapes(mi, shape, parts, to_world):
    """Mitsuba `ply` shapes of a mesh's parts under the shape's material (MTL overrides)."""
    out = []
    for overrides, ply, has_normals in parts:
        m = shape.material.__class__(**{**shape.material.__dict__, **overrides})
        s = {"type": "ply", "filename": ply, "face_normals": not has_normals}
        if to_world is not None:
            s["to_world"] = to_world
        out.append(with_material(s, m, f"{shape.path} (mesh line {shape.line})"))
    return out


def convert(mi, scene, spp, work_dir, flatten_instances=False):
    """The Mitsuba scene dict of a parsed `.test` scene (llvm or scalar variant set).

    `flatten_instances` writes the placements of a file used more than once as one merged
    mesh per material instead of `shapegroup` + `instance`: the same triangles, for scenes
    where Mitsuba's LLVM variant would trace one call body per instance on every render."""
    problems = [f"{scene.name}:{line}: {what}" for line, what in scene.unsupported]
    for s in scene.shapes:
        if s.kind != "mesh":
            try:
                bsdf_of(s.material, f"{scene.name}:{s.line}")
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
    tri_groups = {}  # material -> [(F, 3, 3) triangles]
    for s in scene.shapes:
        if s.kind == "triangles":
            if s.normals is not None:
                raise ConversionError(f"{scene.name}:{s.line}: trinormal not converted")
            tri_groups.setdefault(s.material, []).append(s.triangles)
    os.makedirs(work_dir, exist_ok=True)
    for k, (m, tris) in enumerate(tri_groups.items()):
        t = np.concatenate(tris)
        ply = os.path.join(work_dir, f"triangles_{k}.ply")
        write_ply(ply, t.reshape(-1, 3), np.arange(len(t) * 3).reshape(-1, 3))
        out[f"triangles_{k}"] = with_material(
            {"type": "ply", "filename": ply, "face_normals": True}, m, f"{scene.name} (triangles)"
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
                {"type": "sphere", "center": [float(x) for x in s.center], "radius": float(s.radius)}, s.material, where
            )
        elif s.kind == "mesh":
            parts = mesh_parts(s.path, work_dir, parts_cache)
            if len(uses[s.path]) == 1:
                for j, shape in enumerate(part_shapes(mi, s, parts, transform(mi, s.matrix))):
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
                for j, shape in enumerate(part_shapes(mi, s, parts, None)):
                    group[f"part_{j}"] = shape
                out[gid] = group
            out[f"instance_{k}"] = {
                "type": "instance",
                "shapegroup": {"type": "ref", "id": groups[key]},
                "to_world": transform(mi, s.matrix),
            }
    for k, ((path, _), placed) in enumerate(flat.items()):
        parts = mesh_parts(path, work_dir, parts_cache)
        for j, shape in enumerate(part_shapes(mi, placed[0], merged(parts, placed, work_dir, k), None)):
            out[f"flat_{k}_{j}"] = shape
    return out


def merged(parts, placed, work_dir, k):
    """The parts of a mesh under every placement's matrix, each part one PLY file."""
    from .meshes import read_ply

    out = []
    for j, (overrides, ply, has_normals) in enumerate(parts):
        part = read_ply(ply)[0]
        pos, faces, nrm = [], [], []
        for n, s in enumerate(placed):
            a, t = s.matrix[:3, :3], s.matrix[:3, 3]
            pos.append(part.positions @ a.T + t)
            faces.append(part.faces + n * len(part.positions))
            if has_normals:
                nrm.append(part.normals @ np.linalg.inv(a))
        path = os.path.join(work_dir, f"flat_{k}_{j}.ply")
        write_ply(path, np.concatenate(pos), np.concatenate(faces), np.concatenate(nrm) if has_normals else None)
        out.append((overrides, path, has_normals))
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
