"""penumbra: a ray tracer, from Python.

Load or build a scene, render it to a numpy array, save it::

    import penumbra
    scene = penumbra.load("scenes/classic.test")
    image = penumbra.render(scene, spp=16)          # float32 (height, width, 3), linear
    penumbra.save_png(image, "classic.png", gamma=scene.gamma)

Ray queries against a triangle mesh, in the style of embreex and trimesh::

    mesh = penumbra.TriangleMesh(vertices, faces)
    hits = mesh.intersect(origins, directions)      # hits.t, hits.prim, hits.uv, hits.normal
    blocked = mesh.occluded(origins, directions)    # bool (N,)

Denoising with Intel Open Image Denoise 2 (``pip install .[denoise]``)::

    clean = penumbra.denoise(image, albedo=albedo, normal=normal)

Rendering on a Dask cluster, bit-identical to the local render: :mod:`penumbra.distributed`.
"""

from __future__ import annotations

from typing import Any

# The API is defined by concern in private modules (scenes and their recipes, the builder,
# rendering, image files) and the extension; this module only gathers it.
from ._builder import SceneBuilder
from ._denoise import denoise
from ._image import save_exr, save_png
from ._penumbra import (
    DEFAULT_MAX_MEMORY,
    PASS_SAMPLES,
    Accumulator,
    Hits,
    SceneError,
    TriangleMesh,
    __version__,
)
from ._render import passes, render, render_tile_sums
from ._scene import Scene, SceneWarning, load, loads
from ._view import Viewer, view

__all__ = [
    "DEFAULT_MAX_MEMORY",
    "PASS_SAMPLES",
    "Accumulator",
    "Hits",
    "Scene",
    "SceneBuilder",
    "SceneError",
    "SceneWarning",
    "TriangleMesh",
    "Viewer",
    "denoise",
    "load",
    "loads",
    "passes",
    "render",
    "render_tile_sums",
    "save_exr",
    "save_png",
    "view",
    "__version__",
]

# The Python-defined API is documented (help, repr, tracebacks) under the name it is used by,
# `penumbra.X`, not the private module that defines it.
for _public in (
    Scene,
    SceneBuilder,
    SceneWarning,
    denoise,
    load,
    loads,
    passes,
    render,
    render_tile_sums,
    save_exr,
    save_png,
    Viewer,
    view,
):
    _public.__module__ = __name__
del _public


def __getattr__(name: str) -> Any:
    # `penumbra.distributed` imports dask: loaded on first use only.
    if name == "distributed":
        import importlib

        return importlib.import_module(".distributed", __name__)
    raise AttributeError(f"module 'penumbra' has no attribute {name!r}")
