#!/usr/bin/env python3
"""penumbra's pbrt-v4 reader against Mitsuba 3 on one scene: two area lights, a glass sphere, a
diffuse ball and a checkered floor (bench/pbrt/glass_floor.pbrt), converged images of each
renderer and their agreement within the noise floor (docs/benchmarks.md's statistic).

    bash bench/install_peers.sh                      # bench/.venv: mitsuba, drjit, numpy
    cargo build --release -p penumbra-cli            # or --penumbra PATH
    bench/.venv/bin/python bench/pbrt_mitsuba.py [--ref-spp 1024] [--threads 2]

* The floor's texture is the same definition in both: a procedural checkerboard evaluated at
  each ray's hit point, unfiltered. penumbra renders the pbrt file itself, through a two-line
  `.test` wrapper (`pbrt glass_floor.pbrt` then `mipmap off`), since by default it box-filters
  the checks over each ray cone's footprint, which Mitsuba's `checkerboard` does not (the check
  edges then differed by more than the noise: 1.6x the floor). `--spp`, `--seed`.
* Mitsuba (llvm_ad_rgb) renders a scene dict written here by hand from the same numbers, not
  generated from the pbrt file, so that a handedness mistake of the reader cannot be shared:
  rectangles for the lights (one-sided `area` emitters, on pbrt's default diffuse 0.5 surface, which
  reflects as pbrt's light shapes do) and the floor (Mitsuba's `checkerboard` of uv times 3.5,
  `color0` where the halves of u and v agree: the 7 x 7 checks pbrt's `checkerboard` of
  `uscale` = `vscale` = 7 defines, check (floor(7u) + floor(7v)) even being `tex1`; an odd
  count, the same under any flip of u or v), `sphere`s, `dielectric` of index 1.5, `path` with
  `max_depth` = pbrt's maxdepth + 1 (Mitsuba counts segments), box filter, fov on the smaller
  axis. pbrt's camera shows camera +x = up x view on the image's right; Mitsuba's `look_at`
  makes the same vector its camera +x and shows it on the left, so the sensor's to_world is
  `look_at @ scale(-1, 1, 1)`. `check_orientation` renders a marker at +x to confirm that
  before anything else, and stops the run if Mitsuba shows it on the wrong side.
* `--plain-floor`: both floors the checks' mean colour instead, which separates the texture
  from the rest.
* References in two seeded halves each (`suite.reference.cached`, under bench/.cache/pbrt) and
  `suite.reference.agreement` (8x8-block mean relative difference over the half-split noise
  floor: about 1 is agreement, above 1.5 flagged).
"""

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import mitsuba_cornell  # noqa: E402
from mitsuba_scene import mitsuba_module  # noqa: E402
from suite import reference, render, run  # noqa: E402
from suite.report import host, host_line  # noqa: E402
from suite.scenes import ROOT  # noqa: E402

SCENE = os.path.join(ROOT, "bench", "pbrt", "glass_floor.pbrt")
CACHE = os.path.join(ROOT, "bench", ".cache", "pbrt")
WIDTH, HEIGHT, FOV, MAXDEPTH = 160, 120, 40.0, 6
EYE, TARGET, UP = (0.0, 2.5, -7.0), (0.0, 0.8, 0.0), (0.0, 1.0, 0.0)
CHECKS, TEX1, TEX2 = 7, (0.75, 0.75, 0.75), (0.15, 0.2, 0.35)


def sensor(mi, width, height, spp):
    t = mi.ScalarTransform4f
    return {
        "type": "perspective",
        "fov": FOV,
        "fov_axis": "smaller",
        "to_world": t().look_at(origin=EYE, target=TARGET, up=UP) @ t().scale([-1.0, 1.0, 1.0]),
        "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"}},
        "sampler": {"type": "independent", "sample_count": spp},
    }


def checkerboard(mi):
    """pbrt's `checkerboard` (`uscale` = `vscale` = CHECKS, `tex1` TEX1, `tex2` TEX2) as
    Mitsuba's: Mitsuba's is `color0` where frac(u') and frac(v') fall in the same half, so uv'
    = uv CHECKS / 2 gives CHECKS checks per unit, `color0` in check (0, 0)."""
    t = mi.ScalarTransform4f
    return {
        "type": "checkerboard",
        "color0": {"type": "rgb", "value": list(TEX1)},
        "color1": {"type": "rgb", "value": list(TEX2)},
        "to_uv": t().scale([CHECKS / 2, CHECKS / 2, 1.0]),
    }


MEAN = tuple((a + b) / 2 for a, b in zip(TEX1, TEX2, strict=True))
PLAIN = ('"texture reflectance" "checks"', '"rgb reflectance" [{} {} {}]'.format(*MEAN))


def scene_dict(mi, plain_floor=False):
    t = mi.ScalarTransform4f
    diffuse = lambda rgb: {"type": "diffuse", "reflectance": {"type": "rgb", "value": list(rgb)}}  # noqa: E731
    # The lights' surfaces have pbrt's default material (diffuse 0.5): they reflect too.
    light_surface = diffuse((0.5, 0.5, 0.5))
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": MAXDEPTH + 1},
        "sensor": sensor(mi, WIDTH, HEIGHT, 1),
        # 2 x 2, at y = 4 over x = -1.5, facing down (rectangle's +z turned to -y).
        "big_light": {
            "type": "rectangle",
            "to_world": t().translate([-1.5, 4.0, 0.0]) @ t().rotate([1, 0, 0], 90),
            "bsdf": light_surface,
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [6.0, 6.0, 6.0]}},
        },
        # 0.8 x 0.8 at (3, 1.5, 0) facing -x.
        "warm_light": {
            "type": "rectangle",
            "to_world": t().translate([3.0, 1.5, 0.0]) @ t().rotate([0, 1, 0], -90) @ t().scale(0.4),
            "bsdf": light_surface,
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [12.0, 8.0, 4.0]}},
        },
        "floor": {
            "type": "rectangle",
            "to_world": t().rotate([1, 0, 0], -90) @ t().scale(5.0),
            "bsdf": diffuse(MEAN) if plain_floor else {"type": "diffuse", "reflectance": checkerboard(mi)},
        },
        "glass": {
            "type": "sphere",
            "center": [1.0, 1.0, 0.0],
            "radius": 1.0,
            "bsdf": {"type": "dielectric", "int_ior": 1.5, "ext_ior": 1.0},
        },
        "ball": {"type": "sphere", "center": [-1.6, 0.6, 1.5], "radius": 0.6, "bsdf": diffuse((0.7, 0.15, 0.1))},
    }


def check_orientation(mi):
    """A bright sphere at camera +x (up x view, pbrt's right) must be on the right of Mitsuba's
    image under this sensor."""
    view = np.subtract(TARGET, EYE)
    view /= np.linalg.norm(view)
    right = np.cross(UP, view)
    marker = np.add(EYE, 6 * view + 1.5 * right / np.linalg.norm(right))
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 2},
        "sensor": sensor(mi, 32, 24, 4),
        "marker": {
            "type": "sphere",
            "center": marker.tolist(),
            "radius": 0.5,
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [1.0, 1.0, 1.0]}},
        },
    }
    img = np.array(mi.render(mi.load_dict(d)), dtype=np.float64)[..., :3]
    left, right_half = img[:, :16].sum(), img[:, 16:].sum()
    if not (right_half > 0 and left == 0):
        sys.exit(f"Mitsuba's sensor shows camera +x on the wrong side (left {left}, right {right_half})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ref-spp", type=int, default=1024, help="samples per reference (two halves)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--penumbra", default=mitsuba_cornell.CLI)
    ap.add_argument("--refresh", action="store_true", help="render the references again")
    ap.add_argument("--plain-floor", action="store_true", help="an untextured floor of the checks' mean colour")
    args = ap.parse_args()
    mitsuba_cornell.CLI = render.CLI = run.CLI = args.penumbra
    mi = mitsuba_module(render.VARIANT, args.threads)
    check_orientation(mi)
    os.makedirs(CACHE, exist_ok=True)
    # penumbra writes its images beside the scene: a copy in the cache keeps bench/ clean.
    name = "glass_floor_plain" if args.plain_floor else "glass_floor"
    work = os.path.join(CACHE, name + ".pbrt")
    with open(SCENE) as f:
        text = f.read()
    if args.plain_floor:
        text = text.replace(*PLAIN)
    with open(work, "w") as f:
        f.write(text)
    # Texture filtering off, as Mitsuba's checkerboard reads (module docs).
    wrapper_text = f"pbrt {name}.pbrt\nmipmap off\n"
    wrapper = os.path.join(CACHE, name + ".test")
    with open(wrapper, "w") as f:
        f.write(wrapper_text)
    half = args.ref_spp // 2
    key = reference.scene_key(text + wrapper_text, render.penumbra_version(), args.ref_spp, CACHE)
    p, _, _ = reference.cached(
        CACHE,
        name,
        "penumbra",
        key,
        lambda seed: render.penumbra_render(wrapper, half, seed, args.threads)[0],
        args.refresh,
    )
    scene = render.MitsubaScene(scene_dict(mi, args.plain_floor), args.threads)
    with open(__file__, "rb") as f:
        mkey = reference.scene_key(f.read().decode() + name, mi.__version__, args.ref_spp, CACHE)
    m, _, _ = reference.cached(
        CACHE, name, "mitsuba", mkey, lambda seed: scene.render_many(half, seed, args.threads), args.refresh
    )
    result = reference.agreement(p, m)
    result.update(
        {
            "scene": os.path.relpath(SCENE, ROOT),
            "plain_floor": args.plain_floor,
            "ref_spp": args.ref_spp,
            "host": host_line(host()),
        }
    )
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
