"""Rendering on a Dask cluster (``dask.distributed``), bit-identical to :func:`penumbra.render`.

The image is split into tiles, and the samples into chunks of whole canonical passes
(:func:`penumbra.passes`); each (tile, chunk) is a Dask task that returns the per-pass sums of
its pixels. The client adds them with :class:`penumbra.Accumulator`, per pixel in pass order,
exactly as the local renderer does, so the image is the same bit for bit. A worker process
builds each scene once and keeps it, keyed by the scene's content hash.

If a worker dies, Dask reruns its tasks elsewhere (and recomputes results it held that the
client had not fetched yet); the image still completes, identical.

Example::

    from dask.distributed import Client
    import penumbra, penumbra.distributed

    client = Client("tcp://scheduler-host:8786")
    scene = penumbra.load("scene.test")
    image = penumbra.distributed.render(scene, client, spp=256)

Workers need ``penumbra`` installed, and the mesh files a scene names at the same absolute
paths (a shared file system): the scene text travels with the tasks, the meshes do not.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from . import Accumulator, Scene, _penumbra, _tasks
from . import passes as canonical_passes
from ._render import aov_names, memory_limit
from ._scene import native_scene
from ._tasks import worker_stats

__all__ = ["Task", "plan", "render", "worker_stats", "ProgressBar"]


class Task(NamedTuple):
    """One unit of work: a tile and a run of whole canonical passes."""

    tile: int
    x0: int
    y0: int
    x1: int
    y1: int
    first_pass: int
    sample_start: int
    sample_end: int


def plan(width: int, height: int, spp: int, tile: int = 64, passes: int = 4) -> list[Task]:
    """The tasks of a render: tiles of ``tile`` pixels in row-major order, each cut into runs
    of ``passes`` canonical passes."""
    if tile < 1 or passes < 1:
        raise ValueError("tile and passes must be at least 1")
    ps = canonical_passes(spp)
    out = []
    k = 0
    for y0 in range(0, height, tile):
        for x0 in range(0, width, tile):
            x1, y1 = min(x0 + tile, width), min(y0 + tile, height)
            for p in range(0, len(ps), passes):
                q = min(p + passes, len(ps)) - 1
                out.append(Task(k, x0, y0, x1, y1, p, ps[p][0], ps[q][1]))
            k += 1
    return out


class ProgressBar:
    """A one-line progress bar with ETA on a stream (drawn only when it is a terminal, unless
    ``force``)."""

    def __init__(self, total: int, stream: Any = None, force: bool = False, label: str = "tasks"):
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = force or (hasattr(self.stream, "isatty") and self.stream.isatty())
        self.label = label
        self.start = time.monotonic()
        self.last = 0.0

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if done < total and now - self.last < 0.1:
            return
        self.last = now
        frac = done / total if total else 1.0
        elapsed = now - self.start
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        width = 30
        fill = int(round(frac * width))
        self.stream.write(
            f"\r[{'#' * fill}{'.' * (width - fill)}] {100 * frac:5.1f}% {done}/{total} {self.label}"
            f"  {elapsed:6.1f} s  ETA {eta:6.1f} s"
        )
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def render(
    scene: Scene,
    client: Any,
    *,
    spp: int | None = None,
    seed: int = 0,
    tile: int = 64,
    passes: int = 4,
    progress: bool | Callable[[int, int], None] = False,
    threads: int | None = None,
    stats: dict | None = None,
    max_memory: int | None = _penumbra.DEFAULT_MAX_MEMORY,
    aovs: list[str] | None = None,
) -> np.ndarray | dict[str, np.ndarray]:
    """Renders ``scene`` on the Dask cluster of ``client``: float32 (height, width, 3), equal
    bit for bit to ``penumbra.render(scene, spp=spp, seed=seed)``; with ``aovs``, the dict of
    the beauty and the AOVs that ``penumbra.render(..., aovs=aovs)`` returns, bit for bit too
    (each task returns its passes' AOV sums beside the beauty's, added in the same order).

    ``tile`` is the tile edge in pixels; ``passes`` the canonical passes (of
    :data:`penumbra.PASS_SAMPLES` samples) per task. ``progress`` is true for a progress bar on
    stderr, or a callable ``progress(done, total)`` counting tasks. ``threads`` limits each
    task's threads (default: all cores of the worker's machine, or ``RAYON_NUM_THREADS``).
    ``stats``, if given, receives ``tasks``, ``rays`` and ``seconds``. An image too large for
    ``max_memory`` is refused with ``ValueError`` before any task is sent, as by
    :func:`penumbra.render`.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"expected a penumbra.Scene, got {type(scene).__name__}")
    spp = scene.spp if spp is None else int(spp)
    if spp < 1:
        raise ValueError("spp must be at least 1")
    seed = int(seed)
    names = None if aovs is None else aov_names(aovs)
    _penumbra.check_image_memory(native_scene(scene), memory_limit(max_memory))
    ps = canonical_passes(spp)
    tasks = plan(scene.width, scene.height, spp, int(tile), int(passes))
    key = scene.content_hash
    start = time.monotonic()
    bar: Callable[[int, int], None] | None
    if callable(progress):
        bar = progress
    elif progress:
        bar = ProgressBar(len(tasks))
    else:
        bar = None

    from distributed import as_completed

    recipe = client.submit(_tasks.hold_recipe, _tasks.scene_recipe(scene), key=f"penumbra-scene-{key}", pure=False)
    futures = {}
    # The AOVs asked for are part of each task's key: their results differ.
    render_key = f"{key[:16]}-{spp}-{seed}-{'' if names is None else ','.join(names)}"
    for t in tasks:
        name = f"penumbra-tile-{render_key}-{t.x0}-{t.y0}-{t.x1}-{t.y1}-{t.sample_start}-{t.sample_end}"
        f = client.submit(
            _tasks.render_tile_task,
            key,
            recipe,
            x0=t.x0,
            y0=t.y0,
            x1=t.x1,
            y1=t.y1,
            sample_start=t.sample_start,
            sample_end=t.sample_end,
            spp=spp,
            seed=seed,
            threads=threads,
            aovs=names,
            key=name,
            pure=False,
        )
        futures[f.key] = (f, t)

    acc = Accumulator(scene.width, scene.height, aovs=names)
    # Per tile: the next pass to add, and chunks (a task's result) that arrived ahead of it.
    next_pass: dict[int, int] = {}
    pending: dict[int, dict[int, tuple]] = {}
    rays = 0
    done = 0
    try:
        for fut, result in as_completed([f for f, _ in futures.values()], with_results=True):
            _, t = futures.pop(fut.key)
            fut.release()
            rays += int(result[1])
            pending.setdefault(t.tile, {})[t.first_pass] = result
            n = next_pass.get(t.tile, 0)
            ready = pending[t.tile]
            while n in ready:
                chunk, _, *aov = ready.pop(n)
                for k in range(chunk.shape[0]):
                    if aov:
                        values, ids = aov[0]
                        acc.add(t.x0, t.y0, chunk[k], aov_values=values[k], ids=ids if k == 0 else None)
                    else:
                        acc.add(t.x0, t.y0, chunk[k])
                n += chunk.shape[0]
            next_pass[t.tile] = n
            done += 1
            if bar is not None:
                bar(done, len(tasks))
    finally:
        if futures:
            client.cancel([f for f, _ in futures.values()])
        recipe.release()
    if any(pending.values()) or any(n != len(ps) for n in next_pass.values()):
        raise RuntimeError("internal error: some passes of some tiles were not added")
    acc.samples = spp
    if stats is not None:
        stats.update(tasks=len(tasks), rays=rays, seconds=time.monotonic() - start)
    return acc.image() if names is None else acc.aovs()
