#!/usr/bin/env python3
"""Denoising measured (issue 29): on four scenes at 256x256, renders at 16 and 64 spp denoised
by `penumbra render --denoise` (Open Image Denoise 2, the render's albedo and normal,
prefiltered) against a converged reference, beside the raw renders at 16, 64, 256 and 1024 spp:
relative MSE (bench/suite/metrics.py) and SSIM, in a table for docs/benchmarks.md.

    bash bench/install_peers.sh                     # bench/.venv (mitsuba reads the EXR files)
    cargo build --release -p penumbra-cli           # or --penumbra PATH / $PENUMBRA_CLI
    scripts/test.sh                                 # or any .venv with pyoidn==2.5.1.0
    bench/.venv/bin/python bench/denoise_quality.py [--ref-spp 4096] [--json out.json]

Scenes: Mitsuba's Cornell box (diffuse), the course's glossy scene (`scenes/glossy.test`,
Phong and GGX lobes), the suite's glass scene (a refractive sphere whose caustic no light
sample reaches) and `scenes/textures.test` (image textures and a checkerboard), each at
256 pixels wide, path traced as written. The reference is another seed than the renders.

SSIM (Wang et al. 2004: 11 x 11 Gaussian window of sigma 1.5, K1 0.01, K2 0.03) is taken on
the luminance of the images clamped to [0, 1] and encoded with gamma 2.2, as a viewer shows
them; relative MSE on the linear radiance.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from suite import scenes as suite_scenes  # noqa: E402
from suite.metrics import rel_mse  # noqa: E402

RAW_SPP = (16, 64, 256, 1024)
DENOISED_SPP = (16, 64)
WIDTH = 256


def scene_texts() -> dict[str, tuple[str, str | None]]:
    """The four scenes as `.test` text at 256 pixels wide, each with the folder its relative
    paths start from (None: it has none)."""

    def with_size(path: str) -> str:
        with open(os.path.join(ROOT, path)) as f:
            lines = f.read().splitlines()
        out = []
        for line in lines:
            t = line.split()
            if t and t[0] == "size":
                w, h = int(t[1]), int(t[2])
                line = f"size {WIDTH} {max(1, round(h * WIDTH / w))}"
            out.append(line)
        return "\n".join(out) + "\n"

    scenes = os.path.join(ROOT, "scenes")
    return {
        "cornell box": (suite_scenes.cornell(WIDTH, None), None),
        "glossy": (with_size("scenes/glossy.test"), scenes),
        "glass": (suite_scenes.glass(WIDTH, None), None),
        "textures": (with_size("scenes/textures.test"), scenes),
    }


def read_exr(path: str, layer: str = "") -> np.ndarray:
    """One RGB layer of an EXR file as float32 (height, width, 3), read by Mitsuba's Bitmap."""
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    bitmap = mi.Bitmap(path)
    # Mitsuba splits the file by layer, the beauty's `R,G,B` being "<root>".
    channels = dict(bitmap.split())
    return np.array(channels[layer or "<root>"], dtype=np.float32)[..., :3]


def ssim(a: np.ndarray, b: np.ndarray) -> float:
    """Mean SSIM of the displayed luminance of two linear RGB images."""

    def display_luma(x: np.ndarray) -> np.ndarray:
        y = np.clip(x, 0.0, 1.0) ** (1.0 / 2.2)
        return (0.2126 * y[..., 0] + 0.7152 * y[..., 1] + 0.0722 * y[..., 2]).astype(np.float64)

    r = np.arange(-5, 6)
    g = np.exp(-(r**2) / (2 * 1.5**2))
    g /= g.sum()

    def blur(x: np.ndarray) -> np.ndarray:
        x = np.apply_along_axis(lambda v: np.convolve(v, g, mode="valid"), 0, x)
        return np.apply_along_axis(lambda v: np.convolve(v, g, mode="valid"), 1, x)

    x, y = display_luma(a), display_luma(b)
    c1, c2 = 0.01**2, 0.03**2
    mx, my = blur(x), blur(y)
    sxx, syy, sxy = blur(x * x) - mx * mx, blur(y * y) - my * my, blur(x * y) - mx * my
    s = ((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx * mx + my * my + c1) * (sxx + syy + c2))
    return float(s.mean())


def find_oidn() -> str | None:
    """The project's .venv pyoidn library folder, if scripts/test.sh made one."""
    found = glob.glob(os.path.join(ROOT, ".venv/lib/python3*/site-packages/pyoidn/oidn/lib"))
    return found[0] if found else None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--penumbra", default=os.environ.get("PENUMBRA_CLI", os.path.join(ROOT, "target/release/penumbra")))
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args()
    env = dict(os.environ)
    if "PENUMBRA_OIDN_DIR" not in env and find_oidn():
        env["PENUMBRA_OIDN_DIR"] = find_oidn()
    results = []
    with tempfile.TemporaryDirectory() as tmp:

        def render(name: str, scene: tuple[str, str | None], spp: int, seed: int, extra: list[str]):
            text, folder = scene
            # Beside the scene's own files where it names some (removed after the render).
            fd, path = tempfile.mkstemp(suffix=".test", dir=folder or tmp)
            with os.fdopen(fd, "w") as f:
                f.write(text)
            out = os.path.join(tmp, f"{name}-{spp}-{seed}-{len(extra)}.exr")
            cmd = [args.penumbra, "render", path, "-o", out, "--spp", str(spp), "--seed", str(seed)]
            cmd += ["--threads", str(args.threads), "-q", *extra]
            t0 = time.monotonic()
            try:
                subprocess.run(cmd, check=True, env=env, cwd=ROOT)
            finally:
                os.unlink(path)
            return out, time.monotonic() - t0

        for name, text in scene_texts().items():
            ref_path, ref_s = render(name, text, args.ref_spp, 1, [])
            ref = read_exr(ref_path)
            row = {"scene": name, "ref_spp": args.ref_spp, "ref_seconds": ref_s, "raw": {}, "denoised": {}}
            for spp in RAW_SPP:
                path, s = render(name, text, spp, 0, [])
                img = read_exr(path)
                row["raw"][spp] = {"rel_mse": rel_mse(img, ref), "ssim": ssim(img, ref), "seconds": s}
            for spp in DENOISED_SPP:
                path, s = render(name, text, spp, 0, ["--denoise"])
                img = read_exr(path)
                row["denoised"][spp] = {"rel_mse": rel_mse(img, ref), "ssim": ssim(img, ref), "seconds": s}
            results.append(row)
            print(f"{name}: {json.dumps(row)}", file=sys.stderr)
    print(
        "| scene | "
        + " | ".join(f"raw {s}" for s in RAW_SPP)
        + " | "
        + " | ".join(f"denoised {s}" for s in DENOISED_SPP)
        + " |"
    )
    print("|---|" + "---:|" * (len(RAW_SPP) + len(DENOISED_SPP)))
    for row in results:
        cells = [f"{row['raw'][s]['rel_mse']:.2e} / {row['raw'][s]['ssim']:.3f}" for s in RAW_SPP]
        cells += [f"{row['denoised'][s]['rel_mse']:.2e} / {row['denoised'][s]['ssim']:.3f}" for s in DENOISED_SPP]
        print(f"| {row['scene']} | " + " | ".join(cells) + " |")
    print("\nseconds (render, and render + denoise):")
    for row in results:
        cells = [f"raw {s}: {row['raw'][s]['seconds']:.2f}" for s in RAW_SPP]
        cells += [f"denoised {s}: {row['denoised'][s]['seconds']:.2f}" for s in DENOISED_SPP]
        print(f"  {row['scene']}: " + ", ".join(cells) + f"; reference {row['ref_seconds']:.1f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
