"""Adaptive sampling on Dask (docs/distributed.md, docs/adaptive.md): the same bits as the local
adaptive render for any cluster and split into tasks, refusals before any task is sent, and
stopped pixels that take no more samples. Real local clusters on 127.0.0.1, dashboard off."""

from __future__ import annotations

import numpy as np
import pytest

import penumbra
import penumbra.distributed as pd
from test_adaptive import UNEVEN

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.timeout(180)


def bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def local_cluster(workers: int):
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        worker_dashboard_address=None,
        env={"RAYON_NUM_THREADS": "1"},
    )


@pytest.fixture(scope="module")
def clusters():
    with local_cluster(1) as one, local_cluster(2) as two:
        yield {1: one, 2: two}


@pytest.fixture
def client_of(clusters):
    from distributed import Client

    opened = []

    def connect(workers: int):
        c = Client(clusters[workers])
        opened.append(c)
        c.wait_for_workers(workers, timeout=60)
        return c

    yield connect
    for c in opened:
        c.close()


class NoSubmit:
    """A client that fails the test if anything is submitted to it."""

    def submit(self, *args, **kwargs):
        raise AssertionError("a task was submitted")


@pytest.mark.parametrize(
    "workers, tile, passes, settings",
    [
        (1, 64, 1, dict(noise_target=0.1)),  # one tile, one pass per task
        (2, 7, 2, dict(noise_target=0.1, max_spp=80)),  # ragged tiles, a last round of one pass
        (2, 5, 4, dict(noise_target=0.15, min_spp=64, max_spp=160)),  # tasks capped at a round
    ],
)
def test_equals_the_local_adaptive_render_bit_for_bit(client_of, workers, tile, passes, settings):
    scene = penumbra.loads(UNEVEN)
    aovs = ["samples", "variance", "albedo"]
    want = penumbra.render(scene, aovs=aovs, progress=False, **settings)
    counts = want["samples"]
    most = settings.get("max_spp", scene.spp)
    # Not vacuous: some pixels stopped early, others took every sample.
    assert counts.min() < most and counts.max() == most, (counts.min(), counts.max())
    seen = []
    stats: dict = {}
    got = pd.render(
        scene,
        client_of(workers),
        aovs=aovs,
        tile=tile,
        passes=passes,
        progress=lambda d, t: seen.append((d, t)),
        stats=stats,
        **settings,
    )
    assert sorted(got) == sorted(want)
    for name in want:
        assert got[name].dtype == want[name].dtype and bits(got[name]) == bits(want[name]), name
    # The image alone, without AOVs, too.
    beauty = pd.render(scene, client_of(workers), tile=tile, passes=passes, **settings)
    assert bits(beauty) == bits(penumbra.render(scene, progress=False, **settings))
    uniform = len(pd.plan(scene.width, scene.height, most, tile, min(passes, pd.ADAPTIVE_DECISION_PASSES)))
    assert 0 < stats["tasks"] <= uniform, (stats, uniform)
    if tile < max(scene.width, scene.height):
        # Tiles whose pixels all stopped got no task: fewer than a uniform render's (one tile
        # over the whole image has active pixels to the end, as some pixels take every sample).
        assert stats["tasks"] < uniform, (stats, uniform)
    assert stats["rounds"] >= 2 and stats["rays"] > 0
    assert seen[-1] == (stats["tasks"], stats["tasks"]) and len(seen) >= stats["tasks"]


def test_settings_are_refused_before_any_task_is_sent():
    scene = penumbra.loads(UNEVEN)
    client = NoSubmit()
    for bad in (0.0, 1.0, -0.5, float("nan")):
        with pytest.raises(ValueError, match="noise_target must be a relative error above 0 and below 1"):
            pd.render(scene, client, noise_target=bad)
    with pytest.raises(ValueError, match=r"\(64\) is more than the maximum \(32\)"):
        pd.render(scene, client, noise_target=0.1, min_spp=64, max_spp=32)
    with pytest.raises(ValueError, match="need noise_target"):
        pd.render(scene, client, max_spp=32)
    with pytest.raises(ValueError, match="one setting"):
        pd.render(scene, client, noise_target=0.1, spp=64, max_spp=32)
    stratified = penumbra.loads(UNEVEN.replace("sampler sobol", "sampler stratified"))
    with pytest.raises(ValueError, match="needs the Sobol sampler"):
        pd.render(stratified, client, noise_target=0.1)
    # Without adaptive sampling the stratified scene gets as far as its first task.
    with pytest.raises(AssertionError, match="a task was submitted"):
        pd.render(stratified, client)


def test_the_memory_check_counts_aov_sums_and_adaptive_buffers():
    scene = penumbra.loads(UNEVEN)
    pixels = scene.width * scene.height
    # Enough for the beauty's buffers (48 bytes a pixel), short of the AOVs' or adaptive's.
    limit = pixels * 60
    client = NoSubmit()
    with pytest.raises(AssertionError, match="a task was submitted"):
        pd.render(scene, client, max_memory=limit)
    with pytest.raises(ValueError, match="max_memory"):
        pd.render(scene, client, max_memory=limit, aovs=["albedo"])
    with pytest.raises(ValueError, match="max_memory"):
        pd.render(scene, client, max_memory=limit, noise_target=0.1)


def test_stopped_pixels_take_no_more_samples(client_of):
    scene = penumbra.loads(UNEVEN)
    w, h, spp = scene.width, scene.height, scene.spp
    got = pd.render(scene, client_of(2), noise_target=0.1, aovs=["samples"], tile=8, passes=1)
    counts = got["samples"]
    assert counts.min() < spp and set(np.unique(counts) % 32) == {0}
    # Every pass of every pixel, rendered uniformly: a pixel that stopped at n samples holds
    # exactly the first n / 16 passes' sums, added in order, over n.
    sums, _ = penumbra.render_tile_sums(scene, x0=0, y0=0, x1=w, y1=h, sample_start=0, sample_end=spp, spp=spp)
    running = np.cumsum(sums, axis=0)  # sequential f64 additions, pass after pass
    index = counts // penumbra.PASS_SAMPLES - 1
    first_n = np.take_along_axis(running, index[None, :, :, None], axis=0)[0]
    want = (first_n / counts[..., None]).astype(np.float32)
    assert bits(got["beauty"]) == bits(want)


class Recorder:
    """A progress callable with a ``converged`` attribute, as ``ProgressBar`` has: records each
    call with the fraction set when it was made."""

    def __init__(self):
        self.converged = None
        self.calls: list[tuple[int, int, float | None]] = []

    def __call__(self, done: int, total: int) -> None:
        self.calls.append((done, total, self.converged))


def test_progress_reports_the_fraction_of_converged_pixels(client_of):
    import io

    scene = penumbra.loads(UNEVEN)
    settings = dict(noise_target=0.1, max_spp=96)
    counts = penumbra.render(scene, aovs=["samples"], progress=False, **settings)["samples"]
    most = settings["max_spp"]
    assert counts.min() < most and counts.max() == most, (counts.min(), counts.max())
    rec, stats = Recorder(), {}
    pd.render(scene, client_of(2), tile=8, passes=2, progress=rec, stats=stats, **settings)
    # After the decision at 32 k samples (short of the maximum), the pixels stopped are those
    # that the local render left with at most 32 k samples: the fractions in the order shown.
    period = pd.ADAPTIVE_DECISION_PASSES * penumbra.PASS_SAMPLES
    want = [0.0] + [float(np.mean(counts <= n)) for n in range(period, most, period)]
    seen = [c for _, _, c in rec.calls]
    shown = [c for i, c in enumerate(seen) if i == 0 or c != seen[i - 1]]
    assert shown[: len(want)] == [f for i, f in enumerate(want) if i == 0 or f != want[i - 1]], (shown, want)
    # The last decision, at the maximum, may stop more; every pixel short of it has stopped.
    assert stats["converged"] == shown[-1] and np.mean(counts < most) <= shown[-1] <= 1
    assert rec.calls[-1][:2] == (stats["tasks"], stats["tasks"]) and len(rec.calls) == stats["tasks"]
    # The bar draws it as `penumbra render` does.
    out = io.StringIO()
    pd.render(scene, client_of(1), tile=8, passes=2, progress=pd.ProgressBar(0, stream=out, force=True), **settings)
    assert out.getvalue().endswith(f", {100 * stats['converged']:.1f} % of pixels converged\n"), out.getvalue()[-120:]
    # Without adaptive sampling nothing is set.
    rec = Recorder()
    pd.render(scene, client_of(1), spp=32, tile=8, progress=rec)
    assert {c for _, _, c in rec.calls} == {None}


def test_tile_sums_of_inactive_pixels_stay_zero():
    scene = penumbra.loads(UNEVEN)
    tile = dict(x0=3, y0=2, x1=15, y1=11, sample_start=32, sample_end=64, spp=128)
    full, full_rays, (full_aov, _) = penumbra.render_tile_sums(scene, aovs=["albedo"], **tile)
    rng = np.random.default_rng(3)
    active = rng.random((9, 12)) < 0.5
    part, part_rays, (part_aov, _) = penumbra.render_tile_sums(scene, aovs=["albedo"], active=active, **tile)
    assert np.array_equal(part[:, active], full[:, active])
    assert np.array_equal(part_aov[:, active], full_aov[:, active])
    assert not part[:, ~active].any() and not part_aov[:, ~active].any()
    assert 0 < part_rays < full_rays
    with pytest.raises(ValueError, match=r"active must have shape \(9, 12\)"):
        penumbra.render_tile_sums(scene, active=np.ones((12, 9), bool), **tile)


def test_the_adaptive_accumulator_keeps_the_passes_in_order_and_decides():
    acc = penumbra.Accumulator(4, 3, noise_target=0.1, min_spp=32)
    assert acc.active.shape == (3, 4) and acc.active.all()
    assert penumbra.Accumulator(4, 3).active is None
    sums = np.zeros((3, 4, 3))
    with pytest.raises(ValueError, match="pass pass_start"):
        acc.add(0, 0, sums)
    with pytest.raises(ValueError, match="not the next canonical pass"):
        acc.end_pass(16, 32)
    acc.add(0, 0, sums, pass_start=0)
    acc.end_pass(0, 16)
    assert not acc.decide(), "one pass: no spread of pass means yet, no decision"
    acc.add(0, 0, sums, pass_start=16)
    acc.end_pass(16, 32)
    # Black pixels without noise: both halves' means agree, the error is 0 and all stop.
    assert acc.decide() and not acc.active.any() and acc.samples == 32
    with pytest.raises(ValueError, match="noise_target must be a relative error"):
        penumbra.Accumulator(4, 3, noise_target=1.5)


def test_python_command_line_on_dask_writes_the_local_files(clusters, tmp_path):
    import os
    import subprocess
    import sys

    scene = tmp_path / "uneven.test"
    scene.write_text(UNEVEN)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    flags = ["--aov", "depth,samples", "--noise-target", "0.1", "--max-spp", "96", "-q"]
    outs = {}
    for where, extra in [("local", []), ("dask", ["--scheduler", clusters[2].scheduler_address, "--tile", "8"])]:
        outs[where] = tmp_path / f"{where}.exr"
        cmd = [sys.executable, "-m", "penumbra", "render", str(scene), *flags, *extra, "-o", str(outs[where])]
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
        assert r.returncode == 0, r.stderr
    assert outs["dask"].read_bytes() == outs["local"].read_bytes()
