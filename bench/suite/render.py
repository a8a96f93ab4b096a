"""Rendering one scene with either renderer: penumbra through its CLI (float EXR; render and
load seconds from its closing line), Mitsuba 3 in this process (its scene loaded once, each
timed render after an untimed warm-up render of the same sample count and thread count, so
that the LLVM variant's JIT compile is not counted)."""

import contextlib
import os
import subprocess
import time

import numpy as np
from mitsuba_cornell import CLI, LLVM_CHUNK_SPP, parse_seconds
from mitsuba_scene import mitsuba_module

VARIANT = "llvm_ad_rgb"


@contextlib.contextmanager
def bitmap_pool():
    """Dr.Jit's pool at two threads or more around a `mi.Bitmap` EXR read or write: with
    `dr.set_thread_count(1)` Mitsuba 3.9.1's EXR reader waits forever (seen here)."""
    import drjit as dr

    n = dr.thread_count()
    if n < 2:
        dr.set_thread_count(2)
    try:
        yield
    finally:
        if n < 2:
            dr.set_thread_count(n)


def penumbra_version():
    r = subprocess.run([CLI, "--version"], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{CLI} --version failed (build it: cargo build --release -p penumbra-cli)")
    return r.stdout.strip()


def penumbra_render(test_path, spp, seed, threads):
    """(image float64 (h, w, 3), render seconds, load seconds) of a `.test` file."""
    import mitsuba as mi

    exr = os.path.splitext(test_path)[0] + f"_s{seed}_t{threads}_n{spp}.exr"
    cmd = [CLI, "render", test_path, "-o", exr, "--spp", str(spp), "--seed", str(seed), "--threads", str(threads)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"penumbra render failed ({' '.join(cmd)}):\n{r.stderr}")
    lines = [x for x in r.stderr.replace("\r", "\n").splitlines() if x.strip()]
    times = parse_seconds(lines[-1] if lines else "")
    if not times:
        raise RuntimeError(f"penumbra's closing line has no times: {lines[-1:]!r}")
    with bitmap_pool():
        img = np.array(mi.Bitmap(exr), dtype=np.float64)[..., :3]
    os.remove(exr)
    return img, times["render"], times["load"]


class MitsubaScene:
    """A converted scene dict, loaded once in the LLVM variant."""

    def __init__(self, scene_dict, threads):
        self.mi = mitsuba_module(VARIANT, threads)
        t0 = time.perf_counter()
        self.scene = self.mi.load_dict(scene_dict)
        self.load_s = time.perf_counter() - t0
        self.warm = set()

    def render(self, spp, seed, threads):
        """(image float64 (h, w, 3), seconds) of one timed render, after a warm-up render
        at this spp and thread count the first time."""
        mitsuba_module(VARIANT, threads)
        if (spp, threads) not in self.warm:
            np.array(self.mi.render(self.scene, spp=spp, seed=seed + 7777))
            self.warm.add((spp, threads))
        t0 = time.perf_counter()
        img = np.array(self.mi.render(self.scene, spp=spp, seed=seed), dtype=np.float64)[..., :3]
        return img, time.perf_counter() - t0

    def render_many(self, spp, seed, threads):
        """A converged render in chunks (the LLVM variant traces a call's samples as one
        wavefront, whose memory grows with spp); each chunk its own seed."""
        mitsuba_module(VARIANT, threads)
        chunks = [LLVM_CHUNK_SPP] * (spp // LLVM_CHUNK_SPP) + ([spp % LLVM_CHUNK_SPP] if spp % LLVM_CHUNK_SPP else [])
        total = 0
        for k, n in enumerate(chunks):
            img = np.array(self.mi.render(self.scene, spp=n, seed=seed * 100000 + k), dtype=np.float64)
            total = total + img[..., :3] * n
        return total / spp
