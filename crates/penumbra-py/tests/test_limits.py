"""The library's guards through the package: the image-buffer limit of `render`, errors that
name their line, and Latin-1 comments in scene files."""

from __future__ import annotations

import pickle
import time

import numpy as np
import pytest

import penumbra

CAMERA = "camera 0 0 5 0 0 0 0 1 0 45\n"
HUGE = f"# far too large\nsize 100000 100000\n{CAMERA}point 1 1 3 1 1 1\nsphere 0 0 0 1\n"


def test_huge_images_are_refused_before_allocating(tmp_path):
    p = tmp_path / "huge.test"
    p.write_text(HUGE)
    scene = penumbra.load(p)
    start = time.monotonic()
    with pytest.raises(ValueError) as e:
        penumbra.render(scene, spp=1, progress=False)
    assert time.monotonic() - start < 5, "refused at once, not after allocating 447 GiB"
    msg = str(e.value)
    assert msg.startswith(f"{p}:2: size: a 100000x100000 image needs about 447.0 GiB"), msg
    assert "more than the 4.0 GiB allowed: pass max_memory=448 << 30 to allow it" in msg, msg
    # Text scenes name their label (made absolute), and so does a scene that went through pickle.
    with pytest.raises(ValueError, match=r"huge\.txt:2: size: a 100000x100000 image"):
        penumbra.render(penumbra.loads(HUGE, name="huge.txt"), progress=False)
    with pytest.raises(ValueError, match=r"huge\.test:2: size: "):
        penumbra.render(pickle.loads(pickle.dumps(scene)), progress=False)


def test_the_limit_is_a_keyword():
    assert penumbra.DEFAULT_MAX_MEMORY == 4 << 30
    scene = penumbra.loads(f"size 8 6\n{CAMERA}point 1 1 3 1 1 1\nsphere 0 0 0 1\n")
    need = 8 * 6 * 48
    with pytest.raises(ValueError, match=r"^<string>:1: size: a 8x6 image needs about 2\.\d KiB"):
        penumbra.render(scene, spp=1, progress=False, max_memory=need - 1)
    img = penumbra.render(scene, spp=1, progress=False, max_memory=need)
    assert img.shape == (6, 8, 3) and np.isfinite(img).all()
    # None lifts the limit; a negative one is refused.
    assert penumbra.render(scene, spp=1, progress=False, max_memory=None).shape == (6, 8, 3)
    with pytest.raises(ValueError, match="max_memory must be a number of bytes"):
        penumbra.render(scene, progress=False, max_memory=-1)


def test_a_built_scene_obeys_the_limit_too():
    b = penumbra.SceneBuilder()
    b.size(100_000, 100_000).camera(eye=(0, 0, 5), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
    b.sphere((0, 0, 0), 1.0)
    with pytest.raises(ValueError, match=r"^a 100000x100000 image needs about 447\.0 GiB"):
        penumbra.render(b.build(), progress=False)


def test_distributed_renders_obey_the_limit_before_sending_work():
    class NoClient:
        def __getattr__(self, name):
            raise AssertionError(f"the client was used ({name}) before the image was refused")

    from penumbra import distributed

    with pytest.raises(ValueError, match=r"^<string>:2: size: a 100000x100000 image"):
        distributed.render(penumbra.loads(HUGE), NoClient())
    with pytest.raises(ValueError, match="max_memory must be a number of bytes"):
        distributed.render(penumbra.loads(HUGE), NoClient(), max_memory=-1)


def test_bad_cameras_name_their_line():
    for camera, why in [
        ("camera 1 2 3 1 2 3 0 1 0 45", "look-from and look-at are the same point"),
        ("camera 0 5 0 0 0 0 0 1 0 45", "up vector is zero or parallel to the view direction"),
        ("camera 0 0 5 0 0 0 0 1 0 180", "fovy must be between 0 and 180 degrees"),
    ]:
        with pytest.raises(penumbra.SceneError, match=rf"cam\.test:3: camera: {why}"):
            penumbra.loads(f"size 4 4\n# the camera\n{camera}\n", name="cam.test")


def test_latin1_comments_are_read_and_commands_are_not(tmp_path):
    p = tmp_path / "latin1.test"
    p.write_bytes(b"# caf\xe9 au lait\nsize 8 6\n" + CAMERA.encode() + b"sphere 0 0 0 1 # r\xe9sum\xe9\n")
    scene = penumbra.load(p)
    assert scene.info()["spheres"] == 1
    assert penumbra.render(scene, spp=1, progress=False).shape == (6, 8, 3)
    p.write_bytes(b"size 8 6\ncaf\xe9 1\n")
    with pytest.raises(penumbra.SceneError, match=r"latin1\.test:2: \(file\): byte 0xe9 at column 4 "):
        penumbra.load(p)


def test_the_module_command_line_takes_max_memory(tmp_path, capsys):
    from penumbra.__main__ import BAD_INPUT, main

    p = tmp_path / "small.test"
    p.write_text(f"size 8 6\n{CAMERA}point 1 1 3 1 1 1\nsphere 0 0 0 1\n")
    out = tmp_path / "small.png"
    assert main(["render", str(p), "-o", str(out), "-q", "--max-memory", "1K"]) == BAD_INPUT
    assert f"{p}:1: size: a 8x6 image needs about 2.2 KiB" in capsys.readouterr().err
    assert not out.exists()
    assert main(["render", str(p), "-o", str(out), "-q", "--max-memory", "4X"]) == BAD_INPUT
    assert "--max-memory: `4X`: unknown unit" in capsys.readouterr().err
    assert main(["render", str(p), "-o", str(out), "-q", "--max-memory", "none"]) == 0
    assert out.exists()
    assert penumbra._penumbra.parse_size("512M") == 512 << 20
