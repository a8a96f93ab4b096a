#!/usr/bin/env python3
"""penumbra's glTF reader against Mitsuba 3 on the same glTF models: converged images of each
renderer and their agreement within the noise floor (docs/benchmarks.md, "glTF against Mitsuba").

    bash bench/install_peers.sh                      # bench/.venv: mitsuba, drjit, numpy; libllvm19
    cargo build --release -p penumbra-cli            # or --penumbra PATH / $PENUMBRA_CLI
    bench/.venv/bin/python bench/gltf_mitsuba.py                       # all models, 2 threads
    bench/.venv/bin/python bench/gltf_mitsuba.py --models box --quick  # smoke test
    bench/.venv/bin/python bench/gltf_mitsuba.py --check-only          # the uv orientation check

Per model (../shared/models/gltf/..., never copied; everything derived goes to bench/.cache/gltf):

* penumbra renders `bench/gltf_convert.lambertian_copy` of the file (every material exactly
  Lambertian with its base colour: KHR_materials_specular `specularFactor` 0, metallicFactor
  0, doubleSided true, emission and the other maps dropped) through a `.test` scene: the
  suite's header (`suite.scenes.header`: pathtracer, MIS NEE, BSDF sampling, roulette from
  bounce 5, maxdepth 7, box filter), `mipmap off` (bilinear lookups at full resolution: the
  setting is the scene's, so it holds for the textures of a `gltf` line), `envcolor 1 1 1`
  (the white sky penumbra gives a glTF file without lights), the camera penumbra frames a
  glTF file without one with (`gltf_convert.framing_camera`: from +Z, 40 degrees, the bounding
  sphere filling 90 %; `box_oblique` the same from (1, 0.8, 1.2), to see three faces), then
  `gltf COPY`. The files' own cameras are not used (none of these models has one).
* Mitsuba (llvm_ad_rgb) renders `gltf_convert.mitsuba_shapes` of the original file (world-space
  PLYs, `twosided` `diffuse`, the base colour as rgb, bitmap or baked bitmap) with the
  sensor, integrator and `constant` emitter that the suite's converter (`suite.to_mitsuba`)
  makes of the same `.test` header: the same camera (`fov_axis y`), depths, box filter.
* Before any render: the triangle counts of both sides are compared (`penumbra info`), and
  `check_uv_orientation` renders a quadrant texture on a glTF quad through both paths (each
  quadrant must show its texel colour in both, and Mitsuba given 1 - v must not: the check
  can fail). It stops the run if the orientation is wrong.
* References: each renderer `--ref-spp` samples in two seeded halves (`suite.reference.cached`,
  cached under bench/.cache/gltf/references), and the suite's agreement statistic
  (`suite.reference.agreement`: 8x8-block mean relative difference against the half-split noise
  floor; about 1 = agreement, above 1.5 flagged); the same on the blocks that show the model
  (any pixel not the sky's exact 1), where the sky's noiseless blocks do not dilute both.
* `--negative-control`: the same with penumbra's copy left without KHR_materials_specular, so
  that penumbra renders glTF's metallic-roughness BSDF at metalness 0 (Lambert plus a 4 %
  Schlick lobe) against Mitsuba's Lambertian: the statistic must flag that (DISAGREE).
"""

import argparse
import hashlib
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import mitsuba_cornell  # noqa: E402
from gltf_convert import framing_camera, lambertian_copy, mitsuba_shapes, write_gltf  # noqa: E402
from suite import reference, render, run  # noqa: E402
from suite.report import host, host_line  # noqa: E402
from suite.scenes import ROOT, SHARED, header  # noqa: E402
from suite.testfile import parse  # noqa: E402
from suite.to_mitsuba import environment_of, integrator_of, primitive_counts, sensor_of  # noqa: E402

GLTF = os.path.join(SHARED, "models", "gltf")
CACHE = os.path.join(ROOT, "bench", ".cache", "gltf")
FRONT, OBLIQUE = (0.0, 0.0, 1.0), (1.0, 0.8, 1.2)
# name -> (file under ../shared/models/gltf, the framing camera's direction, what it shows)
MODELS = {
    "box": ("BoxTextured/glTF/BoxTextured.gltf", FRONT, "BoxTextured: one palette PNG on a cube"),
    "box_oblique": (
        "BoxTextured/glTF/BoxTextured.gltf",
        OBLIQUE,
        "BoxTextured seen from (1, 0.8, 1.2): three faces, their uv orientations",
    ),
    "texcoord": (
        "TextureCoordinateTest/glTF/TextureCoordinateTest.gltf",
        FRONT,
        "TextureCoordinateTest: uv orientation; texture x factor (baked for Mitsuba)",
    ),
    "helmet": (
        "DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
        FRONT,
        "DamagedHelmet: 2048^2 JPEG base colour inside the GLB",
    ),
}
COLOURS = {"red": (1, 0, 0), "green": (0, 1, 0), "blue": (0, 0, 1), "white": (1, 1, 1)}
CONVERTER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gltf_convert.py")


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def use_cli(path):
    """Points the suite's modules at this penumbra binary (they read `mitsuba_cornell.CLI`,
    ROOT/target/release/penumbra, at import)."""
    if not os.access(path, os.X_OK):
        sys.exit(f"penumbra CLI {path} not found: cargo build --release -p penumbra-cli, or pass --penumbra")
    mitsuba_cornell.CLI = render.CLI = run.CLI = path


def converter_hash():
    with open(CONVERTER, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()[:16]


def prepare(name, src, direction, width, height, work, specular_off=True):
    """(.test text, .test path, Mitsuba scene dict) of glTF file `src` seen from `direction`
    (see the module's doc)."""
    import mitsuba as mi

    os.makedirs(work, exist_ok=True)
    copy = lambertian_copy(src, work, specular_off)
    eye, at, up, fovy = framing_camera(src, direction=direction)
    lines = header(width, height, eye, at, up, fovy, ["mipmap off", "envcolor 1 1 1"])
    head = "\n".join(lines) + "\n"
    text = head + f"gltf {copy}\n"
    path = os.path.join(work, f"{name}_w{width}.test")
    with open(path, "w") as f:
        f.write(text)
    scene = parse(head, path)  # the header alone: the suite's reader has no `gltf` command
    d = {
        "type": "scene",
        "integrator": integrator_of(scene),
        "sensor": sensor_of(mi, scene, 1),
        "environment": environment_of(mi, scene),
    }
    d.update(mitsuba_shapes(mi, src, os.path.join(work, "mitsuba")))
    ours, theirs = primitive_counts(d), run.primitives(path)
    if ours != theirs:
        raise RuntimeError(f"{name}: Mitsuba's (triangles, spheres) {ours} are not penumbra's {theirs}")
    return text, path, d


def quadrant_png(path):
    import mitsuba as mi

    img = np.zeros((4, 4, 3), dtype=np.uint8)
    img[:2, :2], img[:2, 2:], img[2:, :2], img[2:, 2:] = (255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255)
    with render.bitmap_pool():
        mi.Bitmap(img, pixel_format=mi.Bitmap.PixelFormat.RGB).write(path)


def check_uv_orientation(cache, threads):
    """A glTF quad facing +Z, uv (0, 0) at its top-left corner (glTF: the image's top left),
    with a 4x4 texture of four colour quadrants (red top-left, green top-right, blue
    bottom-left, white bottom-right as stored): each renderer must show the image upright,
    and Mitsuba given 1 - v must not (so the check can fail). Returns the colours seen."""
    import mitsuba as mi

    work = os.path.join(cache, "checks")
    os.makedirs(work, exist_ok=True)
    quadrant_png(os.path.join(work, "quadrants.png"))
    quad = write_gltf(
        os.path.join(work, "quad.gltf"),
        [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)],
        [(0, 1, 2), (0, 2, 3)],
        normals=[(0, 0, 1)] * 4,
        uvs=[(0, 1), (1, 1), (1, 0), (0, 0)],
        image_uri="quadrants.png",
    )
    w = h = 48
    fovy = 2 * np.degrees(np.arctan(1.2 / 4))
    eye, at, up = (0, 0, 4), (0, 0, 0), (0, 1, 0)
    head = "\n".join(header(w, h, eye, at, up, fovy, ["mipmap off", "envcolor 1 1 1"])) + "\n"
    path = os.path.join(work, "quad.test")
    with open(path, "w") as f:
        f.write(head + f"gltf {lambertian_copy(quad, work)}\n")
    scene = parse(head, path)
    base = {"type": "scene", "integrator": integrator_of(scene), "sensor": sensor_of(mi, scene, 1)}
    base["environment"] = environment_of(mi, scene)
    images = {"penumbra": render.penumbra_render(path, 16, 1, threads)[0]}
    for who, flip in (("mitsuba", False), ("mitsuba 1 - v", True)):
        d = dict(base, **mitsuba_shapes(mi, quad, os.path.join(work, "mitsuba"), flip_v=flip))
        images[who] = render.MitsubaScene(d, threads).render(16, 1, threads)[0]
    want = {"top-left": "red", "top-right": "green", "bottom-left": "blue", "bottom-right": "white"}
    spots = {"top-left": (-0.5, 0.5), "top-right": (0.5, 0.5), "bottom-left": (-0.5, -0.5), "bottom-right": (0.5, -0.5)}
    seen = {}
    for who, im in images.items():
        for name, (x, y) in spots.items():
            px, py = int((x / 1.2 + 1) / 2 * w), int((1 - y / 1.2) / 2 * h)
            c = im[py, px]
            seen[f"{who} {name}"] = min(COLOURS, key=lambda k, c=c: np.abs(c / max(c.max(), 1e-6) - COLOURS[k]).sum())
    for who in ("penumbra", "mitsuba"):
        for name in spots:
            if seen[f"{who} {name}"] != want[name]:
                raise AssertionError(
                    f"uv orientation: {who} shows {seen[f'{who} {name}']} at the quad's {name}, "
                    f"not {want[name]}: {seen}"
                )
    if all(seen[f"mitsuba 1 - v {n}"] == want[n] for n in spots):
        raise AssertionError(f"uv orientation check cannot fail: Mitsuba with 1 - v shows the same picture: {seen}")
    return seen


def object_agreement(p_halves, m_halves, b=8):
    """The suite's statistic (mitsuba_cornell.compare) on the b x b blocks that show the model:
    those with a pixel whose Mitsuba value is not the sky's exact 1."""
    p, m = p_halves.mean(axis=0), m_halves.mean(axis=0)
    blocks = mitsuba_cornell.blocks
    bm = blocks(m, b)
    h, w = bm.shape[0] * b, bm.shape[1] * b
    off_sky = (np.abs(m[:h, :w] - 1.0) > 1e-6).any(axis=2)
    keep = off_sky.reshape(h // b, b, w // b, b).any(axis=(1, 3))[..., None] & (bm > mitsuba_cornell.TINY)
    keep = np.broadcast_to(keep, bm.shape)
    rel = np.abs(blocks(p, b) - bm)[keep] / bm[keep]
    noise = (blocks(p_halves[0], b) - blocks(p_halves[1], b)) / 2 - (
        blocks(m_halves[0], b) - blocks(m_halves[1], b)
    ) / 2
    floor = np.abs(noise)[keep] / bm[keep]
    signed = (blocks(p, b) - bm)[keep] / bm[keep]
    return {
        "blocks": int(keep[..., 0].sum()),
        "mean_rel_diff": float(rel.mean()),
        "noise_floor": float(floor.mean()),
        "ratio_to_floor": float(rel.mean() / floor.mean()),
        "mean_signed_rel": float(signed.mean()),
        "p95_rel_diff": float(np.percentile(rel, 95)),
    }


def run_model(name, args):
    import mitsuba as mi

    rel, direction, note = MODELS[name]
    src = os.path.join(GLTF, rel)
    if not os.path.exists(src):
        log(f"SKIPPED {name}: {src} missing")
        return {"model": name, "skipped": f"{src} missing"}
    t0 = time.perf_counter()
    if args.negative_control:
        name += "_control"
    work = os.path.join(args.cache, name)
    text, path, d = prepare(name, src, direction, args.width, args.width * 3 // 4, work, not args.negative_control)
    log(f"model {name}: {note}; {path}")
    key_text = text + f"converter {converter_hash()}\n"
    pv = render.penumbra_version()
    threads = args.threads
    timing = {}

    def timed(who, fn):
        def half(seed):
            t = time.perf_counter()
            out = fn(seed)
            timing.setdefault(who, []).append(time.perf_counter() - t)
            return out

        return half

    key = reference.scene_key(key_text, pv, args.ref_spp, args.cache)
    p_halves, p_file, p_hit = reference.cached(
        args.cache,
        f"gltf_{name}",
        "penumbra",
        key,
        timed("penumbra", lambda s: render.penumbra_render(path, args.ref_spp // 2, s, threads)[0]),
        args.refresh,
    )
    mits = render.MitsubaScene(d, threads)
    mkey = reference.scene_key(key_text, f"mitsuba {mi.__version__} {render.VARIANT}", args.ref_spp, args.cache)
    m_halves, m_file, m_hit = reference.cached(
        args.cache,
        f"gltf_{name}",
        "mitsuba",
        mkey,
        timed("mitsuba", lambda s: mits.render_many(args.ref_spp // 2, s, threads)),
        args.refresh,
    )
    agree = reference.agreement(p_halves, m_halves)
    obj = object_agreement(p_halves, m_halves)
    h, w = p_halves.shape[1:3]
    log(
        f"  {name}: all blocks {agree['mean_rel_diff_8x8']:.4f} / floor {agree['noise_floor_8x8']:.4f} = "
        f"{agree['ratio_to_floor']:.2f}; model blocks ({obj['blocks']}) {obj['mean_rel_diff']:.4f} / "
        f"{obj['noise_floor']:.4f} = {obj['ratio_to_floor']:.2f}; signed {obj['mean_signed_rel']:+.4f}"
        + ("" if agree["agree"] else "  <-- DISAGREE beyond the noise floor")
    )
    return {
        "model": name,
        "file": src,
        "note": note,
        "size": [w, h],
        "ref_spp": args.ref_spp,
        "triangles": primitive_counts(d)[0],
        "test_file": path,
        "references": {"penumbra": p_file, "mitsuba": m_file, "cached": [p_hit, m_hit]},
        "half_seconds": timing,
        "agreement": agree,
        "model_blocks": obj,
        "seconds": time.perf_counter() - t0,
    }


def markdown(h, rows, args):
    out = [
        host_line(h) + f"; load average {os.getloadavg()[0]:.2f} at the end",
        "",
        f"{args.width}x{args.width * 3 // 4} pixels, references {args.ref_spp} spp per renderer (two halves), "
        f"{args.threads} threads, Mitsuba {render.VARIANT}",
        "",
        "| model | triangles | 8x8 rel diff | floor | ratio | model blocks: rel diff | floor | ratio | signed |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        if "skipped" in r:
            out.append(f"| {r['model']} | skipped: {r['skipped']} | | | | | | | |")
            continue
        a, o = r["agreement"], r["model_blocks"]
        flag = "" if a["agree"] else " DISAGREE"
        out.append(
            f"| {r['model']} | {r['triangles']} | {a['mean_rel_diff_8x8']:.4f} | {a['noise_floor_8x8']:.4f} "
            f"| {a['ratio_to_floor']:.2f}{flag} | {o['mean_rel_diff']:.4f} | {o['noise_floor']:.4f} "
            f"| {o['ratio_to_floor']:.2f} | {o['mean_signed_rel']:+.4f} |"
        )
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", default=",".join(MODELS), help=f"comma-separated, from: {','.join(MODELS)}")
    ap.add_argument("--width", type=int, default=320, help="image width; height 3/4 of it (default 320)")
    ap.add_argument("--ref-spp", type=int, default=2048, help="reference spp per renderer (default 2048)")
    ap.add_argument("--threads", type=int, default=2, help="threads of both renderers (default 2)")
    ap.add_argument("--quick", action="store_true", help="smoke test: width 48, 32-spp references")
    ap.add_argument("--check-only", action="store_true", help="only the uv orientation check")
    ap.add_argument("--refresh", action="store_true", help="render the references again")
    ap.add_argument(
        "--negative-control",
        action="store_true",
        help="penumbra without KHR_materials_specular (glTF's 4 %% dielectric lobe): must DISAGREE",
    )
    ap.add_argument("--cache", default=CACHE, help="derived files and references (default bench/.cache/gltf)")
    default_cli = os.environ.get("PENUMBRA_CLI", mitsuba_cornell.CLI)
    ap.add_argument("--penumbra", default=default_cli, help=f"penumbra CLI (default $PENUMBRA_CLI or {default_cli})")
    ap.add_argument("--json", help="write every number here")
    ap.add_argument("--out", help="also write the markdown table here")
    args = ap.parse_args(argv)
    if args.quick:
        args.width, args.ref_spp = 48, 32
    args.cache = os.path.abspath(args.cache)
    wanted = args.models.split(",")
    unknown = [m for m in wanted if m not in MODELS]
    if unknown:
        sys.exit(f"unknown model(s): {', '.join(unknown)}")
    use_cli(os.path.abspath(args.penumbra))
    render.mitsuba_module(render.VARIANT, args.threads)
    h = host()
    log(host_line(h))
    log(f"penumbra: {args.penumbra} ({render.penumbra_version()})")
    check = check_uv_orientation(args.cache, args.threads)
    log(f"uv orientation check passed: {check}")
    if args.check_only:
        return
    rows = [run_model(m, args) for m in MODELS if m in wanted]
    md = markdown(h, rows, args)
    print(md)
    if args.out:
        with open(args.out, "w") as f:
            f.write(md)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"host": h, "args": vars(args), "uv_check": check, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
