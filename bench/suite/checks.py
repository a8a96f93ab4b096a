"""Conventions checked by rendering, before any scene that depends on them (the suite runs
`run_all` for scenes with textures or an environment light; the result is cached per
renderer version and this file's text):

* `uv_orientation`: a 4x4 texture of four colour quadrants (red top-left, green top-right,
  blue bottom-left, white bottom-right, as the image is stored) on two quads facing the
  camera, one from `tritex` and one from an OBJ with `vt`, both with uv (0, 0) at the quad's
  bottom-left corner, under a constant white environment. Each quadrant of each quad must
  show the texel colour there in both renderers: penumbra's uv (0, 0) is the image's
  bottom-left; what the converter writes for Mitsuba (`meshes.write_ply`: v stored as 1 - v)
  must give Mitsuba the same picture.
* `envmap_orientation`: an environment map alone, seen through a 90-degree camera toward
  +X, at rotation 0 and 90 degrees: penumbra's image must match Mitsuba's `envmap` with
  to_world `rotate y angle` at the same angle, and be far from it at the opposite angle (the
  sign of the rotation).

    bench/.venv/bin/python bench/run_suite.py --checks     # runs them and prints the figures
"""

import hashlib
import json
import os

import numpy as np

from .scenes import SHARED, header

COLOURS = {"red": (1, 0, 0), "green": (0, 1, 0), "blue": (0, 0, 1), "white": (1, 1, 1)}
ENVMAP = os.path.join(SHARED, "envmaps", "royal_esplanade_1k.hdr")


def _render_both(text, path, spp, extra_mitsuba=None):
    """(penumbra image, Mitsuba image) of `.test` text written at `path`."""
    import mitsuba as mi

    from .render import VARIANT, MitsubaScene, mitsuba_module, penumbra_render
    from .testfile import parse
    from .to_mitsuba import convert

    with open(path, "w") as f:
        f.write(text)
    mitsuba_module(VARIANT)
    d = convert(mi, parse(text, path), spp, os.path.join(os.path.dirname(path), "mitsuba"))
    if extra_mitsuba:
        extra_mitsuba(mi, d)
    p = penumbra_render(path, spp, 1, 2)[0]
    m = MitsubaScene(d, 2).render(spp, 1, 2)[0]
    return p, m


def uv_orientation(work):
    """Asserts the texture orientation (see the module's doc); returns the quadrant colours."""
    import mitsuba as mi

    from .render import bitmap_pool

    os.makedirs(work, exist_ok=True)
    img = np.zeros((4, 4, 3), dtype=np.uint8)
    img[:2, :2] = (255, 0, 0)
    img[:2, 2:] = (0, 255, 0)
    img[2:, :2] = (0, 0, 255)
    img[2:, 2:] = (255, 255, 255)
    png = os.path.join(work, "quadrants.png")
    with bitmap_pool():
        mi.Bitmap(img, pixel_format=mi.Bitmap.PixelFormat.RGB).write(png)
    obj = os.path.join(work, "quad.obj")
    with open(obj, "w") as f:
        f.write("v 0.1 -1 0\nv 2.1 -1 0\nv 2.1 1 0\nv 0.1 1 0\n")
        f.write("vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n")
    w, h = 64, 32
    lines = header(w, h, (0, 0, 4), (0, 0, 0), (0, 1, 0), 2 * np.degrees(np.arctan(1.2 / 4)))
    lines += ["mipmap off", "envcolor 1 1 1", f"texture q {png} srgb clamp", "diffusemap q", "diffuse 1 1 1"]
    for x, y, u, v in ((-2.1, -1, 0, 0), (-0.1, -1, 1, 0), (-0.1, 1, 1, 1), (-2.1, 1, 0, 1)):
        lines.append(f"vertextex {x} {y} 0 {u} {v}")
    lines += ["tritex 0 1 2", "tritex 0 2 3", f"mesh {obj}"]
    p, m = _render_both("\n".join(lines) + "\n", os.path.join(work, "uv.test"), 16)
    want = {"top-left": "red", "top-right": "green", "bottom-left": "blue", "bottom-right": "white"}
    seen = {}
    for quad, x0 in (("tritex", -2.1), ("obj", 0.1)):
        for name, (du, dv) in {"top-left": (0.5, 1.5), "top-right": (1.5, 1.5), "bottom-left": (0.5, 0.5)}.items():
            x, y = x0 + du, -1 + dv
            px, py = int((x / 2.4 + 1) / 2 * w), int((1 - y / 1.2) / 2 * h)
            for who, im in (("penumbra", p), ("mitsuba", m)):
                c = im[py, px]
                got = min(COLOURS, key=lambda k, c=c: np.abs(c / max(c.max(), 1e-6) - COLOURS[k]).sum())
                seen[f"{who} {quad} {name}"] = got
                if got != want[name]:
                    raise AssertionError(f"uv orientation: {who} {quad} quad {name} shows {got}, not {want[name]}")
    return seen


def envmap_orientation(work):
    """Asserts the environment's orientation and rotation sign; returns the differences."""
    os.makedirs(work, exist_ok=True)
    out = {}
    for rot in (0, 90):
        lines = header(64, 32, (0, 0, 0), (1, 0, 0), (0, 1, 0), 90)
        lines += [f"envmap {ENVMAP} 1 {rot}"]
        text = "\n".join(lines) + "\n"
        p, m = _render_both(text, os.path.join(work, f"env{rot}.test"), 16)
        # Mitsuba's image under the envmap turned the other way (by 180 degrees at rotation 0).

        def turned(mi, d, rot=rot):
            d["environment"]["to_world"] = mi.ScalarTransform4f().rotate([0, 1, 0], -rot if rot else 180)

        wrong = _render_both(text, os.path.join(work, f"env{rot}_other.test"), 16, turned)[1]
        rel = float(np.mean(np.abs(p - m)) / np.mean(m))
        rel_wrong = float(np.mean(np.abs(p - wrong)) / np.mean(m))
        out[f"rotation {rot}"] = {"rel_diff": rel, "rel_diff_other_way": rel_wrong}
        if not (rel < 0.05 and rel_wrong > 4 * rel):
            raise AssertionError(f"envmap orientation at rotation {rot}: {out[f'rotation {rot}']}")
    return out


def run_all(cache, force=False):
    """Both checks, once per (penumbra version, Mitsuba version, this file): the figures, or
    AssertionError."""
    import mitsuba as mi

    from .render import penumbra_version

    with open(__file__, "rb") as f:
        key = hashlib.sha256(f"{penumbra_version()}\n{mi.__version__}\n".encode() + f.read()).hexdigest()[:16]
    marker = os.path.join(cache, "checks", f"passed-{key}.json")
    if os.path.exists(marker) and not force:
        with open(marker) as f:
            return json.load(f)
    work = os.path.join(cache, "checks")
    res = {"uv_orientation": uv_orientation(work), "envmap_orientation": envmap_orientation(work)}
    with open(marker, "w") as f:
        json.dump(res, f, indent=1)
    return res
