"""Mitsuba 3's Cornell box (``mitsuba.cornell_box()``) as a penumbra ``.test`` scene: the
camera, the materials, the area light and every shape as world-space triangles, for
``mitsuba_cornell.py`` (which renders both) and ``--convert-only``."""

import numpy as np


def mitsuba_module(variant, threads=None):
    import drjit as dr
    import mitsuba as mi

    mi.set_variant(variant)
    if threads:
        dr.set_thread_count(threads)  # Dr.Jit's pool runs both the scalar and llvm renders
    return mi


def matrix_of(transform):
    """4x4 float64 numpy matrix of a Mitsuba Transform4f (scalar variant)."""
    return np.array(transform.matrix, dtype=np.float64).reshape(4, 4)


def rgb_of(spec, what):
    if spec.get("type") != "rgb":
        raise ValueError(f"{what}: only rgb values are converted, got {spec!r}")
    v = [float(x) for x in spec["value"]]
    return v * 3 if len(v) == 1 else v


def local_geometry(mi, kind):
    """Object-space vertices (V, 3), triangles (F, 3) and per-triangle outward normals."""
    if kind == "rectangle":
        # Mitsuba's rectangle: [-1, 1]^2 in the z = 0 plane, normal +z.
        v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float64)
        f = np.array([[0, 1, 2], [0, 2, 3]])
        n = np.array([[0, 0, 1], [0, 0, 1]], dtype=np.float64)
        return v, f, n
    if kind == "cube":
        # Mitsuba's own cube mesh ([-1, 1]^3), with its vertex normals giving the outside.
        m = mi.load_dict({"type": "cube"})
        v = np.array(m.vertex_positions_buffer(), dtype=np.float64).reshape(-1, 3)
        f = np.array(m.faces_buffer(), dtype=np.int64).reshape(-1, 3)
        vn = np.array(m.vertex_normals_buffer(), dtype=np.float64).reshape(-1, 3)
        n = vn[f].sum(axis=1)
        return v, f, n / np.linalg.norm(n, axis=1, keepdims=True)
    raise ValueError(f"shape type {kind!r} is not converted")


def world_triangles(mi, shape):
    """(F, 3, 3) world-space triangles wound counter-clockwise around the shape's normal."""
    v, f, n = local_geometry(mi, shape["type"])
    m = matrix_of(shape["to_world"]) if "to_world" in shape else np.eye(4)
    a, t = m[:3, :3], m[:3, 3]
    vw = v @ a.T + t
    nw = n @ np.linalg.inv(a)  # inverse transpose, row vectors
    tris = vw[f]
    cross = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    flip = (cross * nw).sum(axis=1) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return tris, nw / np.linalg.norm(nw, axis=1, keepdims=True)


def camera_of(sensor):
    """penumbra `camera` arguments and fovy from a Mitsuba perspective sensor."""
    if sensor["type"] != "perspective":
        raise ValueError("only perspective sensors are converted")
    m = matrix_of(sensor["to_world"])
    left, up, fwd, origin = m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3]
    # A proper look_at frame: left = up x forward. A mirrored to_world would flip the image.
    if np.linalg.norm(np.cross(up, fwd) / np.linalg.norm(np.cross(up, fwd)) - left / np.linalg.norm(left)) > 1e-5:
        raise ValueError("sensor to_world is not a look_at frame (mirrored or skewed)")
    film = sensor["film"]
    w, h = int(film["width"]), int(film["height"])
    fov = float(sensor["fov"])
    axis = sensor.get("fov_axis", "x")
    if axis == "smaller":
        axis = "x" if w <= h else "y"
    elif axis == "larger":
        axis = "x" if w >= h else "y"
    half = np.radians(fov) / 2
    if axis == "x":
        tan_y = np.tan(half) * h / w
    elif axis == "y":
        tan_y = np.tan(half)
    elif axis == "diagonal":
        tan_y = np.tan(half) * h / np.hypot(w, h)
    else:
        raise ValueError(f"fov_axis {axis!r}")
    fovy = float(np.degrees(2 * np.arctan(tan_y)))
    return origin, origin + fwd, up, fovy, (w, h)


def fmt(*xs):
    return " ".join(f"{float(x):.9g}" for x in xs)


def convert(
    mi,
    scene,
    max_depth,
    spp,
    backplate=True,
    output="penumbra_cornell.png",
    light="triangles",
    rr_depth=None,
    sampler=None,
):
    """The `.test` text of a Mitsuba scene dict (Mitsuba's max_depth convention).

    Russian roulette starts where Mitsuba's does: its `rr_depth` (default 5) is the depth
    from which a path may end, depth k being reached at the k-th hit, which is penumbra's
    `rrdepth k` (the bounce leaving the k-th hit is the first that roulette may end).
    `rr_depth=1` gives the course's rule (roulette from the first bounce). `sampler` (None:
    penumbra's default, stratified) writes a `sampler` command.

    `light="quad"` writes rectangle emitters as `quadLight` instead (black, not reflecting:
    not Mitsuba's light; kept to measure the difference)."""
    bsdfs = {k: v for k, v in scene.items() if isinstance(v, dict) and v.get("type") == "diffuse"}
    origin, target, up, fovy, (w, h) = camera_of(scene["sensor"])
    integ = scene["integrator"]
    if integ["type"] != "path":
        raise ValueError("only the path integrator is converted")
    depth = -1 if max_depth < 0 else max_depth - 1  # Mitsuba path vertices -> penumbra bounces
    out = (
        [
            "# Converted by bench/mitsuba_cornell.py from mitsuba.cornell_box() (do not edit).",
            f"size {w} {h}",
            f"camera {fmt(*origin)} {fmt(*target)} {fmt(*up)} {fmt(fovy)}",
            "integrator pathtracer",
            "nexteventestimation mis",
            "importancesampling brdf",
            "russianroulette on",
            f"rrdepth {rr_depth or integ.get('rr_depth', 5)}",
            f"maxdepth {depth}",
            f"spp {spp}",
            "gamma 1",
            "filter box",
        ]
        + ([f"sampler {sampler}"] if sampler else [])
        + [
            f"output {output}",
            "ambient 0 0 0",
            "specular 0 0 0",
            "shininess 1",
        ]
    )
    nv = 0
    for name, shape in scene.items():
        if not isinstance(shape, dict) or shape.get("type") not in ("rectangle", "cube"):
            continue
        ref = shape["bsdf"]
        bsdf = bsdfs[ref["id"]] if ref.get("type") == "ref" else ref
        if bsdf["type"] != "diffuse":
            raise ValueError(f"{name}: only diffuse BSDFs are converted")
        kd = rgb_of(bsdf["reflectance"], name)
        tris, normals = world_triangles(mi, shape)
        emitter = shape.get("emitter")
        if emitter is not None and light == "quad" and shape["type"] == "rectangle":
            # corner a, edges ab and ac with ac x ab along the rectangle's normal.
            a, b, c = tris[0]  # (a, b, c) counter-clockwise: (b - a) x (c - a) = normal
            ac, ab = b - a, (tris[1][2] - a)
            out.append(f"# {name}: quadLight (black)")
            out.append(f"quadLight {fmt(*a, *ab, *ac, *rgb_of(emitter['radiance'], name))}")
            continue
        out.append(f"# {name} ({shape['type']}, {len(tris)} triangles)")
        out.append(f"diffuse {fmt(*kd)}")
        if emitter is not None:
            if emitter["type"] != "area":
                raise ValueError(f"{name}: only area emitters are converted")
            out.append(f"emission {fmt(*rgb_of(emitter['radiance'], name))}")
        for tri in tris:
            for p in tri:
                out.append(f"vertex {fmt(*p)}")
            out.append(f"tri {nv} {nv + 1} {nv + 2}")
            nv += 3
        if emitter is not None:
            out.append("emission 0 0 0")
            if backplate:
                # Mitsuba's diffuse BSDF is one-sided: the light's back is black. penumbra
                # shades both sides, so an absorbing sheet just behind the light stands in.
                out.append(f"# {name}: black backing sheet (Mitsuba's light is black behind)")
                out.append("diffuse 0 0 0")
                for tri, n in zip(tris, normals, strict=True):
                    for p in tri - 1e-3 * n:
                        out.append(f"vertex {fmt(*p)}")
                    out.append(f"tri {nv} {nv + 1} {nv + 2}")
                    nv += 3
    return "\n".join(out) + "\n"
