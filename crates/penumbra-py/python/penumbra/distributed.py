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

__all__ = ["ADAPTIVE_DECISION_PASSES", "Task", "plan", "render", "worker_stats", "ProgressBar"]

#: Canonical passes between two decisions of adaptive sampling: a round of tasks.
ADAPTIVE_DECISION_PASSES: int = _penumbra.ADAPTIVE_DECISION_PASSES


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
    return _round_tasks(_tiles(width, height, tile), canonical_passes(spp), 0, None, passes)


def _tiles(width: int, height: int, tile: int) -> list[tuple[int, int, int, int]]:
    """The tiles (x0, y0, x1, y1) of ``tile`` pixels covering the image, in row-major order."""
    if tile < 1:
        raise ValueError("tile and passes must be at least 1")
    return [
        (x0, y0, min(x0 + tile, width), min(y0 + tile, height))
        for y0 in range(0, height, tile)
        for x0 in range(0, width, tile)
    ]


def _round_tasks(
    tiles: list[tuple[int, int, int, int]],
    ps: list[tuple[int, int]],
    lo: int,
    hi: int | None,
    passes: int,
) -> list[Task]:
    """The tasks of the canonical passes ``ps[lo:hi]`` of every tile: runs of ``passes``."""
    if passes < 1:
        raise ValueError("tile and passes must be at least 1")
    hi = len(ps) if hi is None else hi
    out = []
    for k, (x0, y0, x1, y1) in enumerate(tiles):
        for p in range(lo, hi, passes):
            q = min(p + passes, hi) - 1
            out.append(Task(k, x0, y0, x1, y1, p, ps[p][0], ps[q][1]))
    return out


class ProgressBar:
    """A one-line progress bar with ETA on a stream (drawn only when it is a terminal, unless
    ``force``). With adaptive sampling :func:`render` also sets :attr:`converged`, and the line
    shows it as ``penumbra render`` does: the fraction of pixels that have stopped."""

    def __init__(self, total: int, stream: Any = None, force: bool = False, label: str = "tasks"):
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = force or (hasattr(self.stream, "isatty") and self.stream.isatty())
        self.label = label
        self.start = time.monotonic()
        self.last = 0.0
        #: The fraction of pixels converged (adaptive sampling; ``None``: not shown).
        self.converged: float | None = None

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
        pixels = "" if self.converged is None else f", {100 * self.converged:.1f} % of pixels converged"
        self.stream.write(
            f"\r[{'#' * fill}{'.' * (width - fill)}] {100 * frac:5.1f}% {done}/{total} {self.label}"
            f"  {elapsed:6.1f} s  ETA {eta:6.1f} s{pixels}"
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
    noise_target: float | None = None,
    min_spp: int | None = None,
    max_spp: int | None = None,
) -> np.ndarray | dict[str, np.ndarray]:
    """Renders ``scene`` on the Dask cluster of ``client``: float32 (height, width, 3), equal
    bit for bit to ``penumbra.render(scene, spp=spp, seed=seed)``; with ``aovs``, the dict of
    the beauty and the AOVs that ``penumbra.render(..., aovs=aovs)`` returns, bit for bit too
    (each task returns its passes' AOV sums beside the beauty's, added in the same order).

    ``noise_target``, ``min_spp`` and ``max_spp`` sample adaptively, as
    :func:`penumbra.render` does (docs/adaptive.md), with the same bits: the render goes in
    rounds of :data:`ADAPTIVE_DECISION_PASSES` canonical passes; after each, the client adds
    the round's sums, takes the library's decision (:meth:`penumbra.Accumulator.decide`) and
    sends the next round's tasks with the pixels still active (tiles with none get no task).
    Each round waits for its slowest task: a barrier every 32 samples.

    ``tile`` is the tile edge in pixels; ``passes`` the canonical passes (of
    :data:`penumbra.PASS_SAMPLES` samples) per task (at most a round's with adaptive
    sampling). ``progress`` is true for a progress bar on stderr, or a callable
    ``progress(done, total)`` counting tasks (with adaptive sampling ``total`` is an estimate,
    revised each round as pixels stop). With adaptive sampling the bar also shows the fraction
    of pixels converged, updated after each round's decision; a callable that has a
    ``converged`` attribute (a :class:`ProgressBar` of one's own, say) gets it set to that
    fraction before it is called. ``threads`` limits each task's threads (default: all cores
    of the worker's machine, or ``RAYON_NUM_THREADS``). ``stats``, if given, receives
    ``tasks``, ``rays``, ``seconds``, ``rounds`` and, with adaptive sampling, ``converged``
    (the final fraction). An image too large for ``max_memory`` (the
    client's sums, AOV sums and adaptive buffers), bad adaptive settings or a stratified
    sampler with ``noise_target`` are refused with ``ValueError`` before any task is sent, as
    by :func:`penumbra.render`.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"expected a penumbra.Scene, got {type(scene).__name__}")
    if spp is not None and int(spp) < 1:
        raise ValueError("spp must be at least 1")
    seed = int(seed)
    names = None if aovs is None else aov_names(aovs)
    native = native_scene(scene)
    spp, noise_target, min_spp = _penumbra.adaptive_settings(
        native,
        None if spp is None else int(spp),
        None if noise_target is None else float(noise_target),
        min_spp,
        max_spp,
    )
    adaptive = noise_target is not None
    _penumbra.check_image_memory(native, memory_limit(max_memory), names, adaptive)
    tile, passes = int(tile), int(passes)
    if tile < 1 or passes < 1:
        raise ValueError("tile and passes must be at least 1")
    ps = canonical_passes(spp)
    tiles = _tiles(scene.width, scene.height, tile)
    # Without adaptive sampling one round holds every pass: nothing to wait for between them.
    step = ADAPTIVE_DECISION_PASSES if adaptive else len(ps)
    rounds = [(lo, min(lo + step, len(ps))) for lo in range(0, len(ps), step)]
    key = scene.content_hash
    start = time.monotonic()
    bar: Callable[[int, int], None] | None
    if callable(progress):
        bar = progress
    elif progress:
        bar = ProgressBar(0)
    else:
        bar = None
    # Where the fraction of converged pixels goes: a bar (or any callable) with the attribute.
    shows_converged = adaptive and bar is not None and hasattr(bar, "converged")
    if shows_converged:
        bar.converged = 0.0  # type: ignore[union-attr]
    acc = Accumulator(scene.width, scene.height, aovs=names, noise_target=noise_target, min_spp=min_spp)
    # The AOVs and adaptive settings are part of each task's key: their results differ.
    render_key = (
        f"{key[:16]}-{spp}-{seed}-{'' if names is None else ','.join(names)}"
        f"{'' if not adaptive else f'-adaptive-{noise_target!r}-{min_spp}'}"
    )

    from distributed import as_completed

    recipe = client.submit(_tasks.hold_recipe, _tasks.scene_recipe(scene), key=f"penumbra-scene-{key}", pure=False)
    rays = 0
    done = 0
    rounds_run = 0
    try:
        for r, (lo, hi) in enumerate(rounds):
            active = acc.active
            if active is not None and not active.any():
                # Every pixel stopped before the last round: the estimate of what was left ends.
                if bar is not None:
                    bar(done, done)
                break
            tasks = _round_tasks(tiles, ps, lo, hi, passes)
            masks: dict[int, np.ndarray | None] = {}
            if active is not None:
                for x0, y0, x1, y1 in tiles:
                    m = active[y0:y1, x0:x1]
                    masks[x0, y0] = None if m.all() else np.ascontiguousarray(m)
                tasks = [t for t in tasks if masks[t.x0, t.y0] is None or masks[t.x0, t.y0].any()]
            # What is left to do, as far as this round can tell: its tasks, in every round to come.
            total = done + len(tasks) * (len(rounds) - r)
            futures = {}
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
                    active=masks.get((t.x0, t.y0)),
                    key=name,
                    pure=False,
                )
                futures[f.key] = (f, t)
            got, added = _gather(client, as_completed, futures, acc, ps, lo, bar, done, total)
            rays += got
            done += len(tasks)
            if any(n != hi for n in added.values()):
                raise RuntimeError("internal error: some passes of some tiles were not added")
            for p in range(lo, hi):
                acc.end_pass(*ps[p])
            acc.decide()
            rounds_run += 1
            if bar is not None:
                # The round's last task is reported here, after the decision, so that the
                # fraction shown is the one the next round starts from (the last: the final).
                if shows_converged:
                    bar.converged = _converged(acc)  # type: ignore[union-attr]
                bar(done, max(total, done))
    finally:
        recipe.release()
    if stats is not None:
        stats.update(tasks=done, rays=rays, seconds=time.monotonic() - start, rounds=rounds_run)
        if adaptive:
            stats["converged"] = _converged(acc)
    return acc.image() if names is None else acc.aovs()


def _converged(acc: Accumulator) -> float:
    """The fraction of pixels that have stopped (adaptive sampling)."""
    active = acc.active
    return 0.0 if active is None else float(1.0 - active.mean())


def _gather(
    client: Any,
    as_completed: Any,
    futures: dict,
    acc: Accumulator,
    ps: list[tuple[int, int]],
    lo: int,
    bar: Callable[[int, int], None] | None,
    done: int,
    total: int,
) -> tuple[int, dict[int, int]]:
    """Adds the results of one round's ``futures`` (key: (future, task)) as they arrive, per
    tile in pass order from pass ``lo``, reporting each but the last to ``bar``; returns the
    rays traced and, per tile, the next pass to add (every tile's should then be the round's
    end). Cancels what is left on an error."""
    # Per tile: the next pass to add, and runs (a task's result) that arrived ahead of it.
    next_pass: dict[int, int] = {}
    pending: dict[int, dict[int, tuple]] = {}
    rays = 0
    try:
        for fut, result in as_completed([f for f, _ in futures.values()], with_results=True):
            _, t = futures.pop(fut.key)
            fut.release()
            rays += int(result[1])
            pending.setdefault(t.tile, {})[t.first_pass] = result
            n = next_pass.get(t.tile, lo)
            ready = pending[t.tile]
            while n in ready:
                chunk, _, *aov = ready.pop(n)
                for k in range(chunk.shape[0]):
                    start = ps[n + k][0]
                    if aov:
                        values, ids = aov[0]
                        ids = ids if k == 0 else None
                        acc.add(t.x0, t.y0, chunk[k], aov_values=values[k], ids=ids, pass_start=start)
                    else:
                        acc.add(t.x0, t.y0, chunk[k], pass_start=start)
                n += chunk.shape[0]
            next_pass[t.tile] = n
            done += 1
            if bar is not None and futures:
                bar(done, max(total, done))
    finally:
        if futures:
            client.cancel([f for f, _ in futures.values()])
    if any(pending.values()):
        raise RuntimeError("internal error: some passes of some tiles were not added")
    return rays, next_pass
