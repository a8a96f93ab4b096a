"""`render(..., device=)`: the GPU backend from Python (on Mesa's lavapipe where there is
no GPU), its refusals, and `auto`'s fallback to the CPU."""

from __future__ import annotations

import os
import textwrap
import warnings

import numpy as np
import pytest

import penumbra
from conftest import MISSING_TOOL
from helpers import interrupted_run

# The box of the course's path tracer, lit by a quad light, small.
BOX = """size 24 24
integrator pathtracer
nexteventestimation mis
maxdepth 3
camera 0 0 4 0 0 0 0 1 0 45
quadLight -0.5 1.99 -0.5 0 0 1 1 0 0 8 8 8
maxverts 8
vertex -2 -2 -2
vertex 2 -2 -2
vertex 2 2 -2
vertex -2 2 -2
vertex -2 -2 2
vertex 2 -2 2
vertex 2 2 2
vertex -2 2 2
diffuse 0.7 0.7 0.7
tri 0 1 2
tri 0 2 3
tri 0 4 5
tri 0 5 1
tri 3 2 6
tri 3 6 7
diffuse 0.7 0.2 0.2
tri 0 3 7
tri 0 7 4
diffuse 0.2 0.7 0.2
tri 1 5 6
tri 1 6 2
brdf ggx
diffuse 0.1 0.1 0.1
specular 0.6 0.6 0.6
roughness 0.3
sphere 0 -1 0 0.8
"""

# The box with a thin pane (a dielectric of ior 1), which the GPU refuses.
PANE = BOX + "transmission 1 1 1\nior 1\nsphere 0 1 0 0.5\n"


@pytest.fixture
def gpu_scene() -> penumbra.Scene:
    """The box, once it is known that a GPU adapter (lavapipe included) renders it: without
    one the test skips, or fails under PENUMBRA_REQUIRE_GPU=1 (CI, which installs lavapipe)."""
    scene = penumbra.loads(BOX)
    try:
        penumbra.render(scene, spp=1, progress=False, device="gpu")
    except RuntimeError as e:
        if "no GPU adapter" not in str(e):
            raise
        if os.environ.get("PENUMBRA_REQUIRE_GPU") == "1":
            pytest.fail(f"no GPU adapter, and PENUMBRA_REQUIRE_GPU=1: {e}")
        pytest.skip(f"{MISSING_TOOL}: {e}")
    return scene


def test_the_gpu_renders_the_cpu_image_in_expectation(gpu_scene):
    means = {}
    for device in ("gpu", "cpu"):
        images = [penumbra.render(gpu_scene, spp=16, seed=s, progress=False, device=device) for s in range(6)]
        assert all(i.shape == (24, 24, 3) and i.dtype == np.float32 for i in images)
        assert all(np.isfinite(i).all() for i in images)
        means[device] = np.array([i.mean(axis=(0, 1)) for i in images])
    # Welch's t on the image means per channel, each seed an independent estimate.
    g, c = means["gpu"], means["cpu"]
    se = np.sqrt(g.var(axis=0, ddof=1) / len(g) + c.var(axis=0, ddof=1) / len(c))
    t = (g.mean(axis=0) - c.mean(axis=0)) / se
    assert np.all(np.abs(t) < 6.0), f"GPU {g.mean(axis=0)} against CPU {c.mean(axis=0)}, t = {t}"
    assert g.mean() > 0.05
    # Rendered where asked: the GPU's random numbers are its own.
    same_seed = [penumbra.render(gpu_scene, spp=2, seed=1, progress=False, device=d) for d in ("gpu", "cpu")]
    assert not np.array_equal(*same_seed)


def test_a_gpu_image_depends_on_the_seed_alone(gpu_scene):
    a = penumbra.render(gpu_scene, spp=4, seed=3, progress=False, device="gpu")
    b = penumbra.render(gpu_scene, spp=4, seed=3, progress=False, device="gpu")
    c = penumbra.render(gpu_scene, spp=4, seed=4, progress=False, device="gpu")
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_gpu_aovs_come_as_the_cpus_dict_and_agree_with_it(gpu_scene):
    names = ["albedo", "normal", "depth", "position", "object", "material", "primitive", "samples", "variance"]
    out = {d: penumbra.render(gpu_scene, spp=1, progress=False, device=d, aovs=names) for d in ("gpu", "cpu")}
    gpu, cpu = out["gpu"], out["cpu"]
    assert sorted(gpu) == sorted(cpu) == sorted(["beauty", *names])
    for name in gpu:
        assert gpu[name].shape == cpu[name].shape and gpu[name].dtype == cpu[name].dtype, name
    # One sample through each pixel's centre on both: the first hits are the same surfaces.
    for name in ("object", "material"):
        assert (gpu[name] == cpu[name]).mean() > 0.97, name
    # Rays along a wall's diagonal are ties between its two triangles (4 % of this image).
    assert (gpu["primitive"] == cpu["primitive"]).mean() > 0.93
    for name in ("albedo", "normal", "depth", "position"):
        close = np.isclose(gpu[name], cpu[name], rtol=1e-3, atol=1e-4)
        assert close.mean() > 0.97, f"{name}: {close.mean()}"
    assert (gpu["samples"] == 1).all()
    assert (gpu["variance"] == 0).all(), "one sample: no variance"


@pytest.mark.usefixtures("gpu_scene")
def test_adaptive_sampling_on_the_gpu_stops_pixels_after_whole_decisions():
    sobol = penumbra.loads(BOX + "sampler sobol\n")
    out = penumbra.render(sobol, spp=96, progress=False, device="gpu", noise_target=0.2, aovs=["samples"])
    counts = out["samples"]
    # Decisions every 32 samples from 32 on: a pixel stops at 32 or 64, or takes all 96.
    assert set(np.unique(counts)) <= {32, 64, 96}, np.unique(counts)
    assert (counts < 96).any(), "no pixel converged at a 20 % target"
    assert np.isfinite(out["beauty"]).all()


def test_what_the_gpu_lacks_is_a_value_error_naming_it(gpu_scene):
    with pytest.raises(ValueError, match="thin panes"):
        penumbra.render(penumbra.loads(PANE), spp=1, progress=False, device="gpu")


def test_auto_renders_what_the_gpu_lacks_on_the_cpu_with_a_warning():
    # A thin pane is the CPU's alone, whatever adapters this machine has.
    scene = penumbra.loads(PANE)
    with pytest.warns(RuntimeWarning, match="rendering on the CPU"):
        auto = penumbra.render(scene, spp=2, progress=False, device="auto")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cpu = penumbra.render(scene, spp=2, progress=False)
    assert np.ascontiguousarray(auto).tobytes() == np.ascontiguousarray(cpu).tobytes()


def test_an_unknown_device_is_refused():
    with pytest.raises(ValueError, match="device must be one of cpu, gpu, auto"):
        penumbra.render(penumbra.loads(BOX), spp=1, progress=False, device="tpu")


def test_the_viewer_renders_on_the_gpu_when_asked(gpu_scene):
    from test_viewer_python import Page  # the page's WebSocket client

    with pytest.warns(UserWarning, match="no file to watch"):
        viewer = penumbra.view(gpu_scene, spp=4, device="gpu")
    with viewer:
        page = Page(viewer.url)
        # The path tracer's kernel compiles first (seconds on lavapipe): the page waits.
        page.sock.settimeout(180)
        done = page.until(lambda m: m["type"] == "status" and m["stage"] == "complete", seconds=180)
        assert done["device"].startswith("GPU ("), done
        assert done["mrays"] == 0 and done["msamples"] > 0, done
        page.close()
    # What the GPU lacks is refused before anything is served; a bad name too.
    with pytest.raises(ValueError, match="thin panes"):
        penumbra.view(penumbra.loads(PANE), device="gpu")
    with pytest.raises(ValueError, match="device must be one of"):
        penumbra.view(gpu_scene, device="tpu")


def test_ctrl_c_interrupts_a_gpu_render_cleanly(gpu_scene, tmp_path):
    # Far more samples than the time allows: only Ctrl-C ends it.
    p = tmp_path / "long.test"
    p.write_text(BOX.replace("size 24 24", "size 64 64") + "spp 1000000\n")
    code = textwrap.dedent(
        f"""
        import sys, time, penumbra
        scene = penumbra.load({str(p)!r})
        penumbra.render(scene, spp=2, progress=False, device="gpu")  # the kernel compiles
        print("START", flush=True)
        try:
            penumbra.render(scene, progress=False, device="gpu")
        except KeyboardInterrupt:
            print("INTERRUPTED", flush=True)
            sys.exit(130)
        print("FINISHED", flush=True)
        """
    )
    returncode, out, reaction = interrupted_run(code, after=0.5)
    assert returncode == 130, out
    assert out.startswith("INTERRUPTED"), out
    assert reaction < 10, f"took {reaction:.1f} s to stop"
