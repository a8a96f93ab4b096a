"""The shape of the Python API: keyword-only arguments, the builder's return convention, what a
pickled scene refers to, and the internal interface of the distributed tasks."""

from __future__ import annotations

import importlib
import inspect
import pickle

import numpy as np
import pytest

import penumbra
import penumbra.distributed as pd
from helpers import spheres_text
from penumbra import _tasks

# The builder methods that create something later calls refer to, and return its index.
BUILDER_METHODS_RETURNING_AN_INDEX = {"material", "add_mesh", "mesh", "texture", "checkerboard"}


def bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def test_every_public_name_is_there_and_documented_as_penumbra():
    for name in penumbra.__all__:
        assert hasattr(penumbra, name), name
    for obj in (penumbra.Scene, penumbra.SceneBuilder, penumbra.load, penumbra.render, penumbra.render_tile_sums):
        assert obj.__module__ == "penumbra"
        assert inspect.getdoc(obj)


def test_render_tile_sums_takes_everything_after_the_scene_by_keyword():
    scene = penumbra.loads(spheres_text(width=8, height=8, spp=16))
    with pytest.raises(TypeError):
        penumbra.render_tile_sums(scene, 0, 0, 8, 8, 0, 16, 16)
    sums, rays = penumbra.render_tile_sums(scene, x0=0, y0=0, x1=8, y1=4, sample_start=0, sample_end=16, spp=16)
    assert sums.shape == (1, 4, 8, 3) and rays > 0


@pytest.mark.parametrize(
    "function, positional",
    [
        (penumbra.render, ["scene"]),
        (penumbra.render_tile_sums, ["scene"]),
        (penumbra.load, ["path"]),
        (penumbra.loads, ["text"]),
        (penumbra.save_png, ["image", "path"]),
        (pd.render, ["scene", "client"]),
    ],
)
def test_only_the_leading_arguments_are_positional(function, positional):
    params = inspect.signature(function).parameters.values()
    assert [p.name for p in params if p.kind is not inspect.Parameter.KEYWORD_ONLY] == positional


def test_positional_options_are_refused(tmp_path):
    scene = penumbra.loads(spheres_text(width=8, height=8, spp=16))
    with pytest.raises(TypeError):
        penumbra.render(scene, 4)
    with pytest.raises(TypeError):
        penumbra.loads(spheres_text(), "scene.test")
    with pytest.raises(TypeError):
        penumbra.save_png(np.zeros((2, 2, 3)), tmp_path / "x.png", 2.2)
    assert not (tmp_path / "x.png").exists()


def test_builder_methods_follow_one_return_convention():
    # Creators return an index, the rest return the builder, build returns the scene: by the
    # annotations (so that a new method is held to the rule) and by what the calls return.
    for name, method in inspect.getmembers(penumbra.SceneBuilder, inspect.isfunction):
        if name.startswith("_"):
            continue
        want = "int" if name in BUILDER_METHODS_RETURNING_AN_INDEX else "Scene" if name == "build" else "SceneBuilder"
        assert inspect.signature(method).return_annotation == want, name

    b = penumbra.SceneBuilder()
    chained = b.size(16, 12).camera(eye=(0, 0, 5), at=(0, 0, 0), up=(0, 1, 0), fovy=45).settings(spp=1)
    assert chained is b
    assert b.point_light((1, 2, 3)).directional_light((0, 1, 1)).quad_light((0, 2, 0), (1, 0, 0), (0, 0, 1)) is b
    assert b.spot_light((0, 3, 0), (0, -1, 0), inner_degrees=10, outer_degrees=30) is b
    red, green = b.material(diffuse=(0.8, 0.1, 0.1)), b.material(diffuse=(0.1, 0.8, 0.1))
    assert isinstance(red, int) and isinstance(green, int) and red != green
    assert b.sphere((0, 0, 0), 1.0, material=red) is b
    check = b.checkerboard(0.2, 0.8)
    assert isinstance(check, int) and isinstance(b.material(diffuse_map=check), int)
    assert b.environment(color=0.1).triangle([[0, 0, -1], [1, 0, -1], [0, 1, -1]], material=red) is b
    triangle = (np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], np.float32), np.array([[0, 1, 2]]))
    stored = b.add_mesh(*triangle)
    placed = b.mesh(*triangle, material=green)
    assert isinstance(stored, int) and isinstance(placed, int) and stored != placed
    # The indices the creators returned are what later calls take.
    assert b.instance(stored, material=green).instance(placed, material=red, transform=np.eye(4)) is b
    scene = b.build()
    assert isinstance(scene, penumbra.Scene)
    info = scene.info()
    assert info["materials"] == 3 and info["spheres"] == 1 and info["textures"] == 1
    # `placed` is placed twice (two instances); `stored`, placed once, is merged into the
    # world-space triangles when the scene is built.
    assert info["instances"] == 2 and info["merged_meshes"] == 1


@pytest.mark.parametrize("made_by", ["text", "builder"])
def test_a_pickled_scene_refers_to_an_importable_function(made_by):
    if made_by == "text":
        scene = penumbra.loads(spheres_text(width=8, height=8))
    else:
        b = penumbra.SceneBuilder().size(8, 8).camera(eye=(0, 0, 4), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
        b.sphere((0, 0, 0), 1.0, material=b.material(diffuse=0.5))
        scene = b.point_light((1, 1, 4)).build()
    rebuild, args = scene.__reduce__()
    assert getattr(importlib.import_module(rebuild.__module__), rebuild.__qualname__) is rebuild
    again = pickle.loads(pickle.dumps(scene))
    assert again.content_hash == scene.content_hash
    assert bits(penumbra.render(again, progress=False)) == bits(penumbra.render(scene, progress=False))


def test_a_task_builds_its_scene_once_per_process_and_returns_the_tile_sums():
    # The worker side of a distributed render, run in this process (no Dask).
    scene = penumbra.loads(spheres_text(width=20, height=12, spp=32, seed=23))
    recipe = pickle.loads(pickle.dumps(_tasks.scene_recipe(scene)))
    assert _tasks.hold_recipe(recipe) is recipe
    tile = dict(x0=4, y0=2, x1=20, y1=12, sample_start=16, sample_end=32, spp=32, seed=3, threads=1)
    before = _tasks.worker_stats()
    first = _tasks.render_tile_task(scene.content_hash, recipe, **tile)
    second = _tasks.render_tile_task(scene.content_hash, recipe, **tile)
    after = _tasks.worker_stats()
    assert after["builds"] - before["builds"] == (0 if scene.content_hash in before["cached"] else 1)
    assert after["tasks"] - before["tasks"] == 2
    assert scene.content_hash in after["cached"]
    want, want_rays = penumbra.render_tile_sums(scene, **tile)
    for sums, rays in (first, second):
        assert bits(sums) == bits(want) and rays == want_rays
    assert pd.worker_stats is _tasks.worker_stats
