"""The internal interface between :mod:`penumbra.distributed` and the Dask tasks it submits.

Not public API. The client side takes a scene's recipe with :func:`scene_recipe` and submits
:func:`hold_recipe` once and :func:`render_tile_task` per tile and run of passes; those run on
the workers, where each process builds a scene once from its recipe and keeps it, keyed by the
scene's content hash. :func:`worker_stats` reports that cache (``penumbra.distributed``
exports it). Nothing here imports Dask.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np

from ._render import render_tile_sums
from ._scene import Scene, scene_from_recipe, scene_recipe

__all__ = ["hold_recipe", "render_tile_task", "scene_recipe", "worker_stats"]

# Per worker process: scenes by content hash (a few, least recently used evicted).
_CACHE: OrderedDict[str, Scene] = OrderedDict()
_CACHE_SIZE = 4
_LOCK = threading.Lock()
_STATS = {"builds": 0, "tasks": 0}


def hold_recipe(recipe: tuple) -> tuple:
    """The task that holds a scene's recipe in the cluster (recomputed if its worker dies)."""
    return recipe


def _worker_scene(key: str, recipe: tuple) -> Scene:
    """The scene for ``key`` in this process, built from ``recipe`` on first use."""
    with _LOCK:
        scene = _CACHE.get(key)
        if scene is not None:
            _CACHE.move_to_end(key)
            return scene
        # Built under the lock: concurrent tasks of one worker wait for one build.
        scene = scene_from_recipe(recipe)
        _STATS["builds"] += 1
        _CACHE[key] = scene
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
        return scene


def render_tile_task(
    key: str,
    recipe: tuple,
    *,
    x0: int,
    y0: int,
    x1: int,
    y1: int,
    sample_start: int,
    sample_end: int,
    spp: int,
    seed: int,
    threads: int | None,
    aovs: list[str] | None = None,
    active: np.ndarray | None = None,
) -> tuple[np.ndarray, int] | tuple[np.ndarray, int, tuple[np.ndarray, np.ndarray | None]]:
    """One Dask task: :func:`penumbra.render_tile_sums` of the scene with content hash ``key``
    (built from ``recipe`` if this process does not hold it yet), of the tile's pixels marked
    in ``active`` only (adaptive sampling; ``None``: all): ``(sums, rays)``, or with ``aovs``
    ``(sums, rays, (aov_values, ids))``."""
    scene = _worker_scene(key, recipe)
    out = render_tile_sums(
        scene,
        x0=x0,
        y0=y0,
        x1=x1,
        y1=y1,
        sample_start=sample_start,
        sample_end=sample_end,
        spp=spp,
        seed=seed,
        threads=threads,
        aovs=aovs,
        active=active,
    )
    with _LOCK:
        _STATS["tasks"] += 1
    return out


def worker_stats() -> dict:
    """This process's scene builds, tasks run and cached scene hashes (run it on the workers
    with ``client.run(penumbra.distributed.worker_stats)``)."""
    with _LOCK:
        return {"builds": _STATS["builds"], "tasks": _STATS["tasks"], "cached": list(_CACHE)}
