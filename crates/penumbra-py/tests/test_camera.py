"""The orthographic camera from the Python builder: the image of the `.test` command, sizes
that do not change with distance, and bad parameters refused with the reason."""

from __future__ import annotations

import math

import numpy as np
import pytest

import penumbra

RADIUS = 0.8


def sphere_scene(distance: float) -> penumbra.Scene:
    """An emissive sphere at the origin, seen by a 32 x 24 orthographic view 3 units high from
    `distance` along +z (the Whitted ray tracer, one sample at each pixel centre)."""
    b = penumbra.SceneBuilder()
    b.size(32, 24).settings(spp=1, integrator="raytracer")
    b.orthographic_camera(eye=(0, 0, distance), at=(0, 0, 0), up=(0, 1, 0), height=3.0)
    b.sphere((0, 0, 0), RADIUS, material=b.material(emission=1.0))
    return b.build()


def bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def test_the_builder_renders_as_the_orthocamera_command_does():
    text = f"size 32 24\nintegrator raytracer\northocamera 0 0 5 0 0 0 0 1 0 3\nemission 1 1 1\nsphere 0 0 0 {RADIUS}\n"
    scene = sphere_scene(5.0)
    assert scene.info()["camera"] == "orthographic"
    assert bits(penumbra.render(scene, progress=False)) == bits(penumbra.render(penumbra.loads(text), progress=False))


def test_a_sphere_covers_the_same_pixels_at_any_distance():
    covered = [int((penumbra.render(sphere_scene(d), progress=False).max(axis=2) > 0).sum()) for d in (2.0, 50.0)]
    assert covered[0] == covered[1]
    # pi r^2 over the pixel's area (3 / 24 units a side), within the pixels along the edge.
    pixel = 3.0 / 24
    area = math.pi * (RADIUS / pixel) ** 2
    assert abs(covered[0] - area) < 2 * math.pi * RADIUS / pixel


@pytest.mark.parametrize(
    "eye, at, up, height, message",
    [
        ((0, 0, 1), (0, 0, 1), (0, 1, 0), 2.0, "look-from and look-at are the same point"),
        ((0, 1, 0), (0, 0, 0), (0, 1, 0), 2.0, "up vector is zero or parallel"),
        ((0, 0, 1), (0, 0, 0), (0, 1, 0), 0.0, "view height must be a positive finite number"),
        ((0, 0, 1), (0, 0, 0), (0, 1, 0), math.inf, "view height must be a positive finite number"),
    ],
)
def test_bad_orthographic_cameras_are_refused_with_the_reason(eye, at, up, height, message):
    with pytest.raises(penumbra.SceneError, match=message):
        penumbra.SceneBuilder().orthographic_camera(eye, at, up, height)


def test_a_thin_lens_is_refused_with_an_orthographic_camera():
    b = penumbra.SceneBuilder().size(8, 8).orthographic_camera((0, 0, 4), (0, 0, 0), (0, 1, 0), 2.0)
    b.settings(lens=(0.1, 4.0))
    with pytest.raises(penumbra.SceneError, match="thin lens cannot be used with an orthographic camera"):
        b.build()
