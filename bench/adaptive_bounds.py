#!/usr/bin/env python3
"""What any per-pixel allocation of samples could gain over uniform sampling on
bench/adaptive.py's scenes: the bounds behind docs/benchmarks.md, "Adaptive sampling".

    python bench/adaptive_bounds.py [--width 64] [--seeds 16] [--spp 64] [--target 0.05]
        [--min-spp 32] [--max-spp 512] [--scenes NAMES]     # numpy, penumbra (and mitsuba)

Per scene (with `sampler sobol`, as adaptive sampling renders): `--seeds` renders of `--spp`
samples with different seeds give each pixel's variance of the mean, hence its per-sample
relative variance s^2 (the relative MSE's form, `bench/suite/metrics.py`, against the seeds'
mean); one-pixel tiles (`penumbra.render_tile_sums`) give each pixel's rays per sample c, the
cost. With n_p samples in pixel p, the relative MSE is mean(s^2 / n_p), the time sum(c n_p).
Uniform at the same time spends it evenly. The allocation that minimises the MSE at a given
time is n_p proportional to s_p / sqrt(c_p) (Lagrange), which gains

    mean(s^2) mean(c) / mean(s sqrt(c))^2    (equal time; mean(s^2) / mean(s)^2 at equal samples)

over uniform: no sampler-independent adaptive scheme does better (s^2 from 16 seeds is noisy,
which inflates the bound a little). A noise target E that stops each pixel at relative error
E equalises the errors instead, n_p = s_p^2 / E^2 (clamped to [min-spp, max-spp], in steps of
32), and with exact estimates gains what `equalise` prints: with no clamping exactly 1 at
equal samples (mean(s^2 / n) = E^2 = mean(s^2) / mean(n)), so its gains come from the pixels
below the target at min-spp and from cheap and expensive pixels.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from adaptive import scene_texts  # noqa: E402
from suite.metrics import EPS  # noqa: E402


def bounds(text: str, seeds: int, spp: int, target: float, min_spp: int, max_spp: int) -> dict:
    import penumbra

    scene = penumbra.loads(text + "sampler sobol\n")
    imgs = np.stack([penumbra.render(scene, spp=spp, seed=100 + k, progress=False) for k in range(seeds)]).astype(
        np.float64
    )
    ref = imgs.mean(0)
    s2 = (spp * imgs.var(0, ddof=1) / (ref * ref + EPS)).mean(-1).ravel()
    h, w = scene.height, scene.width
    c = np.empty(h * w)
    for y in range(h):
        for x in range(w):
            _, rays = penumbra.render_tile_sums(
                scene, x0=x, y0=y, x1=x + 1, y1=y + 1, sample_start=0, sample_end=16, spp=spp, seed=7, threads=1
            )
            c[y * w + x] = rays / 16
    s = np.sqrt(s2)
    n = np.clip(32 * np.ceil(s2 / target**2 / 32), min_spp, max_spp)
    mse = np.mean(s2 / n)
    return dict(
        optimal_equal_samples=float(np.mean(s2) / np.mean(s) ** 2),
        optimal_equal_time=float(np.mean(s2) * np.mean(c) / np.mean(s * np.sqrt(c)) ** 2),
        equalise_mean_spp=float(n.mean()),
        equalise_equal_samples=float(np.mean(s2) / n.mean() / mse),
        equalise_equal_time=float(np.mean(s2) / ((c * n).sum() / c.sum()) / mse),
        at_min_spp=float(np.mean(n == min_spp)),
        s2_median=float(np.median(s2)),
        cost_median=float(np.median(c)),
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--target", type=float, default=0.05)
    ap.add_argument("--min-spp", type=int, default=32)
    ap.add_argument("--max-spp", type=int, default=512)
    ap.add_argument("--scenes", help="comma-separated subset of the scene names")
    a = ap.parse_args()
    texts = scene_texts(a.width, a.scenes.split(",") if a.scenes else None)
    for name in texts:
        row = bounds(texts[name], a.seeds, a.spp, a.target, a.min_spp, a.max_spp)
        print(json.dumps(dict(scene=name, **{k: round(v, 4) for k, v in row.items()})), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
