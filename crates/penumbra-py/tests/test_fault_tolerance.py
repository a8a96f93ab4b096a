"""A worker killed with SIGKILL mid-render: Dask reruns its tasks, the image completes and is
identical to the local render. A real cluster of processes started by the `dask` command line:
one scheduler and two workers (no nanny, so nothing restarts the killed one), on 127.0.0.1,
dashboard off."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import penumbra
import penumbra.distributed as pd
from helpers import spheres_text

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.timeout(150)


def wait_for(cond, timeout, what):
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            raise TimeoutError(f"timed out waiting for {what}")
        time.sleep(0.05)


@pytest.fixture
def processes(tmp_path):
    """A scheduler and two named workers as separate processes; all killed at the end."""
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, RAYON_NUM_THREADS="1", PYTHONPATH=os.pathsep.join(sys.path))
    common = ["--no-dashboard"]
    procs = {}
    logs = {}

    def start(name, args):
        logs[name] = open(tmp_path / f"{name}.log", "w")
        procs[name] = subprocess.Popen(
            [sys.executable, "-m", "dask", *args], stdout=logs[name], stderr=subprocess.STDOUT, env=env, cwd=tmp_path
        )

    try:
        start(
            "scheduler",
            ["scheduler", "--host", "127.0.0.1", "--port", "0", "--scheduler-file", str(sched_file), *common],
        )
        wait_for(lambda: sched_file.exists() and sched_file.stat().st_size > 0, 60, "the scheduler")
        for name in ("w1", "w2"):
            start(
                name,
                [
                    "worker",
                    "--scheduler-file",
                    str(sched_file),
                    "--host",
                    "127.0.0.1",
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--name",
                    name,
                    "--death-timeout",
                    "60",
                    *common,
                ],
            )
        yield sched_file, procs
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.terminate()
        for p in procs.values():
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for f in logs.values():
            f.close()


def test_sigkill_of_a_worker_mid_render_still_gives_the_identical_image(processes, tmp_path):
    from distributed import Client

    sched_file, procs = processes
    # 192 tasks (12 tiles x 16 passes) of some milliseconds each.
    scene = penumbra.loads(spheres_text(width=128, height=96, spp=256, count=16))
    want = penumbra.render(scene, progress=False)

    with Client(scheduler_file=str(sched_file), timeout="60s") as client:
        client.wait_for_workers(2, timeout=60)
        addr = {info["name"]: a for a, info in client.scheduler_info()["workers"].items()}
        victim = addr["w2"]
        killed = threading.Event()
        busy_at_kill = []

        def progress(done, total):
            # After a few results, kill w2 while it is running a task.
            if done >= 8 and not killed.is_set():
                end = time.monotonic() + 5
                while not client.processing(workers=[victim]).get(victim) and time.monotonic() < end:
                    time.sleep(0.005)
                busy_at_kill.extend(client.processing(workers=[victim]).get(victim, ()))
                os.kill(procs["w2"].pid, signal.SIGKILL)
                killed.set()

        stats: dict = {}
        got = pd.render(scene, client, tile=32, passes=1, progress=progress, stats=stats)

        assert killed.is_set(), "the worker was killed during the render"
        assert busy_at_kill, "the killed worker had tasks running"
        assert procs["w2"].wait(timeout=10) == -signal.SIGKILL
        wait_for(lambda: victim not in client.scheduler_info()["workers"], 30, "the scheduler to drop the dead worker")
        survivors = client.run(pd.worker_stats)
        assert list(survivors) == [addr["w1"]]

    assert stats["tasks"] == 192
    assert got.shape == want.shape and got.dtype == np.float32
    assert np.ascontiguousarray(got).tobytes() == np.ascontiguousarray(want).tobytes()
