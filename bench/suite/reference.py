"""Converged references, cached on disk, and the check that the two renderers' converged images
agree within their noise floor.

Each renderer renders a reference in two halves with different seeds (`ref_spp / 2` samples
each). `mitsuba_cornell.compare` then gives, on 8x8-pixel block means, the mean relative
difference |p - m| / m of the two full references and the noise floor: the same statistic of
half the differences of the halves, which is what pure Monte Carlo noise of the two references
would show. Their ratio is about 1 when the renderers agree; a scene whose ratio exceeds
`AGREE_RATIO` is flagged (a finding to report, not something to tune away).

Cache: `<cache>/references/<scene>-<renderer>-<key>.npz` (the halves, float32) with the key a
hash of the scene text (the cache's, the repository's and ../shared's paths replaced by placeholders, so a
checkout elsewhere finds the same file), the renderer's version, the reference spp and seeds.
"""

import hashlib
import os
import sys
import warnings

import numpy as np
from mitsuba_cornell import compare, save_exr

from .render import bitmap_pool
from .scenes import ROOT, SHARED

AGREE_RATIO = 1.5
SEEDS = (1001, 1002)


def scene_key(text, version, ref_spp, cache_dir):
    canonical = text.replace(cache_dir, "<cache>").replace(ROOT, "<repo>").replace(SHARED, "<shared>")
    h = hashlib.sha256(f"{version}\n{ref_spp}\n{SEEDS}\n{canonical}".encode()).hexdigest()
    return h[:16]


def cached(cache_dir, name, renderer, key, render_half, refresh=False):
    """The (2, h, w, 3) halves from the cache, or rendered by `render_half(seed)` and stored."""
    d = os.path.join(cache_dir, "references")
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, f"{name}-{renderer}-{key}.npz")
    if os.path.exists(path) and not refresh:
        return np.load(path)["halves"].astype(np.float64), path, True
    halves = []
    for seed in SEEDS:
        print(f"  reference {name} / {renderer}: half seed {seed} ...", file=sys.stderr, flush=True)
        halves.append(render_half(seed))
    halves = np.stack(halves)
    tmp = path + ".tmp.npz"
    np.savez_compressed(tmp, halves=halves.astype(np.float32))
    os.replace(tmp, path)
    with bitmap_pool():
        save_exr(halves.mean(axis=0), path[: -len(".npz")] + ".exr")
    return halves, path, False


def agreement(p_halves, m_halves):
    """The agreement summary of two references (see the module's doc)."""
    with warnings.catch_warnings():
        # compare()'s statistics away from the Cornell light are empty for scenes without one.
        warnings.simplefilter("ignore", RuntimeWarning)
        c = compare(list(p_halves), list(m_halves))
    ratio = c["mean_rel_diff_all"] / c["noise_floor_all"] if c["noise_floor_all"] > 0 else float("inf")
    return {
        "mean_rel_diff_8x8": c["mean_rel_diff_all"],
        "noise_floor_8x8": c["noise_floor_all"],
        "ratio_to_floor": ratio,
        "agree": bool(ratio <= AGREE_RATIO),
        "mean_signed_rel": c["mean_signed_rel"],
        "image_mean_ratio_penumbra_over_mitsuba": c["image_mean_ratio"],
        "p95_rel_diff_8x8": c["p95_rel_diff"],
    }
