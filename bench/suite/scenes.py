"""The suite's scenes, each written once as penumbra `.test` text (a function of the image width)
and converted to Mitsuba by `to_mitsuba.py`. Meshes come from ../shared (never copied into the
repository); a scene whose files are absent is skipped with a message by the runner.

Common settings (`header`): path tracer with MIS next event estimation, BSDF sampling,
Russian roulette from the 5th bounce (Mitsuba's rr_depth 5), maxdepth 7 (Mitsuba max_depth 8),
box pixel filter, and the course's defaults for the rest."""

import os
from dataclasses import dataclass, field

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def shared_dir():
    """../shared beside the repository (a worktree under wt/ has it two levels up), or
    $PENUMBRA_SHARED."""
    if os.environ.get("PENUMBRA_SHARED"):
        return os.environ["PENUMBRA_SHARED"]
    near = os.path.join(os.path.dirname(ROOT), "shared")
    far = os.path.join(os.path.dirname(os.path.dirname(ROOT)), "shared")
    return near if os.path.isdir(near) or not os.path.isdir(far) else far


SHARED = shared_dir()
MODELS = os.path.join(SHARED, "models")
ENVMAPS = os.path.join(SHARED, "envmaps")
COURSE = os.path.join(SHARED, "scenes", "course", "hw4")
MAXDEPTH = 7


@dataclass
class SceneSpec:
    """A scene of the suite. `text(width, derived_dir)` gives its `.test` text; `mitsuba`
    says whether the converter is expected to express it (if not, the converter's error is
    the reason given, and the reference is penumbra's own)."""

    name: str
    kind: str
    text: object
    spp: int = 32
    mitsuba: bool = True
    flatten_instances: bool = False  # Mitsuba side: see to_mitsuba.convert
    ref_scale: int = 1  # references at this many times --ref-spp (noisy scenes: floor under 0.5 %)
    needs: list = field(default_factory=list)
    note: str = ""


def header(width, height, eye, at, up, fovy, extra=()):
    return [
        f"size {width} {height}",
        f"camera {' '.join(map(str, (*eye, *at, *up, fovy)))}",
        "integrator pathtracer",
        "nexteventestimation mis",
        "importancesampling brdf",
        "russianroulette on",
        "rrdepth 5",
        f"maxdepth {MAXDEPTH}",
        "filter box",
        "gamma 1",
        "ambient 0 0 0",
        "specular 0 0 0",
        *extra,
    ]


def quad(lines, corner, edge_u, edge_v):
    """Two triangles over a parallelogram, front (counter-clockwise) along edge_u x edge_v."""
    a = np.asarray(corner, dtype=float)
    u, v = np.asarray(edge_u, dtype=float), np.asarray(edge_v, dtype=float)
    for p in (a, a + u, a + u + v, a + v):
        lines.append("vertex " + " ".join(f"{x:.6g}" for x in p))
    n = sum(1 for x in lines if x.startswith("vertex ")) - 4
    lines += [f"tri {n} {n + 1} {n + 2}", f"tri {n} {n + 2} {n + 3}"]


def light(lines, corner, edge_u, edge_v, radiance):
    """An emissive, black-reflecting parallelogram facing edge_u x edge_v."""
    lines += ["diffuse 0 0 0", "emission " + " ".join(map(str, radiance))]
    quad(lines, corner, edge_u, edge_v)
    lines.append("emission 0 0 0")


# ------------------------------------------------------------------ Cornell box and armadillo


def cornell_text(width, drop=()):
    """Mitsuba's own Cornell box through mitsuba_scene.convert (the existing conversion), at
    this width, with some of its shapes left out."""
    from mitsuba_scene import convert, mitsuba_module

    mi = mitsuba_module("scalar_rgb")
    d = mi.cornell_box()
    d["sensor"]["film"]["width"] = d["sensor"]["film"]["height"] = width
    for k in drop:
        del d[k]
    return convert(mi, d, MAXDEPTH + 1, 64, output="cornell.exr")


def cornell(width, derived):
    return cornell_text(width)


def armadillo(width, derived):
    s = 1.45 / (97.08 + 54.24)  # its height, 151 units, to 1.45 of the box's 2
    lines = cornell_text(width, drop=("small-box", "large-box")).splitlines()
    lines += [
        "diffuse 0.75 0.72 0.65",
        "pushTransform",
        f"translate 0 {-1 + 54.24 * s:.6g} 0",
        "rotate 0 1 0 180",
        f"scale {s:.6g} {s:.6g} {s:.6g}",
        f"mesh {MODELS}/armadillo/armadillo.ply",
        "popTransform",
    ]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ the course's scenes


def course(file, width):
    """A course scene by path, its `size` scaled to this width (all else as the course has it)."""

    def text(_width, derived):
        with open(os.path.join(COURSE, file)) as f:
            lines = f.read().splitlines()
        for i, line in enumerate(lines):
            t = line.split()
            if t and t[0] == "size":
                w, h = int(t[1]), int(t[2])
                lines[i] = f"size {_width * width // 256} {max(1, round(h * _width * width / 256 / w))}"
        return "\n".join(lines) + "\n"

    return text


# ------------------------------------------------------------------ glass, interior, lights


def glass(width, derived):
    lines = header(width, width, (0, 1.1, 3.4), (0, 0.45, 0), (0, 1, 0), 38)
    lines.append("diffuse 0.7 0.7 0.7")
    quad(lines, (-4, 0, 4), (8, 0, 0), (0, 0, -8))  # floor, facing +y
    quad(lines, (-4, 0, -1.5), (8, 0, 0), (0, 4, 0))  # back wall, facing +z
    light(lines, (-1.6, 2.4, -0.2), (0.4, 0, 0), (0, 0, 0.4), (60, 57, 50))  # small, facing down
    lines += ["transmission 1 1 1", "ior 1.5", "sphere 0 0.5 0 0.5", "transmission 0 0 0"]
    lines += ["diffuse 0.6 0.2 0.15", "sphere 1.1 0.25 -0.6 0.25"]
    return "\n".join(lines) + "\n"


def sponza(width, derived):
    from .meshes import diffuse_copy

    obj = diffuse_copy(f"{MODELS}/sponza/sponza.obj", derived)
    lines = header(width, width * 3 // 4, (13.5, 2.2, -1.0), (-6, 5.5, 0.8), (0, 1, 0), 60)
    lines += ["diffuse 0.7 0.7 0.7", f"mesh {obj}"]
    # A large light above the roof's opening, facing down: all light enters through it.
    light(lines, (-14, 19, -5), (28, 0, 0), (0, 0, 10), (6, 6, 5.6))
    return "\n".join(lines) + "\n"


def many_lights(width, derived):
    lines = header(width, width, (0, 2.6, 5.5), (0, 0.4, 0), (0, 1, 0), 42)
    # penumbra's light BVH (its variance only; Mitsuba picks emitters its own way).
    lines.append("lightselection bvh")
    lines.append("diffuse 0.7 0.7 0.7")
    quad(lines, (-6, 0, 6), (12, 0, 0), (0, 0, -12))
    quad(lines, (-6, 0, -3), (12, 0, 0), (0, 6, 0))
    lines += ["diffuse 0.2 0.35 0.7", "sphere -1 0.5 0 0.5", "diffuse 0.7 0.5 0.2", "sphere 1.1 0.4 0.6 0.4"]
    # 400 small sphere lights of equal mean radiance in three colours, on a grid.
    colours = ((12, 9, 6), (6, 12, 9), (9, 6, 12))
    lines.append("diffuse 0 0 0")
    for i in range(20):
        for j in range(20):
            lines.append("emission " + " ".join(map(str, colours[(i + j) % 3])))
            lines.append(
                f"sphere {-2.85 + 0.3 * i:.4g} {1.6 + 0.15 * ((i * 7 + j * 3) % 5):.4g} {-2.5 + 0.3 * j:.4g} 0.03"
            )
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ camera effects, instancing


def spheres_row(width, extra, motion):
    lines = header(width, width * 9 // 16, (0, 1.5, 4), (0, 0.8, -6), (0, 1, 0), 40, extra)
    lines.append("diffuse 0.5 0.5 0.45")
    quad(lines, (-20, 0, 10), (40, 0, 0), (0, 0, -50))
    light(lines, (-3, 6, -8), (6, 0, 0), (0, 0, 6), (4, 4, 4))
    colours = ((0.9, 0.2, 0.2), (0.9, 0.6, 0.1), (0.2, 0.8, 0.3), (0.2, 0.4, 0.9), (0.7, 0.3, 0.8))
    for k, c in enumerate(colours):
        lines.append("diffuse " + " ".join(map(str, c)))
        x, z = -2.4 + 1.2 * k, -3.0 * k
        if motion and k % 2 == 0:
            lines += ["pushTransform", f"translate {x} 0.8 {z}", "motionTranslate 0.8 0.3 0", "sphere 0 0 0 0.8"]
            lines.append("popTransform")
        else:
            lines.append(f"sphere {x} 0.8 {z} 0.8")
    return "\n".join(lines) + "\n"


def depth_of_field(width, derived):
    return spheres_row(width, ["lens 0.15 10.2"], motion=False)


def motion_blur(width, derived):
    return spheres_row(width, ["shutter 0 1"], motion=True)


def instances(width, derived):
    lines = header(width, width * 9 // 16, (60, -40, 22), (60, 40, 0), (0, 0, 1), 45)
    lines.append("diffuse 0.3 0.3 0.32")
    quad(lines, (-20, -20, 0), (180, 0, 0), (0, 140, 0))
    light(lines, (-20, -20, 60), (0, 140, 0), (180, 0, 0), (2.5, 2.5, 2.3))
    rng = np.random.default_rng(7)
    palette = ((0.7, 0.05, 0.05), (0.1, 0.1, 0.1), (0.8, 0.8, 0.8), (0.1, 0.25, 0.7))
    for i in range(50):
        for j in range(40):
            c = palette[rng.integers(len(palette))]
            x, y = -10 + 3.0 * i + rng.uniform(-0.4, 0.4), -10 + 3.0 * j + rng.uniform(-0.4, 0.4)
            lines += ["pushTransform", f"translate {x:.4g} {y:.4g} 0", f"rotate 0 0 1 {rng.uniform(0, 360):.4g}"]
            lines += [
                "scale 0.6 0.6 0.6",
                "diffuse " + " ".join(map(str, c)),
                "mesh " + os.path.join(ROOT, "scenes", "meshes", "car.obj"),
                "popTransform",
            ]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ the appearance model


def spot(width, derived):
    """Spot the cow with its sRGB texture (its OBJ has `vt` but no mtllib: bound with
    `texture` + `diffusemap`) on a grey floor, under an overcast sky and a square area light."""
    extra = ["mipmap off", f"envmap {ENVMAPS}/kloppenheim_06_1k.hdr 1 60"]
    lines = header(width, width * 3 // 4, (0.4, 0.9, 3.6), (0, 0.05, 0), (0, 1, 0), 34, extra)
    lines.append("diffuse 0.6 0.6 0.6")
    quad(lines, (-4, -0.737, 4), (8, 0, 0), (0, 0, -8))  # floor, facing +y
    light(lines, (-1.8, 2.6, 0.4), (0.8, 0, 0), (0, 0, 0.8), (12, 11.4, 10.5))  # facing down
    lines += [
        f"texture spot {MODELS}/spot/spot_texture.png srgb repeat",
        "diffusemap spot",
        "diffuse 1 1 1",
        "pushTransform",
        "rotate 0 1 0 150",
        f"mesh {MODELS}/spot/spot_triangulated.obj",
        "popTransform",
        "diffusemap none",
    ]
    return "\n".join(lines) + "\n"


# (base colour, roughness) of the metal spheres, left to right: white at four roughnesses,
# then gold and copper. `metals_analysis.py` names them in this order.
METALS = (
    ((0.95, 0.95, 0.95), 0.15),
    ((0.95, 0.95, 0.95), 0.3),
    ((0.95, 0.95, 0.95), 0.5),
    ((0.95, 0.95, 0.95), 0.7),
    ((1.0, 0.78, 0.34), 0.3),
    ((0.95, 0.64, 0.54), 0.5),
)
METAL_RADIUS = 0.4


def metal_centres():
    return [(-2.25 + 0.9 * k, METAL_RADIUS, 0.0) for k in range(len(METALS))]


METALS_CAMERA = ((0, 0.9, 4.2), (0, 0.4, 0), (0, 1, 0), 36)


def metals(width, derived):
    """A row of rough metal spheres (`brdf pbr`, `metallic 1`) on a grey floor under a
    daylight sky."""
    eye, at, up, fovy = METALS_CAMERA
    extra = [f"envmap {ENVMAPS}/royal_esplanade_1k.hdr 1 30"]
    lines = header(width, width // 2, eye, at, up, fovy, extra)
    lines.append("diffuse 0.35 0.35 0.35")
    quad(lines, (-8, 0, 6), (16, 0, 0), (0, 0, -14))  # floor, facing +y
    lines += ["brdf pbr", "metallic 1"]
    for (base, rough), (x, y, z) in zip(METALS, metal_centres(), strict=True):
        lines += ["diffuse " + " ".join(map(str, base)), f"roughness {rough}", f"sphere {x} {y} {z} {METAL_RADIUS}"]
    return "\n".join(lines) + "\n"


def sponza_tex(width, derived):
    """The Dabrovic Sponza with its map_Kd textures (bump maps and Ks left out on both sides:
    `meshes.textured_copy`), lit by a daylight sky through the open roof."""
    from .meshes import textured_copy

    obj = textured_copy(f"{MODELS}/sponza/sponza.obj", derived)
    extra = ["mipmap off", f"envmap {ENVMAPS}/royal_esplanade_1k.hdr 1.5 0"]
    lines = header(width, width * 3 // 4, (13.5, 2.2, -1.0), (-6, 5.5, 0.8), (0, 1, 0), 60, extra)
    lines += ["diffuse 0.7 0.7 0.7", f"mesh {obj}"]
    return "\n".join(lines) + "\n"


SCENES = [
    SceneSpec("cornell", "Mitsuba's Cornell box", cornell),
    SceneSpec("armadillo", "346k-triangle scan in the box", armadillo, needs=[f"{MODELS}/armadillo/armadillo.ply"]),
    SceneSpec(
        "ggx",
        "course GGX spheres (hw4/ggx.test)",
        course("ggx.test", 256),
        mitsuba=False,
        needs=[f"{COURSE}/ggx.test"],
        note="course settings: NEE on, maxdepth -1, RR from bounce 1",
    ),
    SceneSpec(
        "mis",
        "course Veach MIS (hw4/mis.test)",
        course("mis.test", 192),
        mitsuba=False,
        needs=[f"{COURSE}/mis.test"],
        note="course settings: maxdepth 1, no RR",
    ),
    SceneSpec("glass", "smooth glass sphere, caustic", glass, spp=64),
    SceneSpec(
        "sponza",
        "Sponza lit through its roof (MTL Kd only)",
        sponza,
        needs=[f"{MODELS}/sponza/sponza.obj"],
    ),
    SceneSpec("manylights", "400 small sphere lights", many_lights),
    SceneSpec("dof", "thin-lens depth of field", depth_of_field),
    SceneSpec("motion", "motion blur (shutter)", motion_blur, mitsuba=False),
    SceneSpec(
        "instances",
        "2000 instances of one car",
        instances,
        flatten_instances=True,
        needs=[os.path.join(ROOT, "scenes", "meshes", "car.obj")],
        note="Mitsuba: the same triangles merged per colour (its instances: one traced call body each, per render)",
    ),
    SceneSpec(
        "spot",
        "Spot, sRGB texture, sky + area light",
        spot,
        needs=[f"{MODELS}/spot/spot_triangulated.obj", f"{MODELS}/spot/spot_texture.png"],
        note="mipmap off (Mitsuba's bitmap: bilinear, no MIP mapping)",
    ),
    SceneSpec(
        "metals",
        "rough metal spheres (brdf pbr) under a sky",
        metals,
        needs=[f"{ENVMAPS}/royal_esplanade_1k.hdr"],
        ref_scale=8,  # per-sphere means to about 0.1-0.4 % (metals_analysis.py)
        note="Mitsuba principled metallic 1: separable Smith G1 G1 against glTF's height-correlated G2",
    ),
    SceneSpec(
        "sponza_tex",
        "textured Sponza (map_Kd) under a sky",
        sponza_tex,
        needs=[f"{MODELS}/sponza/sponza.obj", f"{ENVMAPS}/royal_esplanade_1k.hdr"],
        ref_scale=8,  # floor 1.2 % at 1024 spp
        note="mipmap off; bump maps and the one Ks left out on both sides",
    ),
]
