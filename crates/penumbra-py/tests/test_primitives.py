"""Cylinders, cones, boxes, disks, partial spheres and polygons from the Python builder: the same
image as the `.test` commands, counts in `info`, and bad arguments refused with the reason."""

from __future__ import annotations

import numpy as np
import pytest

import penumbra

TEXT = """size 24 18
spp 4
integrator pathtracer
camera 0 2 8 0 0.5 0 0 1 0 45
diffuse 0.8 0.2 0.2
cylinder -2 0 0 0.6 1.5
cone 0 0 0 0.7 1.8 open
pushTransform
translate 2 0.5 0
scale 1 0.5 0.8
box -0.5 -1 -0.5 0.5 1 0.5
popTransform
emission 2 2 2
disk 0 3 0 0 -1 0 1
vertex -1 0 2
vertex 1 0 2
vertex 1 1 2
vertex 0 0.5 2
vertex -1 1 2
polygon 0 1 2 3 4
"""


def bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def built() -> penumbra.Scene:
    b = penumbra.SceneBuilder()
    b.size(24, 18)
    b.settings(spp=4, integrator="pathtracer")
    b.camera(eye=(0, 2, 8), at=(0, 0.5, 0), up=(0, 1, 0), fovy=45)
    red = b.material(diffuse=(0.8, 0.2, 0.2))
    b.cylinder((-2, 0, 0), 0.6, 1.5, material=red)
    b.cone((0, 0, 0), 0.7, 1.8, material=red, open=True)
    m = np.diag([1.0, 0.5, 0.8, 1.0])
    m[:3, 3] = (2, 0.5, 0)
    b.box((-0.5, -1, -0.5), (0.5, 1, 0.5), material=red, transform=m)
    light = b.material(diffuse=(0.8, 0.2, 0.2), emission=2.0)
    b.disk((0, 3, 0), (0, -1, 0), 1.0, material=light)
    b.polygon([(-1, 0, 2), (1, 0, 2), (1, 1, 2), (0, 0.5, 2), (-1, 1, 2)], material=light)
    return b.build()


def test_builder_primitives_render_as_the_commands_do():
    want = penumbra.render(penumbra.loads(TEXT), progress=False)
    scene = built()
    info = scene.info()
    assert (info["cylinders"], info["cones"], info["boxes"], info["disks"], info["polygons"]) == (1, 1, 1, 1, 1)
    assert bits(penumbra.render(scene, progress=False)) == bits(want)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda b: b.cylinder((0, 0, 0), -1.0, 1.0), "radius must be a positive"),
        (lambda b: b.cone((0, 0, 0), 1.0, 0.0), "height must be a positive"),
        (lambda b: b.box((0, 0, 0), (1, -1, 1)), "min < max"),
        (lambda b: b.disk((0, 0, 0), (0, 0, 0), 1.0), "normal"),
        (lambda b: b.polygon([(0, 0, 0), (1, 0, 0)]), "3 to 256 vertices"),
        (lambda b: b.polygon([(0, 0, 0), (1, 0, 0), (2, 0, 0)]), "collinear"),
        (lambda b: b.polygon([(0, 0, 0), (1, 0, 0), (1, 1, 0.5), (0, 1, 0)]), "not planar"),
        (lambda b: b.polygon([(0, 0, 0), (2, 0, 0), (0, 1, 0), (1, 1, 0)]), "not simple"),
        (lambda b: b.sphere((0, 0, 0), 1.0, phimax=0.0), "keeps nothing"),
        (lambda b: b.sphere((0, 0, 0), 1.0, ymin=2.0, ymax=3.0), "keeps nothing"),
    ],
)
def test_bad_arguments_are_refused_with_the_reason(call, message):
    with pytest.raises(ValueError, match=message):
        call(penumbra.SceneBuilder())


PARTIAL = """size 24 18
spp 4
integrator pathtracer
camera 1 2 6 0 0 0 0 1 0 45
diffuse 0.8 0.8 0.8
emission 1 0.8 0.6
sphere 0 0 0 1
emission 0 0 0
translate 0.5 0 0
sphere 0 0 0 1.5 -1.5 0.4 270
"""


def test_a_partial_sphere_renders_as_the_command_does():
    want = penumbra.render(penumbra.loads(PARTIAL), progress=False)
    b = penumbra.SceneBuilder()
    b.size(24, 18)
    b.settings(spp=4, integrator="pathtracer")
    b.camera(eye=(1, 2, 6), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
    light = b.material(diffuse=(0.8, 0.8, 0.8), emission=(1, 0.8, 0.6))
    b.sphere((0, 0, 0), 1.0, material=light)
    grey = b.material(diffuse=(0.8, 0.8, 0.8))
    m = np.eye(4)
    m[0, 3] = 0.5
    b.sphere((0, 0, 0), 1.5, material=grey, transform=m, ymax=0.4, phimax=270)
    scene = b.build()
    info = scene.info()
    assert (info["spheres"], info["partial_spheres"]) == (1, 1)
    assert bits(penumbra.render(scene, progress=False)) == bits(want)
