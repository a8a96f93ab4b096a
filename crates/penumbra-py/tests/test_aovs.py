"""AOVs from Python: render(aovs=...) returns named arrays (beauty included) whose values
match closed forms, the same bits as without AOVs for the beauty and for any thread count; bad
names are refused before rendering. On Dask: test_distributed.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

import penumbra

# Shared with test_distributed.py.
ALL = ["albedo", "normal", "depth", "position", "object", "material", "primitive", "samples", "variance"]

SPHERE = """size 24 18
camera 0 0 4 0 0 0 0 1 0 40
integrator pathtracer
spp 1
maxdepth 2
diffuse 0.3 0.6 0.9
sphere 0 0 0 1.2
"""

LIT = """size 20 14
camera 0 0 4 0 0 0 0 1 0 40
integrator pathtracer
nexteventestimation mis
spp 40
maxdepth 3
diffuse 0.7 0.6 0.5
sphere 0 0 0 1
transmission 0.9 0.9 0.9
sphere 1.1 0.6 1 0.4
transmission 0 0 0
diffuse 0 0 0
emission 5 5 5
sphere 1 2 1 0.5
"""


def bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def test_names_shapes_and_types():
    out = penumbra.render(penumbra.loads(LIT), aovs=ALL, progress=False)
    assert sorted(out) == sorted(ALL + ["beauty"])
    h, w = 14, 20
    for name in ["beauty", "albedo", "normal", "position", "variance"]:
        assert out[name].shape == (h, w, 3) and out[name].dtype == np.float32, name
    assert out["depth"].shape == (h, w) and out["depth"].dtype == np.float32
    for name in ["object", "material", "primitive", "samples"]:
        assert out[name].shape == (h, w) and out[name].dtype == np.uint32, name
    assert (out["samples"] == 40).all()
    # Without aovs: the image as before, the beauty's very bits.
    plain = penumbra.render(penumbra.loads(LIT), progress=False)
    assert isinstance(plain, np.ndarray) and bits(plain) == bits(out["beauty"])


def test_sphere_depth_normal_albedo_are_the_closed_forms():
    out = penumbra.render(penumbra.loads(SPHERE), aovs=["depth", "normal", "albedo", "object"], progress=False)
    t = math.tan(math.radians(40) / 2)
    h, w = 18, 24
    hits = 0
    for y in range(h):
        for x in range(w):
            d = np.array([(2 * (x + 0.5) / w - 1) * t * w / h, (1 - 2 * (y + 0.5) / h) * t, -1.0])
            d /= np.linalg.norm(d)
            o = np.array([0.0, 0.0, 4.0])
            b, c = o @ d, o @ o - 1.2**2
            disc = b * b - c
            if abs(disc) < 1e-3:
                continue
            if disc < 0:
                assert out["depth"][y, x] == np.inf and out["object"][y, x] == 2**32 - 1
                assert (out["normal"][y, x] == 0).all() and (out["albedo"][y, x] == 0).all()
                continue
            depth = -b - math.sqrt(disc)
            assert out["depth"][y, x] == pytest.approx(depth, rel=1e-4)
            np.testing.assert_allclose(out["normal"][y, x], (o + depth * d) / 1.2, atol=2e-3)
            np.testing.assert_array_equal(out["albedo"][y, x], np.float32([0.3, 0.6, 0.9]))
            assert out["object"][y, x] == 0
            hits += 1
    assert hits > 50


def test_the_same_bits_for_any_thread_count():
    scene = penumbra.loads(LIT)
    a = penumbra.render(scene, aovs=ALL, threads=1, progress=False)
    b = penumbra.render(scene, aovs=ALL, threads=3, progress=False)
    for name in a:
        assert bits(a[name]) == bits(b[name]), name


def test_bad_names_are_refused_before_rendering():
    scene = penumbra.loads(SPHERE)
    with pytest.raises(ValueError, match=r"unknown AOV `colour` \(known: albedo, normal"):
        penumbra.render(scene, aovs=["albedo", "colour"], progress=False)
    with pytest.raises(TypeError, match="sequence of names"):
        penumbra.render(scene, aovs="albedo", progress=False)
