"""Per-sphere comparison of the `metals` scene's cached references (run the suite's
`--references-only` for metals first, at the same width and --ref-spp; the scene's
`ref_scale` applies): for each sphere, the
mean radiance over the pixels whose centre ray meets it (radius shrunk 3 % to keep silhouette
pixels out), penumbra over Mitsuba - 1, its one-sigma noise from the half-split references,
and what `smith.py` predicts from the Smith terms alone (disk-averaged white-metal albedo,
separable / height-correlated - 1, under uniform light; the sky is not uniform, so it is a
guide to the size and sign, not a fit).

    bench/.venv/bin/python bench/suite/metals_analysis.py [--width 128] [--ref-spp 1024]
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from suite import reference, smith  # noqa: E402
from suite.__main__ import CACHE  # noqa: E402
from suite.render import VARIANT, penumbra_version  # noqa: E402
from suite.scenes import METAL_RADIUS, METALS, METALS_CAMERA, SCENES, metal_centres, metals  # noqa: E402


def cached_halves(width, ref_spp, cache):
    import mitsuba as mi

    text = metals(width, os.path.join(cache, "derived"))
    out = []
    for who, version in (("penumbra", penumbra_version()), ("mitsuba", f"mitsuba {mi.__version__} {VARIANT}")):
        key = reference.scene_key(text, version, ref_spp, cache)
        path = os.path.join(cache, "references", f"metals-{who}-{key}.npz")
        if not os.path.exists(path):
            sys.exit(f"no cached reference {path}: run the suite with --scenes metals --references-only first")
        out.append(np.load(path)["halves"].astype(np.float64))
    return out


def sphere_masks(w, h):
    """One boolean (h, w) mask per sphere: pixel-centre rays of the `.test` camera meeting it."""
    eye, at, up, fovy = (np.asarray(x, dtype=float) if i < 3 else x for i, x in enumerate(METALS_CAMERA))
    f = (at - eye) / np.linalg.norm(at - eye)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    t = np.tan(np.radians(fovy) / 2)
    jj, ii = np.meshgrid(np.arange(h) + 0.5, np.arange(w) + 0.5, indexing="ij")
    x = (2 * ii / w - 1) * t * w / h
    y = (1 - 2 * jj / h) * t
    d = f + x[..., None] * r + y[..., None] * u
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    masks = []
    for c in metal_centres():
        oc = eye - np.asarray(c)
        b = d @ oc
        disc = b * b - (oc @ oc - (0.97 * METAL_RADIUS) ** 2)
        masks.append(disc > 0)
    return masks


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--width", type=int, default=128)
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--cache", default=CACHE)
    args = ap.parse_args()
    spec = next(s for s in SCENES if s.name == "metals")
    p, m = cached_halves(args.width, args.ref_spp * spec.ref_scale, os.path.abspath(args.cache))
    h, w = p.shape[1:3]
    agree = reference.agreement(p, m)
    print(
        f"whole image: 8x8 mean rel diff {agree['mean_rel_diff_8x8']:.4f}, floor {agree['noise_floor_8x8']:.4f}, "
        f"ratio {agree['ratio_to_floor']:.2f}"
    )
    print(
        "| sphere | base colour | roughness | pixels | penumbra / Mitsuba - 1 (lum.) | 1 sigma | z "
        "| passes (abs z < 2) | Smith prediction |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|---|---:|")
    lum = np.array([0.2126, 0.7152, 0.0722])
    for k, (mask, (base, rough)) in enumerate(zip(sphere_masks(w, h), METALS, strict=True)):
        n = int(mask.sum())
        pm, mm = p.mean(axis=0)[mask] @ lum, m.mean(axis=0)[mask] @ lum
        # Noise of each region mean from the halves: half their difference per pixel.
        sp = np.sqrt(np.sum(((p[0] - p[1])[mask] @ lum / 2) ** 2)) / n
        sm = np.sqrt(np.sum(((m[0] - m[1])[mask] @ lum / 2) ** 2)) / n
        rel = pm.mean() / mm.mean() - 1
        sigma = np.hypot(sp / mm.mean(), sm * pm.mean() / mm.mean() ** 2)
        pred = 1 / (smith.disk_average(rough**2, False) / smith.disk_average(rough**2, True)) - 1
        colour = " ".join(f"{c:g}" for c in base)
        ok = "yes" if abs(rel) < 2 * sigma else "no"
        print(
            f"| {k} | {colour} | {rough} | {n} | {rel:+.2%} | {sigma:.2%} | {rel / sigma:+.1f} | {ok} | {pred:+.2%} |"
        )


if __name__ == "__main__":
    main()
