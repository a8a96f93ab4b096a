#!/usr/bin/env python3
"""The cost of the barrier between Dask adaptive rounds (docs/benchmarks.md, "Adaptive sampling
on Dask"): an adaptive render against a uniform render of the same total samples, on one
LocalCluster, and how much of each render's wall time the workers sat idle.

    pip install . && pip install dask distributed      # a release build of penumbra
    python bench/distributed_barrier.py SCENE [--workers 2] [--target 0.05] [--max-spp 512]
        [--tile 16] [--rounds 3]

Workers are local processes, one thread each (RAYON_NUM_THREADS=1). Each timed render runs
inside `distributed.get_task_stream`, whose records give every task's compute interval: busy
= the sum of those, idle = workers x wall - busy (waiting at barriers, the client's adding and
deciding, scheduling). The uniform render gets the adaptive render's mean samples, rounded to
whole passes, with the Sobol sampler adaptive sampling uses. Rounds alternate the two renders;
medians are printed, with the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

# bench/distributed.py would shadow the `distributed` package: drop this folder from the path.
HERE = Path(__file__).resolve().parent
sys.path = [p for p in sys.path if Path(p or ".").resolve() != HERE]

import numpy as np  # noqa: E402

import penumbra  # noqa: E402
import penumbra.distributed as pd  # noqa: E402


def timed_render(client, scene, **kw) -> dict:
    from distributed import get_task_stream

    stats: dict = {}
    with get_task_stream(client) as ts:
        t = time.perf_counter()
        out = pd.render(scene, client, stats=stats, **kw)
        wall = time.perf_counter() - t
    busy = sum(
        s["stop"] - s["start"]
        for rec in ts.data
        if "penumbra-tile" in str(rec.get("key", ""))
        for s in rec["startstops"]
        if s["action"] == "compute"
    )
    return dict(out=out, wall=wall, busy=busy, rounds=stats.get("rounds"), tasks=stats["tasks"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--target", type=float, default=0.05)
    ap.add_argument("--max-spp", type=int, default=512)
    ap.add_argument("--tile", type=int, default=16)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    from distributed import Client, LocalCluster

    text = Path(a.scene).read_text()
    scene = penumbra.loads(text if "sampler sobol" in text else text + "sampler sobol\n")
    with (
        LocalCluster(
            n_workers=a.workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            worker_dashboard_address=None,
            env={"RAYON_NUM_THREADS": "1"},
        ) as cluster,
        Client(cluster) as client,
    ):
        client.wait_for_workers(a.workers, timeout=120)
        pd.render(scene, client, spp=16, tile=a.tile)  # start-up: imports, the scene's build
        adaptive = dict(noise_target=a.target, max_spp=a.max_spp, tile=a.tile, passes=2, aovs=["samples"])
        runs: dict[str, list[dict]] = {"adaptive": [], "uniform": []}
        spp = None
        load = [os.getloadavg()[0]]
        for _ in range(a.rounds):
            r = timed_render(client, scene, **adaptive)
            mean = float(r.pop("out")["samples"].mean())
            runs["adaptive"].append(dict(r, mean_spp=mean))
            spp = spp or max(16, 16 * round(mean / 16))
            r = timed_render(client, scene, spp=spp, tile=a.tile, passes=2)
            r.pop("out")
            runs["uniform"].append(r)
        load.append(os.getloadavg()[0])
    for kind, rs in runs.items():
        wall = float(np.median([r["wall"] for r in rs]))
        busy = float(np.median([r["busy"] for r in rs]))
        idle = [1 - r["busy"] / (a.workers * r["wall"]) for r in rs]
        print(
            json.dumps(
                dict(
                    kind=kind,
                    spp=spp if kind == "uniform" else round(float(np.median([r["mean_spp"] for r in rs])), 1),
                    wall=round(wall, 3),
                    busy=round(busy, 3),
                    idle_fraction=round(float(np.median(idle)), 3),
                    rounds=rs[0]["rounds"],
                    tasks=rs[0]["tasks"],
                    load=[round(x, 2) for x in load],
                )
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
