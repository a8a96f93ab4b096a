#!/usr/bin/env python3
"""Distributed rendering on one machine: the speed-up of 2 Dask workers over 1, and the overhead
of the distributed path over a local render of the same work.

    pip install . && pip install dask distributed      # a release build of penumbra
    python bench/distributed.py [SCENE] [--spp 256] [--tile 64] [--passes 4]

Workers are local processes (127.0.0.1, dashboard off), one thread each and RAYON_NUM_THREADS=1,
so that 1 worker uses one core and 2 workers two: the local baseline is `penumbra.render` with
`threads=1` (and, for reference, all cores). Every distributed image is checked to be equal bit
for bit to the local one. Each cluster renders once at 16 spp first (worker start-up, imports,
scene build), then the timed render (the scene cached on the workers).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

# This file's name would shadow the `distributed` package: drop its folder from the path.
HERE = Path(__file__).resolve().parent
sys.path = [p for p in sys.path if Path(p or ".").resolve() != HERE]

import numpy as np  # noqa: E402

import penumbra  # noqa: E402
import penumbra.distributed as pd  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENE = ROOT.parent / "shared" / "scenes" / "course" / "hw1" / "scene6.test"


def timed(f):
    t = time.perf_counter()
    r = f()
    return r, time.perf_counter() - t


def cluster_render(scene, workers, spp, seed, tile, passes):
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            worker_dashboard_address=None,
            env={"RAYON_NUM_THREADS": "1"},
        ) as cluster,
        Client(cluster) as client,
    ):
        client.wait_for_workers(workers, timeout=120)
        _, cold = timed(lambda: pd.render(scene, client, spp=min(16, spp), seed=seed, tile=tile, passes=passes))
        stats: dict = {}
        image, t = timed(lambda: pd.render(scene, client, spp=spp, seed=seed, tile=tile, passes=passes, stats=stats))
    return image, t, cold, stats


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", nargs="?", default=str(DEFAULT_SCENE))
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tile", type=int, default=64)
    ap.add_argument("--passes", type=int, default=4)
    args = ap.parse_args()
    if not Path(args.scene).is_file():
        raise SystemExit(f"{args.scene}: not found (the course scenes live in ../shared/scenes)")

    scene = penumbra.load(args.scene)
    n_tasks = len(pd.plan(scene.width, scene.height, args.spp, args.tile, args.passes))
    print(f"scene {args.scene}: {scene.width}x{scene.height}, {args.spp} spp, seed {args.seed}")
    print(
        f"tasks: tile {args.tile}, {args.passes} passes of {penumbra.PASS_SAMPLES} samples per task -> {n_tasks} tasks"
    )
    print(
        f"machine: {os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}"
    )

    local1, t_local1 = timed(lambda: penumbra.render(scene, spp=args.spp, seed=args.seed, threads=1, progress=False))
    print(f"local render, 1 thread:        {t_local1:8.2f} s")
    local_all, t_local_all = timed(lambda: penumbra.render(scene, spp=args.spp, seed=args.seed, progress=False))
    print(f"local render, all threads:     {t_local_all:8.2f} s")
    assert local1.tobytes() == local_all.tobytes()

    results = {}
    for workers in (1, 2):
        image, t, cold, stats = cluster_render(scene, workers, args.spp, args.seed, args.tile, args.passes)
        same = np.ascontiguousarray(image).tobytes() == np.ascontiguousarray(local1).tobytes()
        results[workers] = t
        print(
            f"distributed, {workers} worker{'s' if workers > 1 else ' '}:       {t:8.2f} s"
            f"  ({stats['rays'] / t * 1e-6:.2f} Mrays/s; warm-up at 16 spp {cold:.2f} s; identical to local: {same})"
        )
        if not same:
            raise SystemExit("distributed image differs from the local one")

    speedup = results[1] / results[2]
    overhead = results[1] / t_local1 - 1
    print(f"speed-up of 2 workers over 1:  {speedup:8.2f}x")
    print(f"overhead of 1 worker over a local 1-thread render: {100 * overhead:+.1f} %")


if __name__ == "__main__":
    main()
