"""A bare OBJ or PLY loaded as a scene: framed, lit, rendered, and pickled like a .test scene."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import penumbra


def test_a_bare_obj_renders_and_pickles_to_the_same_image(tmp_path):
    obj = tmp_path / "quad.obj"
    obj.write_text("v -1 0 0\nv 1 0 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n")
    scene = penumbra.load(obj)
    image = penumbra.render(scene, spp=2, progress=False)
    assert image.shape == (480, 640, 3)
    # The quad is in the middle of the frame, lit by the sky; the corners see the sky (1).
    centre = image[240, 320]
    assert 0.1 < centre.mean() < 1.0, centre
    assert np.allclose(image[0, 0], 1.0)
    again = pickle.loads(pickle.dumps(scene))
    assert np.array_equal(penumbra.render(again, spp=2, progress=False), image)


def test_other_extensions_are_refused(tmp_path):
    usd = tmp_path / "model.usda"
    usd.write_text("#usda 1.0\n")
    with pytest.raises(ValueError, match="not a scene format penumbra reads"):
        penumbra.load(usd)
