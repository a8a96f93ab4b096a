#!/usr/bin/env python3
"""penumbra's path tracer against Mitsuba 3 on Mitsuba's built-in Cornell box.

`mitsuba.cornell_box()` (a scene dict) is converted programmatically to penumbra's `.test`
format: every shape's triangles in world space (its `to_world` applied here), its diffuse
reflectance, the rectangle area light as emissive triangles that keep the light's white BSDF,
the perspective sensor as a `camera`, and the path integrator's settings. Then:

* accuracy (default mode): both render the scene with unbounded depth at many samples; the
  images are compared on 8x8-pixel block averages (so the two pixel filters do not count):
  mean relative difference |p - m| / m over the blocks (m = Mitsuba, blocks with m < 1e-3
  left out) per channel, and the whole image's mean per channel. Each side renders in two
  halves with different seeds, which gives the noise floor: the same statistic that pure
  Monte Carlo noise of both renders would show.
* `--speed`: Mitsuba (scalar_rgb, and llvm_ad_rgb where Dr.Jit finds libLLVM) and penumbra
  (CLI, `--threads`) at 256x256, 64 spp, Mitsuba max_depth 8 (penumbra maxdepth 7), in
  Msamples/s = 256*256*64 / render seconds (Mitsuba timed on a second run, after the JIT
  compile of a warm-up run; penumbra's load time reported apart), and the RMSE of each
  64-spp image against a converged Mitsuba render of the same depth. Each renderer runs with
  the scene's sampler and with its low-discrepancy one (Mitsuba `ldsampler`, penumbra
  `sampler sobol`), since the error at equal samples depends on it.

Depth: Mitsuba's `max_depth` D counts path vertices after the camera, so D = 1 renders only
emitters seen directly, D = 2 direct illumination, and a path with D - 1 reflections is the
longest (Mitsuba docs, integrator `path`). penumbra's `maxdepth` N counts reflections
(crates/penumbra/src/integrator/path.rs: emitters seen directly count 0, light found at the
k-th hit counts k). So penumbra maxdepth = D - 1, and -1 (unbounded) maps to -1.

The light: Mitsuba's light is a one-sided rectangle emitter that also reflects with its white
diffuse BSDF on the emitting side, and (its diffuse BSDF being one-sided) is black on the
back. penumbra's `quadLight` is black (no material) and so would not reflect; an emissive
triangle (`emission`) emits on its counter-clockwise front side (light/emitter.rs,
`Emitter::triangle`) and reflects with its `diffuse` material on both sides. So the light is
written as two emissive triangles with the white diffuse, wound so that their front faces
the rectangle's normal (down), plus an absorbing (black) backing sheet 1e-3 behind it that
makes its back side black as in Mitsuba (`--no-backplate` leaves it out).

Orientation: Mitsuba's sensor `to_world` columns are (left, up, forward) (its look_at), and
penumbra's camera puts image right along up x (from - at) = -left; the script checks that the
red wall (x = -1) is on the left half of both images.

    bash bench/install_peers.sh              # bench/.venv with mitsuba; libllvm19 (apt)
    cargo build --release -p penumbra-cli    # the CLI: timing, and images where it has .exr
    bench/.venv/bin/pip install .            # only for a CLI without .exr output
    bench/.venv/bin/python bench/mitsuba_cornell.py --spp 1024 --mitsuba-spp 4096 \
        --variant llvm_ad_rgb --mitsuba-filter box --out /tmp/mc/acc
    bench/.venv/bin/python bench/mitsuba_cornell.py --depth-check --depths 2,3,8 \
        --spp 128 --mitsuba-spp 256 --variant llvm_ad_rgb
    bench/.venv/bin/python bench/mitsuba_cornell.py --speed --variant llvm_ad_rgb \
        --mitsuba-filter box --reference-spp 2048

penumbra's float images come from the CLI's `-o x.exr` where the CLI has it (checked with
`render --help`), else from its Python package (`penumbra.render`, float32) installed into
the venv; timings always come from the CLI's closing line (`--threads 2`).
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
from mitsuba_scene import convert, mitsuba_module

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLI = os.path.join(ROOT, "target", "release", "penumbra")
WIDTH_BLOCK = 8
TINY = 1e-3
LLVM_CHUNK_SPP = 64


# ---------------------------------------------------------------- rendering


def mitsuba_cornell(variant, max_depth, rfilter, threads, sampler=None):
    """(the mitsuba module, its loaded Cornell box) with this depth, pixel filter and (None:
    the scene's `independent`) sampler."""
    mi = mitsuba_module(variant, threads)
    d = mi.cornell_box()
    d["integrator"]["max_depth"] = max_depth
    if rfilter:
        d["sensor"]["film"]["rfilter"] = {"type": rfilter}
    if sampler:
        d["sensor"]["sampler"] = {"type": sampler, "sample_count": d["sensor"]["sampler"]["sample_count"]}
    return mi, mi.load_dict(d)


def mitsuba_render(variant, spp, max_depth, seed, rfilter=None, warmup=False, threads=None, runs=1):
    """(image float64 (h, w, 3), render seconds) for Mitsuba's Cornell box; with `runs` > 1
    the render is repeated (same seed) and the fastest time kept."""
    mi, scene = mitsuba_cornell(variant, max_depth, rfilter, threads)
    # The llvm variants trace all samples of a call as one wavefront: bound its size.
    chunk = spp if variant.startswith("scalar") else min(spp, LLVM_CHUNK_SPP)
    counts = [chunk] * (spp // chunk) + ([spp % chunk] if spp % chunk else [])
    if warmup:  # JIT-compile (llvm) the same kernel once, untimed
        np.array(mi.render(scene, spp=counts[0], seed=seed + 100000))
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        total = 0
        for k, n in enumerate(counts):
            img = np.array(mi.render(scene, spp=n, seed=seed * 1000 + k), dtype=np.float64)
            total = total + img[..., :3] * n  # np.array forces the evaluation
        best = min(best, time.perf_counter() - t0)
    return total / spp, best


def penumbra_py_render(text, spp, seed, threads):
    import penumbra

    scene = penumbra.loads(text, name="cornell.test")
    t0 = time.perf_counter()
    img = penumbra.render(scene, spp=spp, seed=seed, threads=threads, progress=False)
    return np.asarray(img, dtype=np.float64), time.perf_counter() - t0


def cli_writes_exr():
    r = subprocess.run([CLI, "render", "--help"], capture_output=True, text=True)
    return r.returncode == 0 and ".exr" in r.stdout


def penumbra_cli_render(text, spp, seed, threads, out_dir):
    """(image, render seconds from the closing line) through the CLI's EXR output."""
    import mitsuba as mi

    path = os.path.join(out_dir, "cli_render.test")
    exr = os.path.join(out_dir, f"cli_render_seed{seed}.exr")
    with open(path, "w") as f:
        f.write(text)
    r = subprocess.run(
        [CLI, "render", path, "-o", exr, "--spp", str(spp), "--seed", str(seed), "--threads", str(threads)],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        raise RuntimeError(f"penumbra render failed:\n{r.stderr}")
    closing = [line for line in r.stderr.replace("\r", "\n").splitlines() if line.strip()][-1]
    img = np.array(mi.Bitmap(exr), dtype=np.float64)[..., :3]
    return img, parse_seconds(closing).get("render", float("nan"))


def penumbra_render(args, text, spp, seed):
    """penumbra's float image: the CLI (EXR) where it writes EXR, else the Python package."""
    backend = args.penumbra_backend
    if backend == "auto":
        backend = "cli" if cli_writes_exr() else "py"
    if backend == "cli":
        return penumbra_cli_render(text, spp, seed, args.threads, args.out)
    return penumbra_py_render(text, spp, seed, args.threads)


def penumbra_cli_time(test_path, spp, threads, out_png):
    """Runs the CLI; returns its closing line (with its times) and the wall seconds."""
    t0 = time.perf_counter()
    r = subprocess.run(
        [CLI, "render", test_path, "-o", out_png, "--spp", str(spp), "--threads", str(threads)],
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"penumbra render failed:\n{r.stderr}")
    lines = [line for line in (r.stderr + r.stdout).replace("\r", "\n").splitlines() if line.strip()]
    return lines[-1] if lines else "", wall


def parse_seconds(closing):
    """{'render': s, 'load': s} from the CLI's closing line
    `rendered WxH in R s (load L s): ...` (the render time excludes the load)."""
    m = re.search(r"in ([0-9.]+) s \(load ([0-9.]+) s\)", closing)
    return {"render": float(m.group(1)), "load": float(m.group(2))} if m else {}


# ---------------------------------------------------------------- comparison


def blocks(img, b=WIDTH_BLOCK):
    h, w, c = img.shape
    return img[: h // b * b, : w // b * b].reshape(h // b, b, w // b, b, c).mean(axis=(1, 3))


def compare(p_halves, m_halves):
    """Block statistics of penumbra (two halves) against Mitsuba (two halves)."""
    p = (p_halves[0] + p_halves[1]) / 2
    m = (m_halves[0] + m_halves[1]) / 2
    bp, bm = blocks(p), blocks(m)
    keep = bm > TINY
    rel = np.where(keep, np.abs(bp - bm) / np.where(keep, bm, 1), np.nan)
    # Pure noise: half the difference of the halves has the spread of each mean's error.
    noise = (blocks(p_halves[0]) - blocks(p_halves[1])) / 2 - (blocks(m_halves[0]) - blocks(m_halves[1])) / 2
    rel_noise = np.where(keep, np.abs(noise) / np.where(keep, bm, 1), np.nan)
    signed = np.where(keep, (bp - bm) / np.where(keep, bm, 1), np.nan)
    bright = (bm > 1).any(axis=2)
    near = bright.copy()
    near[1:] |= bright[:-1]
    near[:-1] |= bright[1:]
    near[:, 1:] |= near[:, :-1].copy()
    near[:, :-1] |= near[:, 1:].copy()
    away = ~near
    coarse = {}
    for b in (16, 32):
        cp, cm = blocks(p, b), blocks(m, b)
        cn = (blocks(p_halves[0], b) - blocks(p_halves[1], b)) / 2 - (
            blocks(m_halves[0], b) - blocks(m_halves[1], b)
        ) / 2
        ck = cm > TINY
        coarse[f"{b}x{b}"] = {
            "mean_rel_diff": float(np.mean(np.abs(cp - cm)[ck] / cm[ck])),
            "noise_floor": float(np.mean(np.abs(cn)[ck] / cm[ck])),
        }
    return {
        "blocks_used_per_channel": [int(k) for k in keep.sum(axis=(0, 1))],
        "mean_rel_diff": [float(x) for x in np.nanmean(rel, axis=(0, 1))],
        "mean_rel_diff_all": float(np.nanmean(rel)),
        "noise_floor_mean_rel": [float(x) for x in np.nanmean(rel_noise, axis=(0, 1))],
        "noise_floor_all": float(np.nanmean(rel_noise)),
        "noise_penumbra_alone": float(
            np.nanmean(
                np.where(keep, np.abs(blocks(p_halves[0]) - blocks(p_halves[1])) / 2 / np.where(keep, bm, 1), np.nan)
            )
        ),
        "noise_mitsuba_alone": float(
            np.nanmean(
                np.where(keep, np.abs(blocks(m_halves[0]) - blocks(m_halves[1])) / 2 / np.where(keep, bm, 1), np.nan)
            )
        ),
        "mean_signed_rel": [float(x) for x in np.nanmean(signed, axis=(0, 1))],
        "p95_rel_diff": float(np.nanpercentile(rel, 95)),
        "image_mean_penumbra": [float(x) for x in p.mean(axis=(0, 1))],
        "image_mean_mitsuba": [float(x) for x in m.mean(axis=(0, 1))],
        "image_mean_ratio": [float(x) for x in p.mean(axis=(0, 1)) / m.mean(axis=(0, 1))],
        # The light (radiance ~18) dominates the image mean: the same ratio over the blocks
        # away from it (blocks with a Mitsuba mean above 1, and their neighbours, left out).
        "mean_ratio_away_from_light": [float(x) for x in bp[away].sum(axis=0) / bm[away].sum(axis=0)],
        "mean_rel_diff_away_from_light": float(np.nanmean(rel[away])),
        "coarser_blocks": coarse,
    }


def orientation(img):
    """Red-minus-green of the left and right quarter of the image (red wall on the left > 0)."""
    w = img.shape[1]
    left, right = img[:, : w // 4], img[:, -w // 4 :]
    return float((left[..., 0] - left[..., 1]).mean()), float((right[..., 0] - right[..., 1]).mean())


def save_exr(img, path):
    import mitsuba as mi

    mi.Bitmap(np.ascontiguousarray(img, dtype=np.float32)).write(path)


def away_mask(m, b=WIDTH_BLOCK):
    """Pixels of the blocks away from the light (see `compare`), as an (h, w) mask."""
    bright = (blocks(m, b) > 1).any(axis=2)
    near = bright.copy()
    near[1:] |= bright[:-1]
    near[:-1] |= bright[1:]
    near[:, 1:] |= near[:, :-1].copy()
    near[:, :-1] |= near[:, 1:].copy()
    return np.kron(~near, np.ones((b, b), dtype=bool)).astype(bool)


def rmse(a, b):
    return float(np.sqrt(((a - b) ** 2).mean()))


def rmse_pair(img, ref):
    """RMSE over the whole image and over the pixels away from the light (whose edge pixels,
    at 18x the radiance of the rest, otherwise dominate)."""
    keep = away_mask(ref)
    return {"all": rmse(img, ref), "away_from_light": rmse(img[keep], ref[keep])}


# ---------------------------------------------------------------- modes


def write_scene(args, max_depth, spp, backplate=True):
    mi = mitsuba_module("scalar_rgb")
    text = convert(mi, mi.cornell_box(), max_depth, spp, backplate=backplate)
    return text


def accuracy(args):
    os.makedirs(args.out, exist_ok=True)
    text = write_scene(args, args.max_depth, args.spp, backplate=not args.no_backplate)
    path = os.path.join(args.out, "cornell.test")
    with open(path, "w") as f:
        f.write(text)
    print(f"converted scene: {path}", file=sys.stderr)
    res = {
        "max_depth_mitsuba": args.max_depth,
        "maxdepth_penumbra": -1 if args.max_depth < 0 else args.max_depth - 1,
        "spp_penumbra": args.spp,
        "spp_mitsuba": args.mitsuba_spp,
        "mitsuba_variant": args.variant,
        "mitsuba_filter": args.mitsuba_filter or "gaussian",
        "backplate": not args.no_backplate,
    }
    m_halves, p_halves = [], []
    if args.reuse_mitsuba:
        # The Mitsuba halves of an earlier run of this mode (same settings), from its halves.npz.
        m_halves = list(np.load(args.reuse_mitsuba)["mitsuba"])
        res["mitsuba_reused_from"] = args.reuse_mitsuba
    for k in range(0 if args.reuse_mitsuba else 2):
        img, t = mitsuba_render(
            args.variant, args.mitsuba_spp // 2, args.max_depth, seed=k, rfilter=args.mitsuba_filter, warmup=False
        )
        print(f"mitsuba half {k}: {t:.1f} s", file=sys.stderr)
        m_halves.append(img)
        res[f"mitsuba_half{k}_s"] = t
    res["penumbra_backend"] = (
        args.penumbra_backend if args.penumbra_backend != "auto" else ("cli" if cli_writes_exr() else "py")
    )
    for k in range(2):
        img, t = penumbra_render(args, text, args.spp // 2, seed=k)
        print(f"penumbra half {k}: {t:.1f} s", file=sys.stderr)
        p_halves.append(img)
        res[f"penumbra_half{k}_s"] = t
    m = (m_halves[0] + m_halves[1]) / 2
    p = (p_halves[0] + p_halves[1]) / 2
    np.savez_compressed(os.path.join(args.out, "halves.npz"), penumbra=np.stack(p_halves), mitsuba=np.stack(m_halves))
    save_exr(m, os.path.join(args.out, "mitsuba.exr"))
    save_exr(p, os.path.join(args.out, "penumbra.exr"))
    res.update(compare(p_halves, m_halves))
    res["orientation_mitsuba_left_right_red_minus_green"] = orientation(m)
    res["orientation_penumbra_left_right_red_minus_green"] = orientation(p)
    lm, rm = orientation(m)
    lp, rp = orientation(p)
    res["same_orientation"] = bool((lm > 0) == (lp > 0) and (rm > 0) == (rp > 0) and lm > 0)
    res["target_met(<0.5%)"] = res["mean_rel_diff_all"] < 0.005
    print(json.dumps(res, indent=1))


def depth_check(args):
    """Mitsuba max_depth D against penumbra maxdepth D - 2, D - 1 (the mapping) and D: the
    ratio of the image means away from the light shows which one matches."""
    mi = mitsuba_module("scalar_rgb")
    d = mi.cornell_box()
    res = {}
    for big_d in [int(x) for x in args.depths.split(",")]:
        m_halves = [
            mitsuba_render(args.variant, args.mitsuba_spp // 2, big_d, seed=k, rfilter="box")[0] for k in range(2)
        ]
        for pen in (big_d - 2, big_d - 1, big_d):
            if pen < 0:
                continue
            # convert() takes Mitsuba's convention: pass pen + 1 to get `maxdepth pen`.
            text = convert(mi, d, pen + 1, args.spp)
            assert f"maxdepth {pen}\n" in text
            p_halves = [penumbra_render(args, text, args.spp // 2, seed=k)[0] for k in range(2)]
            c = compare(p_halves, m_halves)
            res[f"mitsuba max_depth {big_d} vs penumbra maxdepth {pen}"] = {
                "mean_ratio_away_from_light": c["mean_ratio_away_from_light"],
                "mean_rel_diff_8x8": c["mean_rel_diff_all"],
                "noise_floor_8x8": c["noise_floor_all"],
            }
            print(f"D={big_d} pen={pen}: {c['mean_ratio_away_from_light']}", file=sys.stderr)
    print(json.dumps(res, indent=1))


def mitsuba_timer(variant, spp, max_depth, rfilter, threads, sampler=None):
    """A function that renders the loaded scene once and returns (image, seconds); the scene
    load and (llvm) the JIT compile of a warm-up render are done here, untimed."""
    mi, scene = mitsuba_cornell(variant, max_depth, rfilter, threads, sampler)
    np.array(mi.render(scene, spp=spp, seed=100000))

    def run():
        mitsuba_module(variant, threads)
        t0 = time.perf_counter()
        img = np.array(mi.render(scene, spp=spp, seed=0), dtype=np.float64)[..., :3]
        return img, time.perf_counter() - t0

    return run


def speed(args):
    os.makedirs(args.out, exist_ok=True)
    spp, depth = args.speed_spp, args.speed_depth
    res = {
        "width": 256,
        "height": 256,
        "spp": spp,
        "max_depth_mitsuba": depth,
        "maxdepth_penumbra": depth - 1,
        "threads": args.threads,
        "mitsuba_filter": args.mitsuba_filter or "gaussian",
        "rounds": args.repeat,
        "load_before": os.getloadavg(),
    }
    samples = 256 * 256 * spp
    ref = None
    ref_path = args.reference_npy or os.path.join(args.out, f"reference_depth{depth}.npy")
    if args.reference_npy and os.path.exists(ref_path):
        # Rendered before (e.g. while the machine was busy), by this same mode.
        ref = np.load(ref_path)
        res["reference"] = {"file": ref_path}
    elif args.reference_spp:
        ref, t = mitsuba_render(
            args.variant, args.reference_spp, depth, seed=99, rfilter=args.mitsuba_filter, threads=args.threads
        )
        np.save(ref_path, ref)
        res["reference"] = {
            "variant": args.variant,
            "spp": args.reference_spp,
            "seconds": t,
            "filter": args.mitsuba_filter or "gaussian",
            "file": ref_path,
        }
    if args.reference_only:
        print(json.dumps(res, indent=1))
        return
    timers = {}
    for variant in args.speed_variants.split(","):
        try:
            timers[f"mitsuba_{variant}"] = mitsuba_timer(variant, spp, depth, args.mitsuba_filter, args.threads)
        except Exception as e:  # llvm_ad_rgb without libLLVM
            res[f"mitsuba_{variant}"] = f"unavailable: {e}"
            continue
        # Each renderer's low-discrepancy sampler too: "no more error at equal samples"
        # depends on the sampler, so both sides get their best (Mitsuba's `ldsampler`).
        for sampler in filter(None, args.mitsuba_samplers.split(",")):
            timers[f"mitsuba_{variant}_{sampler}"] = mitsuba_timer(
                variant, spp, depth, args.mitsuba_filter, args.threads, sampler
            )
    mi = mitsuba_module("scalar_rgb")
    scenes = {
        "penumbra": convert(mi, mi.cornell_box(), depth, spp),
        # The course's roulette (from the first bounce): shorter paths, more noise.
        "penumbra_rr_from_first_bounce": convert(mi, mi.cornell_box(), depth, spp, rr_depth=1),
        "penumbra_sobol": convert(mi, mi.cornell_box(), depth, spp, sampler="sobol"),
        "penumbra_sobol_rr_from_first_bounce": convert(mi, mi.cornell_box(), depth, spp, rr_depth=1, sampler="sobol"),
    }
    closing = {}
    for name, text in scenes.items():
        path = os.path.join(args.out, f"{name}_depth{depth}.test")
        with open(path, "w") as f:
            f.write(text)

        def run(path=path, name=name):
            line, wall = penumbra_cli_time(path, spp, args.threads, os.path.join(args.out, f"{name}.png"))
            closing.setdefault(name, []).append(line)
            return None, parse_seconds(line).get("render", wall)

        timers[name] = run
    # Round robin, so that every renderer sees the same mix of machine load.
    times = {k: [] for k in timers}
    images = {}
    for _ in range(args.repeat):
        for name, run in timers.items():
            img, t = run()
            times[name].append(t)
            if img is not None:
                images[name] = img
            print(f"{name}: {t:.3f} s", file=sys.stderr)
    for name, ts in times.items():
        r = {
            "render_s": ts,
            "Msamples_per_s_best": samples / min(ts) / 1e6,
            "Msamples_per_s_median": samples / float(np.median(ts)) / 1e6,
        }
        if name in closing:
            r["closing_lines"] = closing[name]
        res[name] = r
    if ref is not None:
        for name, img in images.items():
            res[name]["rmse_vs_reference"] = rmse_pair(img, ref)
        for name, text in scenes.items():
            try:
                img, _ = penumbra_render(args, text, spp, seed=0)
                res[name]["rmse_vs_reference"] = rmse_pair(img, ref)
            except ImportError:
                res[name]["rmse_vs_reference"] = "penumbra Python package not installed"
    res["load_after"] = os.getloadavg()
    print(json.dumps(res, indent=1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speed", action="store_true", help="time both at 64 spp, max_depth 8")
    ap.add_argument(
        "--depth-check",
        action="store_true",
        help="check the depth mapping: Mitsuba max_depth D vs penumbra D-2, D-1, D",
    )
    ap.add_argument("--depths", default="2,3,8", help="Mitsuba max_depth values for --depth-check")
    ap.add_argument("--convert-only", metavar="FILE", help="write the converted .test and stop")
    ap.add_argument("--spp", type=int, default=2048, help="penumbra spp (accuracy)")
    ap.add_argument("--mitsuba-spp", type=int, default=2048, help="Mitsuba spp (accuracy)")
    ap.add_argument(
        "--max-depth", type=int, default=-1, help="Mitsuba's max_depth for the accuracy run (-1: unbounded)"
    )
    ap.add_argument("--variant", default="scalar_rgb", help="Mitsuba variant for the images")
    ap.add_argument(
        "--mitsuba-filter", default=None, help="override Mitsuba's pixel filter (box); default: the scene's gaussian"
    )
    ap.add_argument("--no-backplate", action="store_true", help="leave out the black sheet behind the light")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--speed-spp", type=int, default=64)
    ap.add_argument("--speed-depth", type=int, default=8, help="Mitsuba max_depth for --speed")
    ap.add_argument("--speed-variants", default="scalar_rgb,llvm_ad_rgb")
    ap.add_argument(
        "--mitsuba-samplers",
        default="ldsampler",
        help="--speed: Mitsuba samplers timed besides the scene's independent one, "
        "per variant (comma-separated; empty: none)",
    )
    ap.add_argument(
        "--reference-spp", type=int, default=1024, help="spp of the converged Mitsuba reference for RMSE (0: none)"
    )
    ap.add_argument(
        "--reference-npy",
        metavar="FILE",
        help="--speed: load the reference from FILE if it exists, else render it there",
    )
    ap.add_argument("--reference-only", action="store_true", help="--speed: only render (and save) the reference")
    ap.add_argument(
        "--penumbra-backend",
        choices=("auto", "cli", "py"),
        default="auto",
        help="penumbra's float images: the CLI's .exr output (auto: where the CLI has it) or the Python package",
    )
    ap.add_argument(
        "--reuse-mitsuba", metavar="NPZ", help="accuracy: take the Mitsuba halves from an earlier run's halves.npz"
    )
    ap.add_argument("--repeat", type=int, default=5, help="--speed: rounds of timed runs, each renderer once a round")
    ap.add_argument("--out", default=os.path.join(tempfile.gettempdir(), "mitsuba_cornell"))
    args = ap.parse_args()
    if args.convert_only:
        depth = 8 if args.speed else args.max_depth
        with open(args.convert_only, "w") as f:
            f.write(
                write_scene(args, depth, args.speed_spp if args.speed else args.spp, backplate=not args.no_backplate)
            )
        return
    if args.depth_check:
        depth_check(args)
    elif args.speed:
        speed(args)
    else:
        accuracy(args)


if __name__ == "__main__":
    main()
