#!/usr/bin/env python3
"""Light selection by power against the light BVH on a scene of many lights: the relative
mean squared error of each against a high-spp reference, at several sample counts, with the
render times, so the two can be compared at equal time (relMSE x seconds: lower is better;
for an unbiased estimator relMSE falls as 1/spp and the product stays about constant).

    cargo build --release -p penumbra-cli
    bench/.venv/bin/python bench/light_selection.py [--scene scenes/many_lights.test]
        [--ref-spp 1024] [--spp 4 16 64] [--threads 2] [--runs 3]

Images are linear EXR (the CLI's `-o x.exr`), read with Mitsuba's Bitmap (bench/.venv). The
reference is rendered with `--light-selection bvh` under another seed than the test images;
its own noise adds about relMSE(test) x spp / ref_spp to every figure.
"""

import argparse
import os
import re
import subprocess
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLI = os.path.join(ROOT, "target", "release", "penumbra")


def read_exr(path):
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    return np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]


def render(scene, out, selection, spp, seed, threads):
    """Renders; returns (image, seconds of rendering, seconds of loading) as the CLI reports."""
    t0 = time.perf_counter()
    r = subprocess.run(
        [
            CLI,
            "render",
            os.path.basename(scene),
            "-o",
            out,
            "--spp",
            str(spp),
            "--seed",
            str(seed),
            "--threads",
            str(threads),
            "--light-selection",
            selection,
        ],
        cwd=os.path.dirname(scene),
        capture_output=True,
        text=True,
        check=True,
    )
    wall = time.perf_counter() - t0
    m = re.search(r"in ([0-9.]+) s \(load ([0-9.]+) s\)", r.stdout + r.stderr)
    render_s, load_s = (float(m.group(1)), float(m.group(2))) if m else (wall, 0.0)
    return read_exr(out), render_s, load_s


def rel_mse(img, ref):
    return float(np.mean((img - ref) ** 2 / (ref**2 + 1e-2)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "many_lights.test"))
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--spp", type=int, nargs="+", default=[4, 16, 64])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", type=int, default=5, help="timing runs per image (minimum kept)")
    ap.add_argument("--ref-file", help="the reference EXR: read if it exists, else written")
    args = ap.parse_args()
    scene = os.path.abspath(args.scene)
    with tempfile.TemporaryDirectory() as tmp:
        if args.ref_file and os.path.exists(args.ref_file):
            ref = read_exr(args.ref_file)
            print(f"reference: {args.ref_file}, mean {ref.mean():.4f}")
        else:
            path = os.path.abspath(args.ref_file or os.path.join(tmp, "ref.exr"))
            ref, ref_s, _ = render(scene, path, "bvh", args.ref_spp, 1000, args.threads)
            print(f"reference: bvh, {args.ref_spp} spp, {ref_s:.1f} s, mean {ref.mean():.4f}")
        print("| selection | spp | render s (min of runs) | load s | relMSE | relMSE x s |")
        print("|---|---:|---:|---:|---:|---:|")
        # The two selections alternate run by run, so that a change in the host's load
        # falls on both.
        rows = {}
        for spp in args.spp:
            times = {"power": [], "bvh": []}
            loads = {"power": [], "bvh": []}
            for _run in range(args.runs):
                for selection in ["power", "bvh"]:
                    img, s, load = render(
                        scene, os.path.join(tmp, f"{selection}{spp}.exr"), selection, spp, 1, args.threads
                    )
                    times[selection].append(s)
                    loads[selection].append(load)
                    rows[selection, spp] = (img, times[selection], loads[selection])
        for selection in ["power", "bvh"]:
            for spp in args.spp:
                img, times, loads = rows[selection, spp]
                e = rel_mse(img, ref)
                t = min(times)
                print(f"| {selection} | {spp} | {t:.3f} | {min(loads):.3f} | {e:.5f} | {e * t:.5f} |", flush=True)


if __name__ == "__main__":
    main()
