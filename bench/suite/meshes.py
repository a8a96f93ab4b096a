"""Mesh files as penumbra reads them (docs/scene-format.md, `mesh`), for the Mitsuba side: OBJ
(fan-triangulated polygons, `usemtl` groups with their MTL `Kd`, `Ks`, `Ns`, `Ke`, shading
normals only for faces whose corners all have one) and PLY (binary or ASCII triangles). Each
file becomes parts of one material and one kind of normal, written as little-endian PLY files
that Mitsuba's own `ply` plugin loads; so Mitsuba sees the triangles, winding and normals
that penumbra sees."""

import os

import numpy as np

from .testfile import ConversionError

PLY_TYPES = {
    "char": "i1",
    "uchar": "u1",
    "int8": "i1",
    "uint8": "u1",
    "short": "i2",
    "ushort": "u2",
    "int16": "i2",
    "uint16": "u2",
    "int": "i4",
    "uint": "u4",
    "int32": "i4",
    "uint32": "u4",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
    "float64": "f8",
}


class Part:
    """Triangles of one OBJ material (None: no `usemtl`) with or without shading normals."""

    def __init__(self, material, positions, faces, normals=None, uvs=None):
        self.material = material  # MTL overrides: {"diffuse": (r, g, b), ...}; {} for none
        self.positions = positions  # (V, 3) float
        self.faces = faces  # (F, 3) int
        self.normals = normals  # (V, 3) or None
        self.uvs = uvs  # (V, 2) in penumbra's convention (origin bottom-left) or None


# MTL statements that penumbra reads but the converter does not express (`mtl_material.rs`).
MTL_UNCONVERTED = {
    "map_ks": "map_Ks (specular texture)",
    "map_d": "map_d (alpha cut-out at 0.5)",
    "bump": "bump map",
    "map_bump": "bump map",
    "norm": "normal map",
    "map_pr": "map_Pr (brdf pbr)",
    "map_pm": "map_Pm (brdf pbr)",
    "pr": "Pr (brdf pbr)",
    "pm": "Pm (brdf pbr)",
}


def find_texture(mtl_dir, name):
    """The file an MTL map names, as penumbra's `find_texture` finds it (relative to the MTL's
    folder, backslashes as separators, each component matched exactly or else ignoring case,
    the first in name order); None if there is none (penumbra then warns and leaves the map
    out)."""
    name = name.replace("\\", "/")
    exact = os.path.join(mtl_dir, name)
    if os.path.isfile(exact):
        return os.path.normpath(exact)
    cur = "/" if os.path.isabs(name) else mtl_dir
    for comp in [c for c in name.split("/") if c and c != "."]:
        if comp == "..":
            cur = os.path.dirname(cur)
            continue
        try:
            entries = sorted(os.listdir(cur))
        except OSError:
            return None
        hit = comp if comp in entries else next((e for e in entries if e.lower() == comp.lower()), None)
        if hit is None:
            return None
        cur = os.path.join(cur, hit)
    return os.path.normpath(cur) if os.path.isfile(cur) else None


def read_mtl(path):
    """{material name: overrides} with penumbra's meaning of Kd, Ks, Ns, Ke and map_Kd (an sRGB,
    repeating texture that replaces Kd where faces have uvs); what the converter does not
    express goes to "unconverted" as (where, what) strings."""
    from .testfile import Texture

    keys = {"kd": "diffuse", "ks": "specular", "ns": "shininess", "ke": "emission"}
    out, cur = {}, None
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, start=1):
            t = line.split()
            if not t:
                continue
            k = t[0].lower()
            where = f"{os.path.basename(path)}:{number}"
            if k == "newmtl":
                cur = out.setdefault(" ".join(t[1:]), {})
            elif cur is None:
                continue
            elif k in keys:
                cur[keys[k]] = tuple(float(x) for x in t[1:4]) if k != "ns" else float(t[1])
            elif k == "map_kd":
                if t[1].startswith("-"):
                    cur.setdefault("unconverted", []).append(f"{where}: map_Kd options {t[1]}")
                    continue
                found = find_texture(os.path.dirname(path), " ".join(t[1:]))
                if found:
                    cur["diffusemap"] = Texture(found, "srgb", "repeat")
            elif k in MTL_UNCONVERTED:
                cur.setdefault("unconverted", []).append(f"{where}: {MTL_UNCONVERTED[k]}")
            elif (k == "d" and float(t[-1]) < 1) or (k == "tr" and float(t[1]) > 0):
                cur.setdefault("unconverted", []).append(f"{where}: {t[0]} {t[-1]} (stochastic transparency)")
            elif k == "illum" and t[1] in ("4", "6", "7"):
                cur.setdefault("unconverted", []).append(f"{where}: illum {t[1]} (dielectric)")
    for m in out.values():
        if "unconverted" in m:
            m["unconverted"] = tuple(m["unconverted"])
    return out


def read_obj(path):
    """The parts of an OBJ file (see `Part`)."""
    pos, nrm, tex = [], [], []
    groups = {}  # (material name, with normals, with uvs) -> list of (position, normal, uv index) corners
    mtl, current = {}, None
    base = os.path.dirname(path)
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                pos.append([float(x) for x in t[1:4]])
            elif t[0] == "vn":
                nrm.append([float(x) for x in t[1:4]])
            elif t[0] == "vt":
                tex.append([float(x) for x in t[1:3]])
            elif t[0] == "mtllib":
                mtl.update(read_mtl(os.path.join(base, " ".join(t[1:]))))
            elif t[0] == "usemtl":
                current = " ".join(t[1:])
            elif t[0] == "f":
                corners = []
                for c in t[1:]:
                    s = c.split("/")
                    vi = int(s[0])
                    vi = vi - 1 if vi > 0 else len(pos) + vi
                    ni = ti = -1
                    if len(s) > 2 and s[2]:
                        ni = int(s[2])
                        ni = ni - 1 if ni > 0 else len(nrm) + ni
                    if len(s) > 1 and s[1]:
                        ti = int(s[1])
                        ti = ti - 1 if ti > 0 else len(tex) + ti
                    corners.append((vi, ni, ti))
                with_normals = all(c[1] >= 0 for c in corners)
                with_uvs = all(c[2] >= 0 for c in corners)
                tris = groups.setdefault((current, with_normals, with_uvs), [])
                for i in range(1, len(corners) - 1):
                    tris.append((corners[0], corners[i], corners[i + 1]))
    pos = np.array(pos, dtype=np.float64)
    nrm = np.array(nrm, dtype=np.float64).reshape(-1, 3)
    tex = np.array(tex, dtype=np.float64).reshape(-1, 2)
    parts = []
    for (name, with_normals, with_uvs), tris in groups.items():
        if name is not None and name not in mtl:
            raise ConversionError(f"{path}: usemtl {name!r} names no material of its MTL files")
        corners = np.array(tris, dtype=np.int64).reshape(-1, 3)
        # One Mitsuba vertex per distinct (position, normal, uv) of the corners.
        cols = [0] + ([1] if with_normals else []) + ([2] if with_uvs else [])
        keys, inverse = np.unique(corners[:, cols], axis=0, return_inverse=True)
        keys = keys.reshape(-1, len(cols))
        normals = nrm[keys[:, 1]] if with_normals else None
        uvs = tex[keys[:, -1]] if with_uvs else None
        parts.append(Part(mtl.get(name, {}), pos[keys[:, 0]], inverse.reshape(-1, 3), normals, uvs))
    return parts


def read_ply(path):
    """The one part of a PLY file of triangles."""
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise ConversionError(f"{path}: not a PLY file")
        fmt, elements = None, []
        while True:
            t = f.readline().decode("ascii", "replace").split()
            if not t:
                continue
            if t[0] == "format":
                fmt = t[1]
            elif t[0] == "element":
                elements.append((t[1], int(t[2]), []))
            elif t[0] == "property":
                elements[-1][2].append(t[1:])
            elif t[0] == "end_header":
                break
        data = f.read()
    if fmt == "ascii":
        return read_ply_ascii(path, data, elements)
    end = "<" if fmt == "binary_little_endian" else ">"
    offset, vertex, faces = 0, None, None
    for name, count, props in elements:
        fields = []
        for p in props:
            if p[0] == "list":
                fields += [("n", end + PLY_TYPES[p[1]]), ("idx", end + PLY_TYPES[p[2]], (3,))]
            else:
                fields.append((p[-1], end + PLY_TYPES[p[0]]))
        dt = np.dtype(fields)
        arr = np.frombuffer(data, dtype=dt, count=count, offset=offset)
        offset += dt.itemsize * count
        if name == "vertex":
            vertex = arr
        elif name == "face":
            if count and not (arr["n"] == 3).all():
                raise ConversionError(f"{path}: PLY faces other than triangles are not read by the suite")
            faces = arr["idx"].astype(np.int64)
    return ply_part(path, vertex, faces)


def read_ply_ascii(path, data, elements):
    lines = iter(data.decode("ascii").splitlines())
    vertex, faces = None, None
    for name, count, props in elements:
        rows = [next(lines).split() for _ in range(count)]
        if name == "vertex":
            names = [p[-1] for p in props]
            vertex = {n: np.array([float(r[i]) for r in rows]) for i, n in enumerate(names)}
        elif name == "face":
            if any(r[0] != "3" for r in rows):
                raise ConversionError(f"{path}: PLY faces other than triangles are not read by the suite")
            faces = np.array([[int(x) for x in r[1:4]] for r in rows], dtype=np.int64)
    return ply_part(path, vertex, faces)


def ply_part(path, vertex, faces):
    if vertex is None or faces is None:
        raise ConversionError(f"{path}: PLY without vertex or face element")
    p = np.stack([vertex["x"], vertex["y"], vertex["z"]], axis=1).astype(np.float64)
    names = vertex.dtype.names if hasattr(vertex, "dtype") else tuple(vertex)
    n = uv = None
    if "nx" in names:
        n = np.stack([vertex["nx"], vertex["ny"], vertex["nz"]], axis=1).astype(np.float64)
    for a, b in (("u", "v"), ("s", "t"), ("texture_u", "texture_v")):
        if a in names and b in names:
            uv = np.stack([vertex[a], vertex[b]], axis=1).astype(np.float64)
            break
    return [Part({}, p, faces, n, uv)]


def read_mesh(path):
    """The parts of an OBJ or PLY file, as penumbra's `mesh` reads it."""
    if not os.path.exists(path):
        raise ConversionError(f"{path}: mesh file not found")
    ext = os.path.splitext(path)[1].lower()
    if ext == ".obj":
        return read_obj(path)
    if ext == ".ply":
        return read_ply(path)
    raise ConversionError(f"{path}: mesh format {ext!r} is not read by the suite")


def write_ply(path, positions, faces, normals=None, uvs=None):
    """A little-endian binary PLY of float positions (and normals, and uvs) and int triangles.
    `uvs` are in penumbra's convention (origin bottom-left) and written as Mitsuba reads them:
    (u, 1 - v) (see the module's doc and `checks.uv_orientation`)."""
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if normals is not None:
        fields += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
    if uvs is not None:
        fields += [("u", "<f4"), ("v", "<f4")]
    v = np.empty(len(positions), dtype=fields)
    v["x"], v["y"], v["z"] = positions.T
    if normals is not None:
        v["nx"], v["ny"], v["nz"] = normals.T
    if uvs is not None:
        v["u"], v["v"] = uvs[:, 0], 1.0 - uvs[:, 1]
    f = np.empty(len(faces), dtype=[("n", "u1"), ("idx", "<i4", (3,))])
    f["n"], f["idx"] = 3, faces
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(v)}"]
    header += [f"property float {name}" for name, _ in fields]
    header += [f"element face {len(f)}", "property list uchar int vertex_indices", "end_header"]
    tmp = path + ".tmp"
    with open(tmp, "wb") as out:
        out.write(("\n".join(header) + "\n").encode("ascii"))
        out.write(v.tobytes())
        out.write(f.tobytes())
    os.replace(tmp, path)


def diffuse_copy(obj_path, out_dir):
    """A copy of an OBJ whose MTL keeps each material's `Kd` and drops its `Ks`, `Ns` and the
    texture maps: the scene then has only constant diffuse faces,
    which both renderers express alike. Returns the copy's path (written once)."""
    name = os.path.splitext(os.path.basename(obj_path))[0] + "_diffuse"
    out_obj = os.path.join(out_dir, name + ".obj")
    if os.path.exists(out_obj):
        return out_obj
    os.makedirs(out_dir, exist_ok=True)
    base = os.path.dirname(obj_path)
    mtl_lines = []
    with open(obj_path, encoding="utf-8", errors="replace") as f:
        obj_lines = f.read().splitlines()
    for i, line in enumerate(obj_lines):
        t = line.split()
        if t and t[0] == "mtllib":
            with open(os.path.join(base, " ".join(t[1:])), encoding="utf-8", errors="replace") as m:
                for ml in m:
                    mt = ml.split()
                    if mt and mt[0] in ("newmtl", "Kd", "Ke"):
                        mtl_lines.append(ml.strip())
            obj_lines[i] = f"mtllib {name}.mtl"
    with open(os.path.join(out_dir, name + ".mtl"), "w") as m:
        m.write("\n".join(mtl_lines) + "\n")
    with open(out_obj + ".tmp", "w") as o:
        o.write("\n".join(obj_lines) + "\n")
    os.replace(out_obj + ".tmp", out_obj)
    return out_obj


def textured_copy(obj_path, out_dir):
    """A copy of an OBJ whose MTL keeps each material's `Kd`, `Ke` and `map_Kd` (the latter as
    the absolute path of the file penumbra would find) and drops the rest: `Ks` and `Ns` (a
    Phong lobe Mitsuba has no equivalent of), bump and normal maps (Mitsuba's `bumpmap` and
    `normalmap` BSDFs define the perturbation differently), `map_d`, `d`, `Tr` and `illum`.
    Returns the copy's path (written once)."""
    name = os.path.splitext(os.path.basename(obj_path))[0] + "_textured"
    out_obj = os.path.join(out_dir, name + ".obj")
    if os.path.exists(out_obj):
        return out_obj
    os.makedirs(out_dir, exist_ok=True)
    base = os.path.dirname(obj_path)
    mtl_lines = []
    with open(obj_path, encoding="utf-8", errors="replace") as f:
        obj_lines = f.read().splitlines()
    for i, line in enumerate(obj_lines):
        t = line.split()
        if t and t[0] == "mtllib":
            mtl = os.path.join(base, " ".join(t[1:]))
            with open(mtl, encoding="utf-8", errors="replace") as m:
                for ml in m:
                    mt = ml.split()
                    if mt and mt[0].lower() in ("newmtl", "kd", "ke"):
                        mtl_lines.append(ml.strip())
                    elif mt and mt[0].lower() == "map_kd":
                        if mt[1].startswith("-"):
                            raise ConversionError(f"{mtl}: map_Kd options {mt[1]} not carried by textured_copy")
                        found = find_texture(os.path.dirname(mtl), " ".join(mt[1:]))
                        if found:
                            mtl_lines.append(f"map_Kd {found}")
            obj_lines[i] = f"mtllib {name}.mtl"
    with open(os.path.join(out_dir, name + ".mtl"), "w") as m:
        m.write("\n".join(mtl_lines) + "\n")
    with open(out_obj + ".tmp", "w") as o:
        o.write("\n".join(obj_lines) + "\n")
    os.replace(out_obj + ".tmp", out_obj)
    return out_obj
