#!/usr/bin/env python3
"""Adaptive sampling against uniform sampling at equal time (issue 29), for docs/benchmarks.md.

    cargo build --release --workspace               # or --penumbra PATH / $PENUMBRA_CLI
    python bench/adaptive.py [--width 128] [--ref-spp 4096] [--target 0.05] [--max-spp 1024]
        [--threads 2] [--rounds 1] [--json out.json]      # a Python with numpy and mitsuba

Per scene: a converged reference (penumbra, another seed, --ref-spp); the adaptive render
(`--noise-target`, `--max-spp`), its seconds T_a and mean samples per pixel; a uniform render
at the same mean samples (rounded to whole passes of 16) and its seconds T_u. Relative MSE
(bench/suite/metrics.py) against the reference. "Equal time" scales the uniform error by
T_u / T_a: a uniform render's relative MSE falls as 1 / samples, and its time grows with
them, so that is the uniform error it would have reached in the adaptive render's time
(exact up to the 1/N law, which the reference's own noise, below the renders', leaves
intact). The ratio uniform / adaptive > 1 means adaptive wins. Adaptive sampling renders with
the Sobol sampler (docs/adaptive.md), so the uniform render is made twice: with the scene's
stratified sampler, as `render` would, and with `sampler sobol`, which isolates adaptive
sampling's own gain. Every render uses `--threads` threads (2).

Scenes (uneven noise, but the last): the suite's glass sphere with its caustic; a dark
corner (a room lit by a small light around a wall, so that one corner sees only
interreflections); a bright sky (an environment map seen directly over a diffuse ground
with blocks); Mitsuba's Cornell box (even noise: adaptive must not lose more than 5 %).
Images are written under /tmp (never committed).

Time is measured twice: the renderer's own wall seconds ("rendered ... in X s", loading not
counted) and the CPU seconds of the render process (user + system, less those of a 1-spp
render of the same scene: loading and set-up). On a shared machine the wall seconds follow
the load; the CPU seconds do not, but they leave out threads' idle waiting (the barrier at
each decision). `--rounds N` repeats the timed renders N times, interleaved, and takes each
one's median; the images (fixed seeds) are the same every round. References are kept in
`--cache` (keyed by the scene text and `--ref-spp`), so that rounds and reruns reuse them.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from suite import scenes as suite_scenes  # noqa: E402
from suite.metrics import rel_mse  # noqa: E402

SHARED = suite_scenes.SHARED  # beside the checkout, or beside the worktrees


def dark_corner(width: int) -> str:
    """A closed room, a small ceiling light on the left behind a partition: the right corner
    is lit only by light bounced off the walls."""
    lines = suite_scenes.header(width, width, (0, 1, 3.2), (0, 1, 0), (0, 1, 0), 50)
    q = suite_scenes.quad
    lines.append("diffuse 0.75 0.75 0.75")
    q(lines, (-1.5, 0, 1.5), (3, 0, 0), (0, 0, -3))  # floor
    q(lines, (-1.5, 2, -1.5), (3, 0, 0), (0, 0, 3))  # ceiling
    q(lines, (-1.5, 0, -1.5), (3, 0, 0), (0, 2, 0))  # back wall
    q(lines, (-1.5, 0, 1.5), (0, 0, -3), (0, 2, 0))  # left wall
    q(lines, (1.5, 0, -1.5), (0, 0, 3), (0, 2, 0))  # right wall
    q(lines, (0.3, 0, -1.5), (0, 2, 0), (0, 0, 2.2))  # partition, both faces
    q(lines, (0.3, 0, -1.5), (0, 0, 2.2), (0, 2, 0))
    suite_scenes.light(lines, (-1.2, 1.99, -1.2), (0.3, 0, 0), (0, 0, 0.3), (40, 38, 34))
    return "\n".join(lines) + "\n"


def bright_sky(width: int) -> str:
    """Blocks on a ground plane under an environment map, the sky filling the upper half."""
    env = os.path.join(SHARED, "envmaps", "venice_sunset_1k.hdr")
    lines = suite_scenes.header(width, width * 3 // 4, (0, 1.2, 4), (0, 0.8, 0), (0, 1, 0), 50)
    lines.append(f"envmap {env} 1")
    lines.append("diffuse 0.6 0.6 0.6")
    suite_scenes.quad(lines, (-20, 0, 20), (40, 0, 0), (0, 0, -40))
    lines += ["diffuse 0.7 0.3 0.2", "sphere -0.8 0.5 0 0.5", "diffuse 0.2 0.5 0.7", "sphere 0.7 0.35 0.4 0.35"]
    return "\n".join(lines) + "\n"


SCENES = {
    "glass and caustic": lambda width: suite_scenes.glass(width, None),
    "dark corner": dark_corner,
    "bright sky": bright_sky,
    "Mitsuba box": lambda width: suite_scenes.cornell(width, None),  # converted with mitsuba
}


def scene_texts(width: int, names: list[str] | None = None) -> dict[str, str]:
    """The scenes' texts at `width`, of `names` only (all by default): the box needs mitsuba."""
    return {name: SCENES[name](width) for name in (names or list(SCENES))}


def render(penumbra: str, scene: str, out: str, args: list[str], threads: int) -> dict:
    """Renders; returns the wall and CPU seconds and, for an adaptive render, the mean samples
    per pixel."""
    cmd = [penumbra, "render", scene, "-o", out, "--threads", str(threads), *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(cmd, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    mean = re.search(r"([0-9.]+) spp on average", r.stderr)
    return dict(
        wall=float(re.search(r"in ([0-9.]+) s", r.stderr).group(1)),
        cpu=cpu,
        mean=float(mean.group(1)) if mean else None,
    )


def median(values: list[float]) -> float:
    return float(np.median(np.asarray(values)))


def read_exr(path: str) -> np.ndarray:
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    return np.array(dict(mi.Bitmap(path).split())["<root>"], dtype=np.float32)[..., :3]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--penumbra", default=os.environ.get("PENUMBRA_CLI", os.path.join(ROOT, "target/release/penumbra")))
    ap.add_argument("--width", type=int, default=128)
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--target", type=float, default=0.05)
    ap.add_argument("--max-spp", type=int, default=1024)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=1, help="timed renders per kind, interleaved (median)")
    ap.add_argument("--cache", default=os.path.join(tempfile.gettempdir(), "penumbra-adaptive-refs"))
    ap.add_argument("--scenes", help="comma-separated subset of the scene names")
    ap.add_argument("--json")
    a = ap.parse_args()
    rows = []
    work = tempfile.mkdtemp(prefix="penumbra-adaptive-")
    os.makedirs(a.cache, exist_ok=True)
    chosen = a.scenes.split(",") if a.scenes else list(SCENES)
    texts = scene_texts(a.width, chosen)
    for name in chosen:
        stem = os.path.join(work, name.replace(" ", "_"))
        path, sobol_path = stem + ".test", stem + ".sobol.test"
        with open(path, "w") as f:
            f.write(texts[name])
        # Uniform with the Sobol sampler too, which adaptive sampling takes: the gain that is
        # adaptive sampling's own, apart from the sampler's.
        with open(sobol_path, "w") as f:
            f.write(texts[name] + "sampler sobol\n")
        key = hashlib.sha256(f"{texts[name]}|{a.ref_spp}".encode()).hexdigest()[:16]
        ref_exr = os.path.join(a.cache, f"{name.replace(' ', '_')}-{key}.exr")
        if not os.path.exists(ref_exr):
            tmp = ref_exr + ".part.exr"
            render(a.penumbra, path, tmp, ["--spp", str(a.ref_spp), "--seed", "1"], a.threads)
            shutil.move(tmp, ref_exr)
        ad_exr, un_exr, so_exr, one_exr = (stem + f".{k}.exr" for k in ("ad", "un", "sobol", "one"))
        load_before = os.getloadavg()[0]
        adaptive_args = ["--noise-target", str(a.target), "--max-spp", str(a.max_spp)]
        spp = None
        times: dict[str, list[dict]] = {"ad": [], "un": [], "so": [], "one": []}
        for _ in range(a.rounds):
            times["one"].append(render(a.penumbra, sobol_path, one_exr, ["--spp", "1"], a.threads))
            times["ad"].append(render(a.penumbra, path, ad_exr, adaptive_args, a.threads))
            if spp is None:
                mean = times["ad"][0]["mean"]
                spp = max(16, 16 * round(mean / 16))
            times["un"].append(render(a.penumbra, path, un_exr, ["--spp", str(spp)], a.threads))
            times["so"].append(render(a.penumbra, sobol_path, so_exr, ["--spp", str(spp)], a.threads))
        load_after = os.getloadavg()[0]
        fixed = median([t["cpu"] for t in times["one"]])
        wall = {k: median([t["wall"] for t in v]) for k, v in times.items()}
        cpu = {k: max(median([t["cpu"] for t in v]) - fixed, 1e-9) for k, v in times.items()}
        ref = read_exr(ref_exr)
        e_ad, e_un = rel_mse(read_exr(ad_exr), ref), rel_mse(read_exr(un_exr), ref)
        e_so = rel_mse(read_exr(so_exr), ref)
        mean = times["ad"][0]["mean"]
        row = dict(
            scene=name,
            load=[round(load_before, 2), round(load_after, 2)],
            adaptive_seconds=wall["ad"],
            adaptive_cpu=cpu["ad"],
            adaptive_mean_spp=mean,
            adaptive_rel_mse=e_ad,
            uniform_spp=spp,
            uniform_seconds=wall["un"],
            uniform_cpu=cpu["un"],
            uniform_rel_mse=e_un,
            ratio_equal_time=e_un * wall["un"] / wall["ad"] / e_ad,
            ratio_equal_cpu=e_un * cpu["un"] / cpu["ad"] / e_ad,
            ratio_equal_samples=e_un * spp / mean / e_ad,
            sobol_seconds=wall["so"],
            sobol_cpu=cpu["so"],
            sobol_rel_mse=e_so,
            ratio_equal_time_sobol=e_so * wall["so"] / wall["ad"] / e_ad,
            ratio_equal_cpu_sobol=e_so * cpu["so"] / cpu["ad"] / e_ad,
            ratio_equal_samples_sobol=e_so * spp / mean / e_ad,
        )
        rows.append(row)
        print(json.dumps(row), flush=True)
    print()
    print(
        "| scene | load | adaptive: mean spp, relMSE, wall s, CPU s | uniform stratified: spp, relMSE, wall s, CPU s"
        " | ratio (wall, CPU) | uniform Sobol: relMSE, wall s, CPU s | ratio to Sobol (wall, CPU, samples) |"
    )
    print("|---|---|---|---|---:|---|---:|")
    for r in rows:
        print(
            f"| {r['scene']} | {r['load'][0]:.1f}-{r['load'][1]:.1f} "
            f"| {r['adaptive_mean_spp']:.1f}, {r['adaptive_rel_mse']:.3g}, "
            f"{r['adaptive_seconds']:.2f}, {r['adaptive_cpu']:.2f} "
            f"| {r['uniform_spp']}, {r['uniform_rel_mse']:.3g}, {r['uniform_seconds']:.2f}, {r['uniform_cpu']:.2f} "
            f"| {r['ratio_equal_time']:.2f}x, {r['ratio_equal_cpu']:.2f}x "
            f"| {r['sobol_rel_mse']:.3g}, {r['sobol_seconds']:.2f}, {r['sobol_cpu']:.2f} "
            f"| {r['ratio_equal_time_sobol']:.2f}x, {r['ratio_equal_cpu_sobol']:.2f}x, "
            f"{r['ratio_equal_samples_sobol']:.2f}x |"
        )
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
