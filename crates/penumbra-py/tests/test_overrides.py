"""`penumbra.load`'s keywords and `python -m penumbra`'s flags that replace a scene's settings,
as `penumbra render`'s do: size, integrator, maxdepth, envmap, and a glTF file's camera and scene.
"""

from __future__ import annotations

import pickle
import subprocess
import sys

import numpy as np
import pytest

import penumbra

SCENE = """size 40 30
camera 0 0 5 0 0 0 0 1 0 45
integrator raytracer
maxdepth 3
point 0 4 4 1 1 1
diffuse 0.5 0.5 0.5
sphere 0 0 0 1
"""


def _flat_hdr(path, rgbe: bytes, width: int = 4, height: int = 2) -> None:
    """A Radiance RGBE file of one colour, scanlines stored flat (narrower than 8 pixels)."""
    header = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n".encode()
    path.write_bytes(header + rgbe * (width * height))


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "sphere.test"
    path.write_text(SCENE)
    return path


def test_keywords_replace_the_files_settings_and_survive_pickling(scene_file):
    plain = penumbra.load(scene_file)
    assert plain.info()["integrator"] == "raytracer"
    scene = penumbra.load(scene_file, size=(24, 12), integrator="pathtracer", maxdepth=-1)
    info = scene.info()
    assert (scene.width, scene.height) == (24, 12)
    assert info["integrator"] == "pathtracer"
    assert info["max_depth"] == -1
    # The recipe carries the keywords: a pickled scene is the overridden one, and its hash differs.
    again = pickle.loads(pickle.dumps(scene))
    assert (again.width, again.height) == (24, 12)
    assert again.info() == info
    assert again.content_hash == scene.content_hash != plain.content_hash
    image = penumbra.render(scene, spp=4, progress=False)
    assert image.shape == (12, 24, 3)
    assert np.array_equal(penumbra.render(again, spp=4, progress=False), image)


def test_envmap_replaces_the_sky_of_a_bare_mesh(tmp_path):
    obj = tmp_path / "quad.obj"
    obj.write_text("v -1 0 0\nv 1 0 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n")
    sky = tmp_path / "sky.hdr"
    # Mantissas 128, 64, 32 times 2^(128 - 136): radiance (0.5, 0.25, 0.125).
    _flat_hdr(sky, bytes([128, 64, 32, 128]))
    scene = penumbra.load(obj, size=(32, 24), envmap=sky)
    image = penumbra.render(scene, spp=1, progress=False)
    # A corner sees the environment, not the default white sky.
    assert np.allclose(image[0, 0], [0.5, 0.25, 0.125], rtol=1e-5), image[0, 0]
    again = pickle.loads(pickle.dumps(scene))
    assert np.array_equal(penumbra.render(again, spp=1, progress=False), image)


def test_a_gltf_camera_and_scene_are_chosen(shared_data):
    model = shared_data("models/gltf/Cameras/glTF/Cameras.gltf")
    assert penumbra.load(model).info()["camera"] == "pinhole"
    ortho = penumbra.load(model, camera=1, gltf_scene=0, size=(16, 16))
    assert ortho.info()["camera"] == "orthographic"
    again = pickle.loads(pickle.dumps(ortho))
    assert again.info()["camera"] == "orthographic"
    assert np.array_equal(penumbra.render(again, spp=1, progress=False), penumbra.render(ortho, spp=1, progress=False))
    with pytest.raises(ValueError, match="camera"):
        penumbra.load(model, camera=7)


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"size": (0, 4)}, "size=\\(0, 4\\)"),
        ({"size": (-1, 4)}, "size=\\(-1, 4\\)"),
        ({"maxdepth": 5000}, "maxdepth 5000"),
        ({"maxdepth": 2**40}, "maxdepth"),
        ({"integrator": "bdpt"}, "bdpt.*raytracer"),
        ({"envmap": "/nonexistent/sky.hdr"}, "/nonexistent/sky.hdr"),
        ({"camera": 0}, "glTF"),
        ({"gltf_scene": -1}, "gltf_scene=-1"),
    ],
)
def test_bad_keywords_are_value_errors_saying_what_to_give(scene_file, keywords, message):
    with pytest.raises(ValueError, match=message):
        penumbra.load(scene_file, **keywords)


def test_python_m_penumbra_takes_the_override_flags(scene_file, tmp_path):
    out = tmp_path / "small.png"
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "penumbra",
            "render",
            str(scene_file),
            "-o",
            str(out),
            "--size",
            "20x10",
            "--integrator",
            "pathtracer",
            "--maxdepth",
            "2",
            "--spp",
            "1",
            "-q",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    scene = penumbra.load(scene_file, size=(20, 10), integrator="pathtracer", maxdepth=2)
    reference = tmp_path / "reference.png"
    penumbra.save_png(penumbra.render(scene, spp=1, progress=False), reference, gamma=scene.gamma)
    assert out.read_bytes() == reference.read_bytes()
    bad = subprocess.run(
        [sys.executable, "-m", "penumbra", "render", str(scene_file), "--size", "20", "-q"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode == 1 and "WIDTHxHEIGHT" in bad.stderr, bad.stderr
