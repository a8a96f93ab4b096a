"""The builder's appearance model (textures, material maps, texture coordinates, the
environment light, MIP mapping) against the same scenes in `.test` text, bit for bit."""

from __future__ import annotations

import math
import re
import struct
import textwrap
import zlib
from pathlib import Path

import numpy as np
import pytest

import penumbra


def bits(img: np.ndarray) -> bytes:
    return np.ascontiguousarray(img, dtype=np.float32).tobytes()


def write_png(path: Path, rgba: np.ndarray) -> None:
    """An 8-bit RGBA PNG of `rgba` (H, W, 4) uint8: signature, IHDR, one zlib IDAT with
    filter 0 on every row, IEND."""
    h, w, _ = rgba.shape

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    rows = b"".join(b"\x00" + rgba[y].astype(np.uint8).tobytes() for y in range(h))
    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(rows))
    png += chunk(b"IEND", b"")
    path.write_bytes(png)


def write_hdr(path: Path, rgb: np.ndarray) -> None:
    """A Radiance RGBE file of `rgb` (H, W, 3) floats > 0, flat (unencoded) scanlines, which
    readers take for widths under 8."""
    h, w, _ = rgb.shape
    assert w < 8
    out = bytearray(f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n".encode())
    for y in range(h):
        for x in range(w):
            m = float(rgb[y, x].max())
            mant, e = math.frexp(m)
            scale = mant * 256.0 / m
            out += bytes(int(c * scale) for c in rgb[y, x]) + bytes([e + 128])
    path.write_bytes(bytes(out))


def texture_image() -> np.ndarray:
    """128 x 64 texels (several to a pixel where the test scenes show them, so that MIP
    levels differ) varying in every channel, alpha below 0.4 in one corner (a cut-out)."""
    y, x = np.mgrid[0:64, 0:128]
    rgba = np.stack(
        [(x * 37) % 256, (y * 53) % 256, ((x ^ y) * 8) % 256, np.where((x < 40) & (y < 24), 40, 255)], axis=-1
    )
    return rgba.astype(np.uint8)


@pytest.fixture
def texture_png(tmp_path: Path) -> Path:
    p = tmp_path / "tex.png"
    write_png(p, texture_image())
    return p


QUAD_VERTICES = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float64)
QUAD_UVS = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
QUAD_FACES = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)


def textured_text(png: Path, mipmap: str) -> str:
    return textwrap.dedent(
        f"""\
        size 32 24
        spp 4
        maxdepth 3
        camera 0.3 0.2 3.2 0 0 -0.5 0 1 0 45
        mipmap {mipmap}
        point 1 1 3 2 2 2
        envcolor 0.2 0.3 0.4
        texture tex {png} srgb clamp
        texture data {png} linear mirror
        checkerboard check 1 0.2 0 0 0.3 1 4 2
        brdf pbr
        metallic 0.3
        roughness 0.5
        diffusemap tex
        roughnessmap data g
        metallicmap data b
        alphamap tex 0.4
        normalmap data
        vertextex -1 -1 0 0 0
        vertextex 1 -1 0 1 0
        vertextex 1 1 0 1 1
        vertextex -1 1 0 0 1
        tritex 0 1 2
        tritex 0 2 3
        diffusemap none
        roughnessmap none
        metallicmap none
        alphamap none
        normalmap none
        brdf phong
        metallic 0
        roughness 1
        diffuse 0.5 0.5 0.5
        specular 0.2 0.2 0.2
        shininess 20
        diffusemap check
        bumpmap data 0.05
        sphere 0 0 -1.5 1
        """
    )


def textured_builder(png: Path, mipmap: bool, *, loose: bool, alpha_cutoff: float = 0.4) -> penumbra.SceneBuilder:
    b = penumbra.SceneBuilder()
    b.size(32, 24).settings(spp=4, max_depth=3, mipmap=mipmap)
    b.camera(eye=(0.3, 0.2, 3.2), at=(0, 0, -0.5), up=(0, 1, 0), fovy=45)
    b.point_light((1, 1, 3), color=2.0)
    b.environment(color=(0.2, 0.3, 0.4))
    tex = b.texture(png, color_space="srgb", wrap="clamp")
    data = b.texture(png, color_space="linear", wrap="mirror")
    check = b.checkerboard((1, 0.2, 0), (0, 0.3, 1), checks=(4, 2))
    quad = b.material(
        brdf="pbr",
        metallic=0.3,
        roughness=0.5,
        diffuse_map=tex,
        roughness_map=data,
        roughness_channel="g",
        metallic_map=data,
        metallic_channel="b",
        alpha_map=tex,
        alpha_cutoff=alpha_cutoff,
        normal_map=data,
    )
    if loose:
        for f in QUAD_FACES:
            b.triangle(QUAD_VERTICES[f], material=quad, uvs=QUAD_UVS[f])
    else:
        # Per-corner uv indices, as OBJ's are.
        b.mesh(QUAD_VERTICES, QUAD_FACES, material=quad, uvs=QUAD_UVS[::-1].copy(), uv_indices=3 - QUAD_FACES)
    ball = b.material(diffuse=0.5, specular=0.2, shininess=20, diffuse_map=check, bump_map=data, bump_scale=0.05)
    b.sphere((0, 0, -1.5), 1.0, material=ball)
    return b


@pytest.mark.parametrize("mipmap", [True, False])
@pytest.mark.parametrize("loose", [True, False], ids=["triangles", "mesh"])
def test_textured_builder_scene_matches_the_text_bit_for_bit(texture_png, mipmap, loose):
    want = penumbra.render(penumbra.loads(textured_text(texture_png, "on" if mipmap else "off")), progress=False)
    scene = textured_builder(texture_png, mipmap, loose=loose).build()
    assert scene.info()["textures"] == 3
    got = penumbra.render(scene, progress=False)
    assert bits(got) == bits(want)
    # The maps matter: the image differs from the same scene without them.
    binding = re.compile(r"(diffuse|roughness|metallic|alpha|normal|bump)map ")
    plain = "\n".join(line for line in textured_text(texture_png, "on").splitlines() if not binding.match(line))
    assert bits(got) != bits(penumbra.render(penumbra.loads(plain), progress=False))


def test_textured_scene_pickles_and_its_cut_out_cuts(texture_png):
    import pickle

    scene = textured_builder(texture_png, True, loose=False).build()
    img = penumbra.render(scene, progress=False)
    again = pickle.loads(pickle.dumps(scene))
    assert again.content_hash == scene.content_hash
    assert bits(penumbra.render(again, progress=False)) == bits(img)

    # A cutoff of 0 cuts nothing: the corner of low alpha becomes opaque and the image changes.
    opaque = textured_builder(texture_png, True, loose=False, alpha_cutoff=0.0).build()
    assert bits(penumbra.render(opaque, progress=False)) != bits(img)
    # MIP mapping changes what the texels average to.
    no_mip = textured_builder(texture_png, False, loose=False).build()
    assert bits(penumbra.render(no_mip, progress=False)) != bits(img)


def scalar_maps_text(png: Path) -> str:
    return textwrap.dedent(
        f"""\
        size 24 18
        spp 4
        maxdepth 4
        camera 0.2 0.1 3 0 0 -0.5 0 1 0 45
        point 1 1 3 2 2 2
        envcolor 0.2 0.3 0.4
        texture data {png} linear repeat
        brdf pbr
        roughness 0.2
        ior 1.5
        transmission 0.5 0.5 0.5
        transmissionmap data g
        vertextex -1 -1 0 0 0
        vertextex 1 -1 0 1 0
        vertextex 1 1 0 1 1
        vertextex -1 1 0 0 1
        tritex 0 1 2
        tritex 0 2 3
        transmissionmap none
        transmission 0 0 0
        brdf phong
        roughness 1
        diffuse 0.3 0.3 0.3
        specular 0.6 0.6 0.6
        shininess 40
        shininessmap data b
        vertextex -2 -2 -1.5 0 0
        vertextex 2 -2 -1.5 1 0
        vertextex 2 2 -1.5 1 1
        vertextex -2 2 -1.5 0 1
        tritex 4 5 6
        tritex 4 6 7
        """
    )


def test_shininess_and_transmission_maps_match_the_text_bit_for_bit(texture_png):
    b = penumbra.SceneBuilder()
    b.size(24, 18).settings(spp=4, max_depth=4)
    b.camera(eye=(0.2, 0.1, 3), at=(0, 0, -0.5), up=(0, 1, 0), fovy=45)
    b.point_light((1, 1, 3), color=2.0)
    b.environment(color=(0.2, 0.3, 0.4))
    data = b.texture(texture_png, color_space="linear", wrap="repeat")
    glass = b.material(
        brdf="pbr", roughness=0.2, ior=1.5, transmission=0.5, transmission_map=data, transmission_channel="g"
    )
    for f in QUAD_FACES:
        b.triangle(QUAD_VERTICES[f], material=glass, uvs=QUAD_UVS[f])
    shiny = b.material(diffuse=0.3, specular=0.6, shininess=40, shininess_map=data, shininess_channel="b")
    # A textured quad behind the glass: a map applies only where there are texture coordinates.
    back = QUAD_VERTICES * (2, 2, 1) + (0, 0, -1.5)
    for f in QUAD_FACES:
        b.triangle(back[f], material=shiny, uvs=QUAD_UVS[f])
    with pytest.raises(ValueError, match="shininess_channel must be one of"):
        b.material(shininess_map=data, shininess_channel="x")
    text = scalar_maps_text(texture_png)
    got = penumbra.render(b.build(), progress=False)
    assert bits(got) == bits(penumbra.render(penumbra.loads(text), progress=False))
    # Each map matters: without either one the image differs.
    for command in ("transmissionmap data g", "shininessmap data b"):
        plain = penumbra.loads(text.replace(command + "\n", ""))
        assert bits(got) != bits(penumbra.render(plain, progress=False)), command


def test_environment_is_seen_where_the_camera_sees_the_sky(tmp_path):
    sky = np.full((3, 6, 3), 0.5)
    sky[0] = (1.0, 0.75, 0.5)  # a brighter top row
    hdr = tmp_path / "sky.hdr"
    write_hdr(hdr, sky)

    def builder(**env):
        b = penumbra.SceneBuilder()
        b.size(12, 8).settings(spp=2, max_depth=2)
        b.camera(eye=(0, 0, 5), at=(0, 0, 0), up=(0, 1, 0), fovy=30)
        b.sphere((0, 0, 0), 0.5, material=b.material(diffuse=0.8))
        b.environment(**env)
        return b

    img = penumbra.render(builder(color=(0.25, 0.5, 1.0)).build(), progress=False)
    # The corner pixels see nothing but the constant sky.
    assert np.allclose(img[0, 0], (0.25, 0.5, 1.0)) and np.allclose(img[-1, -1], (0.25, 0.5, 1.0))
    centre = img[4, 6]
    assert centre.min() > 0 and not np.allclose(centre, img[0, 0])  # the sphere, not the sky

    hidden = penumbra.render(builder(color=(0.25, 0.5, 1.0), visible=False).build(), progress=False)
    # Hidden, the camera sees black where it saw the sky, and the sphere as before.
    assert np.all(hidden[0, 0] == 0) and np.all(hidden[4, 6] == centre)

    mapped = penumbra.render(builder(path=hdr, scale=2.0, rotation=30.0).build(), progress=False)
    assert mapped[0, 0].min() > 0.5
    text = textwrap.dedent(
        f"""\
        size 12 8
        spp 2
        maxdepth 2
        camera 0 0 5 0 0 0 0 1 0 30
        diffuse 0.8 0.8 0.8
        sphere 0 0 0 0.5
        envmap {hdr} 2 30
        """
    )
    assert bits(mapped) == bits(penumbra.render(penumbra.loads(text), progress=False))


def test_appearance_arguments_are_checked(tmp_path, texture_png):
    b = penumbra.SceneBuilder()
    tex = b.texture(texture_png)
    bad_material = [
        (dict(metallic=1.5), ValueError, "metallic must be in"),
        (dict(opacity=-0.1), ValueError, "opacity must be in"),
        (dict(alpha_map=tex, alpha_cutoff=2.0), ValueError, "alpha_cutoff must be in"),
        (dict(alpha_map=tex, alpha_mode="clip"), ValueError, "alpha_mode must be one of"),
        (dict(roughness_map=tex, roughness_channel="x"), ValueError, "roughness_channel must be one of"),
        (dict(diffuse_map=7), ValueError, "no texture 7"),
        (dict(diffuse_map="tex"), TypeError, "texture index"),
        (dict(diffuse_map=-1), ValueError, "texture index"),
        (dict(bump_map=tex, bump_scale=float("nan")), ValueError, "bump_scale must be finite"),
        (dict(brdf="disney"), ValueError, "brdf must be one of"),
    ]
    for kwargs, error, message in bad_material:
        with pytest.raises(error, match=message):
            b.material(**kwargs)
    with pytest.raises(ValueError, match="unknown colour space"):
        b.texture(texture_png, color_space="rgb")
    with pytest.raises(ValueError, match="unknown wrap"):
        b.texture(texture_png, wrap="tile")
    with pytest.raises(FileNotFoundError):
        b.texture(tmp_path / "missing.png")
    corrupt = tmp_path / "corrupt.png"
    corrupt.write_bytes(texture_png.read_bytes()[:60])
    with pytest.raises(OSError, match="corrupt.png"):
        b.texture(corrupt)
    with pytest.raises(ValueError, match="checks must be positive"):
        b.checkerboard(1, 0, checks=0)
    with pytest.raises(ValueError, match="even must be finite and non-negative"):
        b.checkerboard((1, float("inf"), 0), 0)

    with pytest.raises(ValueError, match=r"uvs must have shape \(T, 2\)"):
        b.add_mesh(QUAD_VERTICES, QUAD_FACES, uvs=np.zeros((4, 3)))
    with pytest.raises(ValueError, match="one row per vertex"):
        b.add_mesh(QUAD_VERTICES, QUAD_FACES, uvs=np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"uv_indices\[0\].*out of range"):
        b.add_mesh(QUAD_VERTICES, QUAD_FACES, uvs=np.zeros((2, 2)), uv_indices=QUAD_FACES)
    with pytest.raises(ValueError, match="one row per face"):
        b.add_mesh(QUAD_VERTICES, QUAD_FACES, uvs=QUAD_UVS, uv_indices=QUAD_FACES[:1])
    with pytest.raises(ValueError, match=r"uvs\[1\] is not finite"):
        b.add_mesh(QUAD_VERTICES, QUAD_FACES, uvs=[[0, 0], [np.nan, 0], [0, 0], [0, 0]])
    with pytest.raises(ValueError, match="uv_indices needs uvs"):
        b.add_mesh(QUAD_VERTICES, QUAD_FACES, uv_indices=QUAD_FACES)
    with pytest.raises(ValueError, match=r"uvs must have shape \(3, 2\)"):
        b.triangle(QUAD_VERTICES[:3], uvs=QUAD_UVS)
    with pytest.raises(ValueError, match="uvs must be finite"):
        b.triangle(QUAD_VERTICES[:3], uvs=[[0, 0], [0, np.inf], [1, 1]])

    with pytest.raises(ValueError, match="a path or a color"):
        b.environment()
    with pytest.raises(ValueError, match="a path or a color"):
        b.environment(tmp_path / "sky.hdr", color=1.0)
    with pytest.raises(ValueError, match="color must be finite and non-negative"):
        b.environment(color=(-1, 0, 0))
    with pytest.raises(ValueError, match="scale must be non-negative"):
        b.environment(tmp_path / "sky.hdr", scale=-1.0)
    with pytest.raises(FileNotFoundError):
        b.environment(tmp_path / "sky.hdr")
    with pytest.raises(TypeError, match="mipmap must be a bool"):
        b.settings(mipmap="off")
    # Nothing refused was recorded: the builder still builds.
    b.size(4, 4).camera((0, 0, 3), (0, 0, 0), (0, 1, 0), 45)
    b.sphere((0, 0, 0), 1.0, material=b.material(diffuse_map=tex))
    assert b.build().info()["textures"] == 1
