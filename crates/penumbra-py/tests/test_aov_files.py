"""A render's AOVs written from Python as the command line writes them: penumbra.save_exr and
save_png of render(aovs=...)'s dict, `python -m penumbra render --aov/--denoise`, byte for byte
against `penumbra render`; render(denoise=True) as `render --denoise` (Open Image Denoise where
installed, a recorded skip where not)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import penumbra
from helpers import cli_binary
from test_aovs import ALL, LIT


def bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def python_render(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run(
        [sys.executable, "-m", "penumbra", "render", *args], capture_output=True, text=True, env=env, timeout=120
    )


@pytest.fixture
def scene_file(tmp_path: Path) -> Path:
    p = tmp_path / "lit.test"
    p.write_text(LIT + "gamma 2.2\n")
    return p


@pytest.fixture
def oidn(missing_tool) -> None:
    """Skips (recorded) where Open Image Denoise is nowhere to be found."""
    try:
        penumbra._denoise.check_denoiser()
    except RuntimeError as e:
        if "was not found" in str(e):
            missing_tool(str(e))
        raise


def test_the_exr_of_a_dict_holds_every_layer_exactly(tmp_path):
    OpenEXR = pytest.importorskip("OpenEXR")
    out = penumbra.render(penumbra.loads(LIT), aovs=ALL, progress=False)
    out["raw"] = out["beauty"] * 2
    path = tmp_path / "x.exr"
    penumbra.save_exr(out, path)
    with OpenEXR.File(str(path), separate_channels=True) as f:
        channels = {name: np.array(c.pixels) for name, c in f.channels().items()}
    want = {"R": out["beauty"][..., 0], "G": out["beauty"][..., 1], "B": out["beauty"][..., 2]}
    for name, suffixes in [
        ("albedo", "RGB"),
        ("normal", "XYZ"),
        ("position", "XYZ"),
        ("variance", "RGB"),
        ("raw", "RGB"),
    ]:
        for k, s in enumerate(suffixes):
            want[f"{name}.{s}"] = out[name][..., k]
    want["depth.Z"] = out["depth"]
    for name in ["object", "material", "primitive"]:
        want[f"{name}.id"] = out[name]
    want["samples.N"] = out["samples"]
    assert sorted(channels) == sorted(want)
    for name, values in want.items():
        assert channels[name].dtype == values.dtype and bits(channels[name]) == bits(values), name


def test_bad_dicts_are_refused_before_a_file_is_made(tmp_path):
    out = penumbra.render(penumbra.loads(LIT), aovs=["albedo", "object"], progress=False)
    path = tmp_path / "x.exr"
    cases = [
        (dict(out, colour=out["albedo"]), ValueError, 'unknown image "colour"'),
        ({"albedo": out["albedo"]}, ValueError, "must hold the beauty"),
        (dict(out, albedo=out["albedo"][:-1]), ValueError, r"albedo must have shape \(14, 20, 3\)"),
        (dict(out, object=out["object"].astype(np.int64)), TypeError, "object must be a uint32"),
        (dict(out, raw=out["beauty"][:, :-1]), ValueError, "raw is 14x19 pixels"),
    ]
    for images, error, message in cases:
        with pytest.raises(error, match=message):
            penumbra.save_exr(images, path)
        with pytest.raises(error, match=message):
            penumbra.save_png(images, tmp_path / "x.png")
    assert os.listdir(tmp_path) == []


def test_denoising_a_dict_needs_its_albedo_and_normal():
    out = penumbra.render(penumbra.loads(LIT), aovs=["depth", "albedo"], progress=False)
    # Refused before the library is looked for: the same error with or without it.
    with pytest.raises(ValueError, match="needs its albedo and normal"):
        penumbra._denoise.denoise_render(out)


def test_python_command_line_writes_the_cli_files_byte_for_byte(tmp_path, scene_file, missing_tool):
    exe = cli_binary()
    if exe is None:
        missing_tool("the penumbra binary is not built (cargo build)")
    for aovs, ext in [("albedo", "exr"), ("albedo,depth,object,samples", "png"), ("normal,variance", "exr")]:
        cli, py = tmp_path / f"cli.{ext}", tmp_path / f"py.{ext}"
        subprocess.run([str(exe), "render", str(scene_file), "--aov", aovs, "-o", str(cli), "-q"], check=True)
        r = python_render(str(scene_file), "--aov", aovs, "-o", str(py), "-q")
        assert r.returncode == 0, r.stderr
        assert py.read_bytes() == cli.read_bytes(), (aovs, ext)
        if ext == "png":
            for name in aovs.split(","):
                side = tmp_path / f"py.{name}.png"
                assert side.read_bytes() == (tmp_path / f"cli.{name}.png").read_bytes(), name
    # The beauty differs from its AOVs' (the test would pass on two copies of one file otherwise).
    assert (tmp_path / "py.png").read_bytes() != (tmp_path / "py.albedo.png").read_bytes()
    r = python_render(str(scene_file), "--aov", "albedo,colour", "-o", str(tmp_path / "bad.exr"))
    assert r.returncode == 1 and "unknown AOV `colour`" in r.stderr
    assert not (tmp_path / "bad.exr").exists()


def test_render_denoise_is_the_denoiser_on_the_render_features(oidn):
    scene = penumbra.loads(LIT)
    out = penumbra.render(scene, aovs=["depth"], denoise=True, progress=False)
    assert sorted(out) == ["albedo", "beauty", "depth", "normal", "raw"]
    plain = penumbra.render(scene, aovs=["albedo", "normal", "depth"], progress=False)
    for name in ["albedo", "normal", "depth"]:
        assert bits(out[name]) == bits(plain[name]), name
    assert bits(out["raw"]) == bits(plain["beauty"])
    want = penumbra.denoise(plain["beauty"], albedo=plain["albedo"], normal=plain["normal"])
    assert bits(out["beauty"]) == bits(want)
    assert not np.array_equal(out["beauty"], out["raw"])
    # Without aovs: the denoised image alone.
    alone = penumbra.render(scene, denoise=True, progress=False)
    assert isinstance(alone, np.ndarray) and bits(alone) == bits(want)


def test_python_command_line_denoises_as_the_cli(tmp_path, scene_file, oidn, missing_tool):
    exe = cli_binary()
    if exe is None:
        missing_tool("the penumbra binary is not built (cargo build)")
    cli, py = tmp_path / "cli.exr", tmp_path / "py.exr"
    subprocess.run([str(exe), "render", str(scene_file), "--denoise", "-o", str(cli), "-q"], check=True)
    r = python_render(str(scene_file), "--denoise", "-o", str(py), "-q")
    assert r.returncode == 0, r.stderr
    assert py.read_bytes() == cli.read_bytes()


def test_a_missing_denoiser_is_refused_before_rendering(tmp_path, scene_file, monkeypatch):
    # With PENUMBRA_OIDN_DIR set nowhere else is looked in: here, a folder without the library.
    monkeypatch.setenv("PENUMBRA_OIDN_DIR", str(tmp_path))

    def no_render(*args, **kwargs):
        raise AssertionError("rendered before the denoiser was loaded")

    monkeypatch.setattr(penumbra._penumbra, "render", no_render)
    with pytest.raises(RuntimeError, match="was not found") as e:
        penumbra.render(penumbra.loads(LIT), denoise=True, progress=False)
    assert str(tmp_path) in str(e.value)
    monkeypatch.undo()
    monkeypatch.setenv("PENUMBRA_OIDN_DIR", str(tmp_path))
    r = python_render(str(scene_file), "--denoise", "-o", str(tmp_path / "x.exr"))
    assert r.returncode == 1 and "was not found" in r.stderr, r.stderr
    assert not (tmp_path / "x.exr").exists()
