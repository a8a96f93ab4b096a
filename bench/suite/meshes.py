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

    def __init__(self, material, positions, faces, normals=None):
        self.material = material  # MTL overrides: {"diffuse": (r, g, b), ...}; {} for none
        self.positions = positions  # (V, 3) float
        self.faces = faces  # (F, 3) int
        self.normals = normals  # (V, 3) or None


def read_mtl(path):
    """{material name: overrides} with penumbra's meaning of Kd, Ks, Ns, Ke."""
    keys = {"Kd": "diffuse", "Ks": "specular", "Ns": "shininess", "Ke": "emission"}
    out, cur = {}, None
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "newmtl":
                cur = out.setdefault(" ".join(t[1:]), {})
            elif t[0] in keys and cur is not None:
                v = tuple(float(x) for x in t[1:4]) if t[0] != "Ns" else float(t[1])
                cur[keys[t[0]]] = v
    return out


def read_obj(path):
    """The parts of an OBJ file (see `Part`)."""
    pos, nrm = [], []
    groups = {}  # (material name, with normals) -> list of (position index, normal index) corners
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
                    ni = -1
                    if len(s) > 2 and s[2]:
                        ni = int(s[2])
                        ni = ni - 1 if ni > 0 else len(nrm) + ni
                    corners.append((vi, ni))
                with_normals = all(n >= 0 for _, n in corners)
                tris = groups.setdefault((current, with_normals), [])
                for i in range(1, len(corners) - 1):
                    tris.append((corners[0], corners[i], corners[i + 1]))
    pos = np.array(pos, dtype=np.float64)
    nrm = np.array(nrm, dtype=np.float64).reshape(-1, 3)
    parts = []
    for (name, with_normals), tris in groups.items():
        if name is not None and name not in mtl:
            raise ConversionError(f"{path}: usemtl {name!r} names no material of its MTL files")
        corners = np.array(tris, dtype=np.int64).reshape(-1, 2)
        if with_normals:
            # One Mitsuba vertex per distinct (position, normal) pair.
            keys, inverse = np.unique(corners, axis=0, return_inverse=True)
            parts.append(Part(mtl.get(name, {}), pos[keys[:, 0]], inverse.reshape(-1, 3), nrm[keys[:, 1]]))
        else:
            used, inverse = np.unique(corners[:, 0], return_inverse=True)
            parts.append(Part(mtl.get(name, {}), pos[used], inverse.reshape(-1, 3)))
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
    n = None
    if "nx" in names:
        n = np.stack([vertex["nx"], vertex["ny"], vertex["nz"]], axis=1).astype(np.float64)
    return [Part({}, p, faces, n)]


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


def write_ply(path, positions, faces, normals=None):
    """A little-endian binary PLY of float positions (and normals) and int triangles."""
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if normals is not None:
        fields += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
    v = np.empty(len(positions), dtype=fields)
    v["x"], v["y"], v["z"] = positions.T
    if normals is not None:
        v["nx"], v["ny"], v["nz"] = normals.T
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
    texture maps (which penumbra does not read yet): the scene then has only diffuse faces,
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
