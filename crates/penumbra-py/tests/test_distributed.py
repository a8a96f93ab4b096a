"""Rendering on Dask: bit-identical to the local render, scenes cached per worker process, the
command line. A real local cluster: two worker processes on 127.0.0.1, dashboard off."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import penumbra
import penumbra.distributed as pd
from helpers import cli_binary, spheres_text

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.timeout(120)


def bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    env = {"RAYON_NUM_THREADS": "1"}
    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        worker_dashboard_address=None,
        env=env,
    ) as c:
        yield c


@pytest.fixture
def client(cluster):
    from distributed import Client

    with Client(cluster) as c:
        c.wait_for_workers(2, timeout=60)
        yield c


@pytest.mark.parametrize(
    "size, spp, tile, passes",
    [
        ((48, 32), 40, 64, 4),  # one tile, spp not a multiple of the pass
        ((37, 23), 64, 16, 1),  # ragged tiles, one pass per task
        ((40, 30), 48, 7, 2),  # tiles of another size than the local renderer's 16
    ],
)
def test_equals_the_local_render_bit_for_bit(client, size, spp, tile, passes):
    scene = penumbra.loads(spheres_text(width=size[0], height=size[1], spp=spp))
    want = penumbra.render(scene, progress=False)
    seen = []
    stats: dict = {}
    got = pd.render(scene, client, tile=tile, passes=passes, progress=lambda d, t: seen.append((d, t)), stats=stats)
    assert got.dtype == np.float32 and got.shape == want.shape
    assert bits(got) == bits(want)
    n = len(pd.plan(size[0], size[1], spp, tile, passes))
    assert seen[-1] == (n, n) and len(seen) == n
    assert stats["tasks"] == n and stats["rays"] > 0


def test_aovs_equal_the_local_ones_bit_for_bit(client):
    from test_aovs import ALL, LIT

    scene = penumbra.loads(LIT)
    want = penumbra.render(scene, aovs=ALL, progress=False)
    got = pd.render(scene, client, aovs=ALL, tile=7, passes=1)
    assert sorted(got) == sorted(want)
    for name in want:
        assert got[name].dtype == want[name].dtype and bits(got[name]) == bits(want[name]), name


def test_seed_and_builder_scenes(client):
    b = penumbra.SceneBuilder()
    b.size(30, 20)
    b.camera((0, 0, 5), (0, 0, 0), (0, 1, 0), 45)
    m = b.material(diffuse=(0.7, 0.3, 0.2), specular=0.3, shininess=10)
    b.sphere((0, 0, 0), 1.0, material=m)
    v = np.array([[-2, -1, -2], [2, -1, -2], [0, -1, 2]], np.float32)
    b.mesh(v, np.array([[0, 2, 1]]), material=m)
    b.point_light((1, 2, 3), 1.0)
    b.settings(spp=32)
    scene = b.build()
    for seed in (0, 5):
        want = penumbra.render(scene, seed=seed, progress=False)
        assert bits(pd.render(scene, client, seed=seed, tile=16, passes=1)) == bits(want)


def test_workers_build_each_scene_once(client):
    scene = penumbra.loads(spheres_text(width=40, height=40, spp=64, seed=11))
    before = client.run(pd.worker_stats)
    pd.render(scene, client, tile=8, passes=1)  # 25 tiles x 4 passes = 100 tasks
    pd.render(scene, client, tile=8, passes=2, spp=32)  # 25 more
    after = client.run(pd.worker_stats)
    tasks = {w: after[w]["tasks"] - before[w]["tasks"] for w in after}
    builds = {w: after[w]["builds"] - before[w]["builds"] for w in after}
    assert sum(tasks.values()) == 125, tasks
    for w in after:
        # One build per worker process that ran tasks of the scene, however many it ran.
        assert builds[w] == (1 if tasks[w] else 0), (tasks, builds)
        assert (scene.content_hash in after[w]["cached"]) == bool(tasks[w])


def test_plan_covers_every_pass_of_every_tile():
    tasks = pd.plan(50, 20, 72, tile=16, passes=2)
    ps = penumbra.passes(72)  # 5 passes
    tiles = {(t.x0, t.y0, t.x1, t.y1) for t in tasks}
    assert len(tiles) == 4 * 2
    for tl in tiles:
        mine = sorted((t.first_pass, t.sample_start, t.sample_end) for t in tasks if (t.x0, t.y0, t.x1, t.y1) == tl)
        assert [m[0] for m in mine] == [0, 2, 4]
        assert [(m[1], m[2]) for m in mine] == [(0, 32), (32, 64), (64, 72)]
    assert ps[-1] == (64, 72)


def test_command_line_renders_on_the_cluster(client, tmp_path, missing_tool_for_part):
    p = tmp_path / "s.test"
    p.write_text(spheres_text(width=40, height=24, spp=32) + "gamma 2.2\n")
    out_dist, out_local = tmp_path / "dist.png", tmp_path / "local.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    addr = client.scheduler.address
    r = subprocess.run(
        [sys.executable, "-m", "penumbra", "render", str(p), "--scheduler", addr, "-o", str(out_dist), "--tile", "16"],
        capture_output=True,
        text=True,
        env=env,
        timeout=90,
    )
    assert r.returncode == 0, r.stderr
    assert f"on {addr}" in r.stderr
    assert "Msamples/s" in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "penumbra", "render", str(p), "-o", str(out_local), "-q"],
        capture_output=True,
        text=True,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    assert out_dist.read_bytes() == out_local.read_bytes()
    exe = cli_binary()
    if exe is None:
        missing_tool_for_part("the penumbra binary is not built (cargo build): its image is not compared")
    else:
        out_cli = tmp_path / "cli.png"
        subprocess.run([str(exe), "render", str(p), "-o", str(out_cli), "-q"], check=True)
        assert out_cli.read_bytes() == out_local.read_bytes()
    r = subprocess.run(
        [sys.executable, "-m", "penumbra", "render", str(tmp_path / "missing.test")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert r.returncode == 1 and "missing.test" in r.stderr
    r = subprocess.run([sys.executable, "-m", "penumbra", "render"], capture_output=True, text=True, env=env)
    assert r.returncode == 2
