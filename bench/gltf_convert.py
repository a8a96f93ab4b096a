"""A glTF 2.0 file read with numpy, for the glTF benchmarks (`gltf_mitsuba.py`, `gltf_load.py`):

* `GltfFile(path)`: the JSON and buffers of a `.gltf` (external files or data URIs) or `.glb`;
  `accessor(i)` as a numpy array (strided, normalized; sparse accessors refused), the default
  scene's nodes with their world matrices (TRS or `matrix`, parents first).
* `lambertian_copy(src, out_dir)`: the copy that penumbra renders. Every material keeps only its
  base colour (factor and texture) and gets `metallicFactor` 0, `doubleSided` true and
  `extensions.KHR_materials_specular.specularFactor` 0, which penumbra's reader turns into an
  exactly Lambertian surface of the base colour (crates/penumbra/src/format/gltf/mod.rs);
  emission, normal, occlusion and metal-roughness textures are dropped, `extensionsUsed` gets
  KHR_materials_specular. A `.gltf` copy names the original buffers and images by relative URI
  (nothing is copied); a `.glb` copy is a new GLB with the new JSON chunk and the original
  binary chunk. `doubleSided` true: glTF's single-sided surfaces let rays through their back in
  penumbra (as a rasteriser culls), which Mitsuba cannot express; two-sided both are the same
  `twosided` Lambertian.
* `mitsuba_shapes(mi, src, work_dir)`: Mitsuba `ply` shapes of the same triangles, in world space
  (each primitive under its node's world matrix; normals by the inverse transpose), each with a
  `twosided` `diffuse` of the base colour: a constant factor as `rgb`; a texture as a `bitmap`
  (bilinear, the sampler's wrap mode); a texture times a factor other than 1 baked (the image
  decoded by Mitsuba to linear float, times the factor, written as an EXR under `work_dir`,
  read `raw`). uvs: glTF's origin is the image's top left, which is Mitsuba's bitmap convention,
  so the PLY holds glTF's (u, v) unchanged (`suite.meshes.write_ply` takes penumbra's
  bottom-left uvs and writes (u, 1 - v): it is given (u, 1 - v_gltf)). `gltf_mitsuba.check_uv_orientation`
  renders that convention and fails if either renderer shows the texture otherwise.
* `write_gltf(path, positions, faces, ...)`: a `.gltf` + `.bin` of one mesh, from numpy.

What the converter does not express it refuses (`suite.testfile.ConversionError`, naming the JSON
path): sparse accessors, primitives other than triangle lists, primitives without a material,
COLOR_0 (penumbra does not apply it), textures on a texCoord other than 0 or with
KHR_texture_transform, sampler wrap modes that differ per axis, alphaMode other than OPAQUE,
material extensions other than KHR_materials_emissive_strength / KHR_materials_specular, a
textured material on a primitive without TEXCOORD_0, morph targets and skins.
"""

import base64
import hashlib
import json
import os
import struct
import urllib.parse

import numpy as np
from suite.meshes import write_ply
from suite.testfile import ConversionError, Texture

COMPONENT = {5120: "i1", 5121: "u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
NORMALIZED_SCALE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
WRAP = {10497: "repeat", 33648: "mirror", 33071: "clamp"}
GLB_MAGIC, JSON_CHUNK, BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942
SPECULAR = "KHR_materials_specular"
ALLOWED_MATERIAL_EXTENSIONS = {SPECULAR, "KHR_materials_emissive_strength"}
MIME_EXT = {"image/png": ".png", "image/jpeg": ".jpg"}


def read_glb(data, path):
    """(JSON dict, binary chunk or None) of GLB bytes."""
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != GLB_MAGIC or version != 2 or length > len(data):
        raise ConversionError(f"{path}: not a GLB 2.0 file (or truncated)")
    pos, doc, blob = 12, None, None
    while pos + 8 <= length:
        size, kind = struct.unpack_from("<II", data, pos)
        chunk = data[pos + 8 : pos + 8 + size]
        if kind == JSON_CHUNK:
            doc = json.loads(chunk.decode("utf-8"))
        elif kind == BIN_CHUNK and blob is None:
            blob = bytes(chunk)
        pos += 8 + size
    if doc is None:
        raise ConversionError(f"{path}: GLB without a JSON chunk")
    return doc, blob


def write_glb(path, doc, blob):
    """A GLB of a JSON dict and a binary chunk (padded to 4 bytes: spaces, zeros)."""
    js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    js += b" " * (-len(js) % 4)
    chunks = struct.pack("<II", len(js), JSON_CHUNK) + js
    if blob is not None:
        b = blob + b"\0" * (-len(blob) % 4)
        chunks += struct.pack("<II", len(b), BIN_CHUNK) + b
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<III", GLB_MAGIC, 2, 12 + len(chunks)) + chunks)
    os.replace(tmp, path)


def data_uri(uri):
    """The bytes of a `data:...;base64,` URI, or None for any other URI."""
    if not uri.startswith("data:"):
        return None
    head, _, payload = uri.partition(",")
    if not head.endswith(";base64"):
        return urllib.parse.unquote_to_bytes(payload)
    return base64.b64decode(payload)


def quaternion_matrix(q):
    x, y, z, w = (float(c) for c in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def local_matrix(node):
    """A node's 4x4 local transform: `matrix` (column-major) or T R S."""
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T
    m = np.eye(4)
    m[:3, :3] = quaternion_matrix(node.get("rotation", (0, 0, 0, 1))) * np.asarray(node.get("scale", (1, 1, 1)))
    m[:3, 3] = node.get("translation", (0, 0, 0))
    return m


class GltfFile:
    """A glTF file's JSON (`doc`), its buffers (bytes) and directory."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        self.dir = os.path.dirname(self.path)
        self.glb = path.lower().endswith(".glb")
        with open(self.path, "rb") as f:
            data = f.read()
        if self.glb:
            self.doc, self.blob = read_glb(data, path)
        else:
            self.doc, self.blob = json.loads(data.decode("utf-8")), None
        if self.doc.get("asset", {}).get("version", "2.0").split(".")[0] != "2":
            raise ConversionError(f"{path}: asset.version {self.doc['asset'].get('version')}: only glTF 2 is read")
        self.buffers = []
        for k, b in enumerate(self.doc.get("buffers", [])):
            if "uri" not in b:
                if not self.glb or k != 0 or self.blob is None:
                    raise ConversionError(f"{path}: buffers[{k}] has no uri and is not the GLB's binary chunk")
                self.buffers.append(self.blob)
                continue
            raw = data_uri(b["uri"])
            if raw is None:
                with open(os.path.join(self.dir, urllib.parse.unquote(b["uri"])), "rb") as f:
                    raw = f.read()
            self.buffers.append(raw)

    def view_bytes(self, index):
        v = self.doc["bufferViews"][index]
        start = v.get("byteOffset", 0)
        return self.buffers[v["buffer"]][start : start + v["byteLength"]], v.get("byteStride")

    def accessor(self, index, as_float=True):
        """Accessor `index` as an (count, width) array (float64 where `as_float`, normalized
        integers scaled to [0, 1] or [-1, 1]; else the stored integers)."""
        a = self.doc["accessors"][index]
        where = f"{self.path}: accessors[{index}]"
        if "sparse" in a:
            raise ConversionError(f"{where}: sparse accessor not converted")
        ct, width, count = a["componentType"], WIDTH[a["type"]], a["count"]
        dtype = np.dtype(COMPONENT[ct])
        if "bufferView" not in a:
            out = np.zeros((count, width), dtype=dtype)
        else:
            data, stride = self.view_bytes(a["bufferView"])
            elem = dtype.itemsize * width
            stride = stride or elem
            offset = a.get("byteOffset", 0)
            if offset + stride * (count - 1) + elem > len(data):
                raise ConversionError(f"{where}: reaches past its buffer view")
            out = np.ndarray(
                (count, width), dtype=dtype, buffer=data, offset=offset, strides=(stride, dtype.itemsize)
            ).copy()
        if not as_float:
            return out
        f = out.astype(np.float64)
        if a.get("normalized") and ct in NORMALIZED_SCALE:
            f = np.maximum(f / NORMALIZED_SCALE[ct], -1.0)
        return f

    def placed_meshes(self):
        """[(node index, mesh index, 4x4 world matrix)] of the default scene (scene 0 where the
        file names none), depth first, parents before children."""
        d = self.doc
        scenes = d.get("scenes", [])
        if not scenes:
            raise ConversionError(f"{self.path}: no scenes")
        nodes = d.get("nodes", [])
        out, stack = [], [(n, np.eye(4)) for n in reversed(scenes[d.get("scene", 0)].get("nodes", []))]
        seen = set()
        while stack:
            n, parent = stack.pop()
            if n in seen:
                raise ConversionError(f"{self.path}: nodes[{n}] placed twice (not a tree)")
            seen.add(n)
            node = nodes[n]
            if "skin" in node or "weights" in node:
                raise ConversionError(f"{self.path}: nodes[{n}]: skins and morph weights not converted")
            world = parent @ local_matrix(node)
            if "mesh" in node:
                out.append((n, node["mesh"], world))
            stack += [(c, world) for c in reversed(node.get("children", []))]
        return out

    def image_file(self, index, work_dir):
        """A file holding image `index`: the original file, or its bytes (data URI, buffer view)
        written under `work_dir`."""
        img = self.doc["images"][index]
        if "uri" in img and data_uri(img["uri"]) is None:
            return os.path.join(self.dir, urllib.parse.unquote(img["uri"]))
        if "uri" in img:
            raw, mime = data_uri(img["uri"]), img["uri"][5:].split(";")[0].split(",")[0]
        else:
            raw, mime = self.view_bytes(img["bufferView"])[0], img.get("mimeType", "")
        if mime not in MIME_EXT:
            raise ConversionError(f"{self.path}: images[{index}]: MIME type {mime!r} not converted (png, jpeg)")
        os.makedirs(work_dir, exist_ok=True)
        out = os.path.join(work_dir, f"image_{hashlib.sha1(raw).hexdigest()[:12]}{MIME_EXT[mime]}")
        if not os.path.exists(out):
            with open(out + ".tmp", "wb") as f:
                f.write(raw)
            os.replace(out + ".tmp", out)
        return out


def base_colour(g, mindex):
    """(factor rgb, texture index or None) of material `mindex`, refusing what the Lambertian
    conversion cannot keep (see the module's doc)."""
    where = f"{g.path}: materials[{mindex}]"
    m = g.doc["materials"][mindex]
    if m.get("alphaMode", "OPAQUE") != "OPAQUE":
        raise ConversionError(f"{where}: alphaMode {m['alphaMode']} not converted (only OPAQUE)")
    extra = set(m.get("extensions", {})) - ALLOWED_MATERIAL_EXTENSIONS
    if extra:
        raise ConversionError(f"{where}: material extensions {sorted(extra)} not converted")
    pbr = m.get("pbrMetallicRoughness", {})
    factor = [float(x) for x in pbr.get("baseColorFactor", (1, 1, 1, 1))]
    info = pbr.get("baseColorTexture")
    if info is None:
        return factor[:3], None
    if info.get("texCoord", 0) != 0:
        raise ConversionError(f"{where}: baseColorTexture on TEXCOORD_{info['texCoord']} not converted")
    if "KHR_texture_transform" in info.get("extensions", {}):
        raise ConversionError(f"{where}: KHR_texture_transform not converted")
    return factor[:3], info["index"]


def lambertian_material(m, specular_off=True):
    """The material of the copy penumbra renders (the module's doc); without `specular_off`,
    glTF's metallic-roughness BSDF at metalness 0 (Lambert plus a Schlick F0 0.04 lobe)."""
    pbr = m.get("pbrMetallicRoughness", {})
    keep = {k: pbr[k] for k in ("baseColorFactor", "baseColorTexture", "roughnessFactor") if k in pbr}
    keep["metallicFactor"] = 0.0
    out = {"pbrMetallicRoughness": keep, "doubleSided": True}
    if specular_off:
        out["extensions"] = {SPECULAR: {"specularFactor": 0.0}}
    if "name" in m:
        out["name"] = m["name"]
    return out


def check_primitives(g):
    """Refuses what the converter does not express in the meshes the default scene places."""
    for _, mesh, _ in g.placed_meshes():
        for p, prim in enumerate(g.doc["meshes"][mesh]["primitives"]):
            where = f"{g.path}: meshes[{mesh}].primitives[{p}]"
            if prim.get("mode", 4) != 4:
                raise ConversionError(f"{where}: mode {prim['mode']}: only triangle lists are converted")
            if "material" not in prim:
                raise ConversionError(f"{where}: no material (glTF's default material is metallic)")
            if "targets" in prim:
                raise ConversionError(f"{where}: morph targets not converted")
            if "COLOR_0" in prim["attributes"]:
                raise ConversionError(f"{where}: COLOR_0 (penumbra does not apply vertex colours)")
            _, tex = base_colour(g, prim["material"])
            if tex is not None and "TEXCOORD_0" not in prim["attributes"]:
                raise ConversionError(f"{where}: a textured material without TEXCOORD_0")


def lambertian_copy(src, out_dir, specular_off=True):
    """Writes the Lambertian copy of glTF file `src` under `out_dir` (see the module's doc);
    returns its path. `specular_off=False` leaves KHR_materials_specular out (a negative
    control: penumbra then adds glTF's dielectric specular lobe, which Mitsuba's `diffuse`
    has not)."""
    g = GltfFile(src)
    if [e for e in g.doc.get("extensionsRequired", []) if e != SPECULAR]:
        raise ConversionError(f"{src}: extensionsRequired {g.doc['extensionsRequired']} not converted")
    check_primitives(g)
    doc = json.loads(json.dumps(g.doc))
    doc["materials"] = [lambertian_material(m, specular_off) for m in doc.get("materials", [])]
    if specular_off:
        doc["extensionsUsed"] = sorted(set(doc.get("extensionsUsed", [])) | {SPECULAR})
    os.makedirs(out_dir, exist_ok=True)
    stem = os.path.splitext(os.path.basename(src))[0] + ("_lambertian" if specular_off else "_specular")
    if g.glb:
        out = os.path.join(out_dir, stem + ".glb")
        write_glb(out, doc, g.blob)
        return out
    rel = os.path.relpath(g.dir, out_dir)
    for item in doc.get("buffers", []) + doc.get("images", []):
        if "uri" in item and data_uri(item["uri"]) is None:
            item["uri"] = urllib.parse.quote(os.path.join(rel, urllib.parse.unquote(item["uri"])).replace(os.sep, "/"))
    out = os.path.join(out_dir, stem + ".gltf")
    with open(out + ".tmp", "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(out + ".tmp", out)
    return out


def wrap_mode(g, tex_index):
    t = g.doc["textures"][tex_index]
    s = g.doc.get("samplers", [])[t["sampler"]] if "sampler" in t else {}
    ws, wt = s.get("wrapS", 10497), s.get("wrapT", 10497)
    if ws != wt:
        raise ConversionError(f"{g.path}: textures[{tex_index}]: wrapS {ws} != wrapT {wt} (Mitsuba has one wrap_mode)")
    return WRAP[ws]


def baked(mi, image, factor, work_dir):
    """An EXR of `image` decoded by Mitsuba to linear float RGB, times `factor`."""
    from suite.render import bitmap_pool

    key = hashlib.sha1(f"{os.path.abspath(image)}\n{os.path.getmtime(image)}\n{factor}".encode()).hexdigest()[:12]
    out = os.path.join(work_dir, f"baked_{key}.exr")
    if os.path.exists(out):
        return out
    with bitmap_pool():
        b = mi.Bitmap(image)
        if b.component_format() != mi.Struct.Type.UInt8 or not b.srgb_gamma():
            raise ConversionError(f"{image}: baking reads 8-bit sRGB images only")
        lin = b.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False)
        arr = np.array(lin, dtype=np.float32) * np.asarray(factor, dtype=np.float32)
        mi.Bitmap(np.ascontiguousarray(arr), pixel_format=mi.Bitmap.PixelFormat.RGB).write(out + ".tmp.exr")
    os.replace(out + ".tmp.exr", out)
    return out


def reflectance(mi, g, mindex, work_dir):
    """The Mitsuba reflectance of material `mindex`'s base colour (see the module's doc)."""
    from suite.to_mitsuba import bitmap, rgb

    factor, tex = base_colour(g, mindex)
    if tex is None:
        return rgb(factor)
    image = g.image_file(g.doc["textures"][tex]["source"], work_dir)
    wrap = wrap_mode(g, tex)
    where = f"{g.path}: materials[{mindex}]"
    if np.allclose(factor, 1.0):
        return bitmap(Texture(image, "srgb", wrap), where)
    return bitmap(Texture(baked(mi, image, factor, work_dir), "linear", wrap), where)


def mitsuba_shapes(mi, src, work_dir, flip_v=False):
    """{name: Mitsuba ply shape} of the triangles of glTF file `src` (see the module's doc).
    `flip_v` writes 1 - v instead (only for the orientation check's counter-test)."""
    g = GltfFile(src)
    check_primitives(g)
    os.makedirs(work_dir, exist_ok=True)
    stem = hashlib.sha1(f"{g.path}\n{os.path.getmtime(g.path)}\n{flip_v}".encode()).hexdigest()[:10]
    shapes = {}
    for node, mesh, world in g.placed_meshes():
        a, t = world[:3, :3], world[:3, 3]
        normal_matrix = np.linalg.inv(a).T
        for p, prim in enumerate(g.doc["meshes"][mesh]["primitives"]):
            attrs = prim["attributes"]
            pos = g.accessor(attrs["POSITION"]) @ a.T + t
            if "indices" in prim:
                faces = g.accessor(prim["indices"], as_float=False).astype(np.int64).reshape(-1, 3)
            else:
                faces = np.arange(len(pos)).reshape(-1, 3)
            nrm = None
            if "NORMAL" in attrs:
                nrm = g.accessor(attrs["NORMAL"]) @ normal_matrix.T
                nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-30)
            uv = None
            if "TEXCOORD_0" in attrs:
                st = g.accessor(attrs["TEXCOORD_0"])
                # write_ply stores (u, 1 - v) of penumbra-convention uvs: give it 1 - v_gltf.
                uv = np.stack([st[:, 0], st[:, 1] if flip_v else 1.0 - st[:, 1]], axis=1)
            ply = os.path.join(work_dir, f"{stem}_n{node}_m{mesh}_p{p}.ply")
            write_ply(ply, pos, faces, nrm, uv)
            shapes[f"node{node}_mesh{mesh}_prim{p}"] = {
                "type": "ply",
                "filename": ply,
                "face_normals": nrm is None,
                "bsdf": {
                    "type": "twosided",
                    "material": {"type": "diffuse", "reflectance": reflectance(mi, g, prim["material"], work_dir)},
                },
            }
    return shapes


def world_bounds(src):
    """(min, max) of the world-space positions the default scene places."""
    g = GltfFile(src)
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for _, mesh, world in g.placed_meshes():
        for prim in g.doc["meshes"][mesh]["primitives"]:
            pos = g.accessor(prim["attributes"]["POSITION"]) @ world[:3, :3].T + world[:3, 3]
            lo, hi = np.minimum(lo, pos.min(axis=0)), np.maximum(hi, pos.max(axis=0))
    return lo, hi


def framing_camera(src, fovy=40.0, direction=(0.0, 0.0, 1.0)):
    """(eye, at, up, fovy) of penumbra's camera for a glTF file without one
    (format/gltf/mod.rs, bare_mesh::framing_from): from +Z (or `direction`), the bounding
    sphere (centre of the bounds, half their diagonal) seen under 90 % of the vertical field of
    view."""
    lo, hi = world_bounds(src)
    centre, radius = (lo + hi) / 2, 0.5 * float(np.linalg.norm(hi - lo))
    distance = (radius if radius > 0 else 1.0) / np.sin(0.9 * np.radians(fovy) / 2)
    d = np.asarray(direction, dtype=np.float64)
    eye = centre + d / np.linalg.norm(d) * distance
    return tuple(float(x) for x in eye), tuple(float(x) for x in centre), (0.0, 1.0, 0.0), fovy


def write_gltf(path, positions, faces, normals=None, uvs=None, image_uri=None, material=None):
    """A `.gltf` and its `.bin` (beside it) of one mesh: float32 POSITION (and NORMAL,
    TEXCOORD_0 in glTF's convention), uint32 indices, one node, one material (`material`, or
    base colour `image_uri` as a texture, or white)."""
    arrays = [("POSITION", np.asarray(positions, dtype="<f4"), "VEC3")]
    if normals is not None:
        arrays.append(("NORMAL", np.asarray(normals, dtype="<f4"), "VEC3"))
    if uvs is not None:
        arrays.append(("TEXCOORD_0", np.asarray(uvs, dtype="<f4"), "VEC2"))
    idx = np.asarray(faces, dtype="<u4").reshape(-1)
    blob, views, accessors, attributes = bytearray(), [], [], {}
    for name, arr, kind in arrays:
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": arr.nbytes, "target": 34962})
        acc = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(arr), "type": kind}
        if name == "POSITION":
            acc["min"], acc["max"] = arr.min(axis=0).tolist(), arr.max(axis=0).tolist()
        attributes[name] = len(accessors)
        accessors.append(acc)
        blob += arr.tobytes()
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": idx.nbytes, "target": 34963})
    accessors.append({"bufferView": len(views) - 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"})
    blob += idx.tobytes()
    bin_path = os.path.splitext(path)[0] + ".bin"
    if material is None:
        material = {"pbrMetallicRoughness": {"metallicFactor": 0.0}}
        if image_uri is not None:
            material["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    doc = {
        "asset": {"version": "2.0", "generator": "penumbra bench/gltf_convert.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": len(accessors) - 1, "material": 0}]}],
        "materials": [material],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob), "uri": urllib.parse.quote(os.path.basename(bin_path))}],
    }
    if image_uri is not None:
        doc["images"] = [{"uri": image_uri}]
        doc["samplers"] = [{"wrapS": 33071, "wrapT": 33071}]
        doc["textures"] = [{"source": 0, "sampler": 0}]
    with open(bin_path + ".tmp", "wb") as f:
        f.write(bytes(blob))
    os.replace(bin_path + ".tmp", bin_path)
    with open(path + ".tmp", "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(path + ".tmp", path)
    return path
