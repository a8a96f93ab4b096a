"""glTF files through the Python package: loaded as the CLI reads them, pickled, refused clearly."""

from __future__ import annotations

import pickle
import subprocess
import sys

import numpy as np
import pytest

import penumbra


def test_a_glb_renders_and_pickles_to_the_same_image(shared_data):
    scene = penumbra.load(shared_data("models/gltf/Box/glTF-Binary/Box.glb"))
    info = scene.info()
    assert (info["width"], info["height"]) == (640, 480)
    image = penumbra.render(scene, spp=1, progress=False)
    assert image.shape == (480, 640, 3)
    # The red box (base colour 0.8, 0, 0) in the middle, under a white sky.
    centre = image[240, 320]
    assert centre[0] > 2 * centre[1] and centre[0] > 2 * centre[2], centre
    assert np.allclose(image[0, 0], 1.0)
    again = pickle.loads(pickle.dumps(scene))
    assert np.array_equal(penumbra.render(again, spp=1, progress=False), image)


def test_bad_gltf_is_a_scene_error_naming_file_and_json_path(tmp_path):
    bad = tmp_path / "bad.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "scenes": [{"nodes": [7]}]}')
    with pytest.raises(penumbra.SceneError, match=r"bad\.gltf: .*scenes\[0\]\.nodes\[0\]"):
        penumbra.load(bad)
    truncated = tmp_path / "cut.glb"
    truncated.write_bytes(b"glTF\x02\x00\x00\x00\xff\x00\x00\x00")
    with pytest.raises(penumbra.SceneError, match="cut.glb"):
        penumbra.load(truncated)


def test_python_m_penumbra_renders_a_gltf_file(shared_data, tmp_path):
    out = tmp_path / "box.png"
    model = shared_data("models/gltf/Box/glTF-Binary/Box.glb")
    run = subprocess.run(
        [sys.executable, "-m", "penumbra", "render", str(model), "-o", str(out), "--spp", "1", "-q"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    assert out.stat().st_size > 1000
