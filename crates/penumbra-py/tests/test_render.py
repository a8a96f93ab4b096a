"""Scenes from files, text and the builder; local rendering; image files."""

from __future__ import annotations

import os
import pickle
import subprocess
import textwrap
import threading
import time
import warnings

import numpy as np
import pytest

import penumbra
from helpers import ROOT, cli_binary, interrupted_run, spheres_text

CLASSIC = ROOT / "scenes" / "classic.test"


def bits(a: np.ndarray) -> bytes:
    """An array's exact bytes: equal bits, not merely equal values (NaN, -0.0)."""
    return np.ascontiguousarray(a).tobytes()


def test_load_renders_linear_float32_radiance():
    scene = penumbra.load(CLASSIC)
    assert (scene.width, scene.height) == (640, 360)
    info = scene.info()
    assert info["spheres"] == 2 and info["lights"] == 2 and info["triangles"] > 0
    img = penumbra.render(scene, progress=False)
    assert img.shape == (360, 640, 3) and img.dtype == np.float32
    assert np.isfinite(img).all() and img.max() > 0.1


def test_image_does_not_depend_on_threads_and_seed_only_moves_samples():
    scene = penumbra.loads(spheres_text(spp=20))
    a = penumbra.render(scene, threads=1, progress=False)
    b = penumbra.render(scene, threads=2, progress=False)
    assert bits(a) == bits(b)
    c = penumbra.render(scene, seed=1, progress=False)
    assert bits(a) != bits(c)
    assert np.abs(a - c).mean() < 0.02, "another seed is the same image up to noise"
    d = penumbra.render(scene, spp=1, progress=False)
    assert bits(d) != bits(a)


def test_errors_name_file_line_and_command(tmp_path):
    p = tmp_path / "bad.test"
    p.write_text("size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0\n")
    with pytest.raises(penumbra.SceneError, match=r"bad\.test:3: sphere"):
        penumbra.load(p)
    assert issubclass(penumbra.SceneError, ValueError)
    with pytest.raises(FileNotFoundError, match="missing.test"):
        penumbra.load(tmp_path / "missing.test")
    with pytest.raises(penumbra.SceneError, match="no camera"):
        penumbra.loads("size 4 4\n")
    with pytest.warns(penumbra.SceneWarning, match="frobnicate"):
        penumbra.loads("size 4 4\ncamera 0 0 4 0 0 0 0 1 0 45\nfrobnicate 1\nsphere 0 0 0 1\n")
    with pytest.raises(penumbra.SceneError):
        penumbra.loads("size 4 4\ncamera 0 0 4 0 0 0 0 1 0 45\nfrobnicate 1\nsphere 0 0 0 1\n", strict=True)
    with pytest.raises(ValueError, match="spp"):
        penumbra.render(penumbra.loads(spheres_text()), spp=0)
    with pytest.raises(TypeError, match="penumbra.Scene"):
        penumbra.render("scene.test")


def test_builder_matches_the_same_scene_in_text_bit_for_bit():
    text = textwrap.dedent(
        """\
        size 40 30
        spp 4
        camera 0.5 1 6 0 0 0 0 1 0 40
        maxdepth 3
        attenuation 1 0.1 0
        point 2 3 4 0.8 0.7 0.6
        directional -1 1 1 0.2 0.2 0.3
        ambient 0.1 0.1 0.1
        diffuse 0.8 0.2 0.1
        specular 0.3 0.3 0.3
        shininess 25
        sphere 0 0 0 1
        pushTransform
        translate 1.5 0 -1
        scale 0.5 0.5 0.5
        sphere 0 0 0 1
        popTransform
        diffuse 0.1 0.6 0.2
        specular 0 0 0
        vertex -3 -1 -3
        vertex 3 -1 -3
        vertex 3 -1 3
        vertex -3 -1 3
        tri 0 2 1
        tri 0 3 2
        """
    )
    want = penumbra.render(penumbra.loads(text), progress=False)

    b = penumbra.SceneBuilder()
    b.size(40, 30)
    b.settings(spp=4, max_depth=3)
    b.camera(eye=(0.5, 1, 6), at=(0, 0, 0), up=(0, 1, 0), fovy=40)
    b.point_light((2, 3, 4), color=(0.8, 0.7, 0.6), attenuation=(1, 0.1, 0))
    b.directional_light((-1, 1, 1), color=(0.2, 0.2, 0.3))
    red = b.material(ambient=0.1, diffuse=(0.8, 0.2, 0.1), specular=0.3, shininess=25)
    b.sphere((0, 0, 0), 1.0, material=red)
    m = np.diag([0.5, 0.5, 0.5, 1.0])
    m[:3, 3] = (1.5, 0, -1)
    b.sphere((0, 0, 0), 1.0, material=red, transform=m)
    green = b.material(ambient=0.1, diffuse=(0.1, 0.6, 0.2), shininess=25)
    verts = np.array([[-3, -1, -3], [3, -1, -3], [3, -1, 3], [-3, -1, 3]], dtype=np.float64)
    b.mesh(verts, np.array([[0, 2, 1], [0, 3, 2]], dtype=np.int32), material=green)
    scene = b.build()
    got = penumbra.render(scene, progress=False)
    assert bits(got) == bits(want)

    with pytest.raises(RuntimeError, match="already built"):
        b.build()
    # A built scene pickles (as its recipe) and rebuilds to the same image.
    again = pickle.loads(pickle.dumps(scene))
    assert again.content_hash == scene.content_hash
    assert bits(penumbra.render(again, progress=False)) == bits(want)


def test_builder_checks_its_arguments():
    b = penumbra.SceneBuilder()
    with pytest.raises(ValueError, match="positive"):
        b.size(0, 3)
    with pytest.raises(penumbra.SceneError, match="radius"):
        b.sphere((0, 0, 0), -1.0)
    with pytest.raises(ValueError, match="4x4"):
        b.sphere((0, 0, 0), 1.0, transform=np.eye(3))
    with pytest.raises(ValueError, match="singular"):
        b.sphere((0, 0, 0), 1.0, transform=np.diag([1.0, 0.0, 1.0, 1.0]))
    with pytest.raises(TypeError, match="unknown setting"):
        b.settings(sppp=3)
    with pytest.raises(ValueError, match="integrator must be one of"):
        b.settings(integrator="magic")
    with pytest.raises(ValueError, match="light_selection must be one of"):
        b.settings(light_selection="tree")
    with pytest.raises(ValueError, match=r"faces\[1\].*out of range"):
        b.add_mesh(np.zeros((3, 3)), [[0, 1, 2], [0, 1, 3]])
    with pytest.raises(TypeError, match="integer"):
        b.add_mesh(np.zeros((3, 3)), np.array([[0.0, 1.0, 2.0]]))
    with pytest.raises(penumbra.SceneError, match="no image size"):
        penumbra.SceneBuilder().build()


def test_light_selection_setting_is_the_scene_command():
    def text(selection):
        return textwrap.dedent(
            f"""\
            size 8 6
            camera 0 2 4 0 0 0 0 1 0 45
            integrator pathtracer
            nexteventestimation on
            spp 4
            lightselection {selection}
            ambient 0 0 0
            diffuse 0.5 0.5 0.5
            vertex -4 0 -4
            vertex 4 0 -4
            vertex 4 0 4
            vertex -4 0 4
            tri 0 2 1
            tri 0 3 2
            quadLight -2 1 -1 0 0 1 1 0 0 5 5 5
            quadLight 1 0.5 0 0 0 0.5 0.5 0 0 1 4 1
            """
        )

    def built(selection):
        b = penumbra.SceneBuilder()
        b.size(8, 6)
        b.camera(eye=(0, 2, 4), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
        b.settings(integrator="pathtracer", nee="on", spp=4, light_selection=selection)
        grey = b.material(ambient=0, diffuse=0.5)
        verts = np.array([[-4, 0, -4], [4, 0, -4], [4, 0, 4], [-4, 0, 4]], dtype=np.float64)
        b.mesh(verts, np.array([[0, 2, 1], [0, 3, 2]], dtype=np.int32), material=grey)
        b.quad_light((-2, 1, -1), (0, 0, 1), (1, 0, 0), (5, 5, 5))
        b.quad_light((1, 0.5, 0), (0, 0, 0.5), (0.5, 0, 0), (1, 4, 1))
        return b.build()

    images = {}
    for selection in ["power", "bvh"]:
        images[selection] = bits(penumbra.render(penumbra.loads(text(selection)), progress=False))
        got = bits(penumbra.render(built(selection), progress=False))
        assert got == images[selection], selection
    assert images["power"] != images["bvh"]


@pytest.mark.parametrize("integrator", ["raytracer", "pathtracer", "direct"])
def test_spot_light_is_the_scene_command(integrator):
    # A spot and a point light over a floor: the builder's image is the text's, bit for bit,
    # in the integrators that light with them.
    text = textwrap.dedent(
        f"""\
        size 12 8
        camera 0 3 4 0 0 0 0 1 0 45
        integrator {integrator}
        nexteventestimation mis
        spp 4
        attenuation 0 0 1
        point -1 2 1 2 2 2
        spot 0.5 2 0 0 -1 0.2 4 3 2 15 35
        ambient 0 0 0
        diffuse 0.5 0.5 0.5
        vertex -4 0 -4
        vertex 4 0 -4
        vertex 4 0 4
        vertex -4 0 4
        tri 0 2 1
        tri 0 3 2
        """
    )
    want = penumbra.render(penumbra.loads(text), progress=False)
    assert want.max() > 0
    b = penumbra.SceneBuilder().size(12, 8).camera(eye=(0, 3, 4), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
    b.settings(integrator=integrator, nee="mis", spp=4)
    b.point_light((-1, 2, 1), color=2.0, attenuation=(0, 0, 1))
    b.spot_light((0.5, 2, 0), (0, -1, 0.2), color=(4, 3, 2), inner_degrees=15, outer_degrees=35)
    grey = b.material(ambient=0, diffuse=0.5)
    verts = np.array([[-4, 0, -4], [4, 0, -4], [4, 0, 4], [-4, 0, 4]], dtype=np.float64)
    b.mesh(verts, np.array([[0, 2, 1], [0, 3, 2]], dtype=np.int32), material=grey)
    assert bits(penumbra.render(b.build(), progress=False)) == bits(want)


def test_spot_light_checks_its_cone_and_direction():
    b = penumbra.SceneBuilder()
    with pytest.raises(ValueError, match="cone angles"):
        b.spot_light((0, 0, 0), (0, -1, 0), inner_degrees=40, outer_degrees=30)
    with pytest.raises(ValueError, match="cone angles"):
        b.spot_light((0, 0, 0), (0, -1, 0), outer_degrees=120)
    with pytest.raises(penumbra.SceneError, match="direction"):
        b.spot_light((0, 0, 0), (0, 0, 0))


def test_scene_pickles_as_text_and_hash_tracks_content():
    a = penumbra.loads(spheres_text(seed=1))
    b = pickle.loads(pickle.dumps(a))
    assert a.content_hash == b.content_hash and len(a.content_hash) == 64
    assert bits(penumbra.render(a, progress=False)) == bits(penumbra.render(b, progress=False))
    assert penumbra.loads(spheres_text(seed=2)).content_hash != a.content_hash


def test_tile_sums_added_in_pass_order_reproduce_the_render():
    scene = penumbra.loads(spheres_text(width=37, height=21, spp=40))
    want = penumbra.render(scene, progress=False)
    acc = penumbra.Accumulator(scene.width, scene.height)
    ps = penumbra.passes(40)
    assert ps == [(0, 16), (16, 32), (32, 40)]
    # Tiles of another size than the renderer's, passes fetched in two chunks.
    for y0 in range(0, 21, 13):
        for x0 in range(0, 37, 23):
            x1, y1 = min(x0 + 23, 37), min(y0 + 13, 21)
            first, _ = penumbra.render_tile_sums(
                scene, x0=x0, y0=y0, x1=x1, y1=y1, sample_start=0, sample_end=16, spp=40, threads=1
            )
            rest, rays = penumbra.render_tile_sums(
                scene, x0=x0, y0=y0, x1=x1, y1=y1, sample_start=16, sample_end=40, spp=40
            )
            assert first.shape == (1, y1 - y0, x1 - x0, 3) and rest.shape == (2, y1 - y0, x1 - x0, 3)
            assert first.dtype == np.float64 and rays > 0
            for chunk in (first, rest):
                for k in range(chunk.shape[0]):
                    acc.add(x0, y0, chunk[k])
    acc.samples = 40
    assert bits(acc.image()) == bits(want)
    with pytest.raises(ValueError, match="whole canonical passes"):
        penumbra.render_tile_sums(scene, x0=0, y0=0, x1=4, y1=4, sample_start=0, sample_end=20, spp=40)
    with pytest.raises(ValueError, match="outside"):
        penumbra.render_tile_sums(scene, x0=0, y0=0, x1=38, y1=4, sample_start=0, sample_end=16, spp=40)
    with pytest.raises(ValueError, match="does not fit"):
        acc.add(30, 0, np.zeros((2, 8, 3)))


def test_render_releases_the_gil():
    scene = penumbra.loads(spheres_text(width=96, height=64, spp=512))
    done = threading.Event()
    ticks = 0

    def work():
        penumbra.render(scene, threads=1, progress=False)
        done.set()

    t = threading.Thread(target=work)
    start = time.monotonic()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.monotonic() - start
    # With the GIL held, this thread would not run at all until the render ended: it ran
    # about once a millisecond (slower on a loaded machine).
    assert ticks > 20, (elapsed, ticks)


def test_ctrl_c_interrupts_a_render_cleanly(tmp_path):
    p = tmp_path / "slow.test"
    p.write_text(spheres_text(width=160, height=120, spp=4096, count=40))
    code = textwrap.dedent(
        f"""
        import sys, time, penumbra
        scene = penumbra.load({str(p)!r})
        print("START", flush=True)
        t = time.monotonic()
        try:
            penumbra.render(scene, progress=False)
        except KeyboardInterrupt:
            print("INTERRUPTED %.3f" % (time.monotonic() - t), flush=True)
            sys.exit(130)
        print("FINISHED", flush=True)
        """
    )
    returncode, out, reaction = interrupted_run(code, after=0.3)
    assert returncode == 130, out
    assert out.startswith("INTERRUPTED"), out
    assert reaction < 10, f"took {reaction:.1f} s to stop"


def test_save_png_matches_the_cli_byte_for_byte(tmp_path, missing_tool):
    exe = cli_binary()
    if exe is None:
        missing_tool("the penumbra binary is not built (cargo build)")
    p = tmp_path / "s.test"
    p.write_text(spheres_text(spp=8) + "gamma 2.2\n")
    cli_png = tmp_path / "cli.png"
    subprocess.run([str(exe), "render", str(p), "-o", str(cli_png), "-q"], check=True)
    scene = penumbra.load(p)
    py_png = tmp_path / "py.png"
    penumbra.save_png(penumbra.render(scene, progress=False), py_png, gamma=scene.gamma)
    assert py_png.read_bytes() == cli_png.read_bytes()
    assert [f for f in os.listdir(tmp_path) if f.endswith(".tmp")] == []
    with pytest.raises(ValueError, match=r"\(height, width, 3\)"):
        penumbra.save_png(np.zeros((4, 4)), tmp_path / "x.png")
    with pytest.raises(OSError):
        penumbra.save_png(np.zeros((4, 4, 3)), tmp_path / "no" / "such" / "dir.png")


def test_save_exr_reads_back_exactly(tmp_path):
    OpenEXR = pytest.importorskip("OpenEXR")
    rng = np.random.default_rng(3)
    img = (rng.random((7, 5, 3)) * 10).astype(np.float32)
    img[0, 0] = (0.0, 1e-30, 65504.5)
    path = tmp_path / "x.exr"
    penumbra.save_exr(img, path)
    with OpenEXR.File(str(path)) as f:
        assert f.header()["compression"] == OpenEXR.NO_COMPRESSION
        assert [c.name for c in f.header()["channels"]] == ["B", "G", "R"]
        back = np.array(f.channels()["RGB"].pixels)
    assert back.dtype == np.float32 and back.shape == img.shape
    assert bits(back) == bits(img)


def test_distributed_effect_settings_match_the_scene_format():
    # The builder's sampler, filter, lens and shutter give the same image as the commands.
    text = textwrap.dedent(
        """
        size 32 24
        camera 0 0.5 5 0 0 0 0 1 0 40
        spp 8
        sampler sobol
        filter mitchell 1.5
        lens 0.2 4.5
        shutter 0 1
        point 2 3 4 0.8 0.8 0.8
        ambient 0.1 0.1 0.1
        diffuse 0.8 0.3 0.2
        sphere 0 0 0 1
        """
    )
    want = penumbra.render(penumbra.loads(text), progress=False)
    b = penumbra.SceneBuilder()
    b.size(32, 24)
    b.settings(spp=8, sampler="sobol", filter="mitchell", filter_radius=1.5)
    b.settings(lens=(0.2, 4.5), shutter=(0.0, 1.0))
    b.camera(eye=(0, 0.5, 5), at=(0, 0, 0), up=(0, 1, 0), fovy=40)
    b.point_light((2, 3, 4), color=(0.8, 0.8, 0.8))
    m = b.material(ambient=0.1, diffuse=(0.8, 0.3, 0.2))
    b.sphere((0, 0, 0), 1.0, material=m)
    got = penumbra.render(b.build(), progress=False)
    assert bits(got) == bits(want)
    with pytest.raises(ValueError, match="sampler must be one of"):
        penumbra.SceneBuilder().settings(sampler="halton")
    with pytest.raises(ValueError, match="lens"):
        penumbra.SceneBuilder().settings(lens=(0.1, -1.0))
    with pytest.raises(ValueError, match="shutter"):
        penumbra.SceneBuilder().settings(shutter=(1.0, 0.0))


def test_roulette_depth_matches_the_scene_format():
    # `rr_depth` is the `rrdepth` command: the same image from the builder and the text.
    text = textwrap.dedent(
        """
        size 24 16
        camera 0 1 4 0 0.5 0 0 1 0 45
        integrator pathtracer
        nexteventestimation mis
        russianroulette on
        rrdepth 3
        maxdepth 6
        spp 4
        quadLight -0.5 2 -0.5 0 0 1 1 0 0 5 5 5
        ambient 0 0 0
        diffuse 0.7 0.7 0.7
        sphere 0 0.5 0 0.5
        vertex -3 0 -3
        vertex -3 0 3
        vertex 3 0 3
        vertex 3 0 -3
        tri 0 1 2
        tri 0 2 3
        """
    )
    want = penumbra.render(penumbra.loads(text), progress=False)
    assert want.mean() > 0.05  # lit: paths bounce between the floor and the sphere

    def built(rr_depth):
        b = penumbra.SceneBuilder()
        b.size(24, 16)
        b.settings(integrator="pathtracer", nee="mis", russian_roulette=True, rr_depth=rr_depth)
        b.settings(max_depth=6, spp=4)
        b.camera(eye=(0, 1, 4), at=(0, 0.5, 0), up=(0, 1, 0), fovy=45)
        b.quad_light((-0.5, 2, -0.5), (0, 0, 1), (1, 0, 0), (5, 5, 5))
        m = b.material(ambient=0.0, diffuse=(0.7, 0.7, 0.7))
        b.sphere((0, 0.5, 0), 0.5, material=m)
        floor = np.array([[-3, 0, -3], [-3, 0, 3], [3, 0, 3], [3, 0, -3]], dtype=np.float32)
        b.mesh(floor, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32), material=m)
        return b.build()

    assert bits(penumbra.render(built(3), progress=False)) == bits(want)
    assert bits(penumbra.render(built(1), progress=False)) != bits(want)
    with pytest.raises(ValueError, match="rr_depth must be at least 1"):
        penumbra.SceneBuilder().settings(rr_depth=0)


def test_builder_warns_of_lights_its_integrator_leaves_out():
    # analyticdirect has no closed form for an emissive ellipsoid (the .test parser warns at
    # the end of the file; the builder warns when it builds), and none for a round sphere.
    def built(integrator, scale):
        b = penumbra.SceneBuilder()
        b.size(8, 8)
        b.camera(eye=(0, 0, 4), at=(0, 0, 0), up=(0, 1, 0), fovy=45)
        lamp = b.material(diffuse=0.0, emission=2.0)
        b.sphere((0, 0, 0), 1.0, material=lamp, transform=np.diag([scale, 1.0, 1.0, 1.0]))
        b.settings(integrator=integrator)
        return b

    with pytest.warns(penumbra.SceneWarning, match="analyticdirect.*non-uniform"):
        built("analyticdirect", 2.0).build()
    for integrator, scale in (("analyticdirect", 1.0), ("pathtracer", 2.0)):
        with warnings.catch_warnings():
            warnings.simplefilter("error", penumbra.SceneWarning)
            built(integrator, scale).build()
