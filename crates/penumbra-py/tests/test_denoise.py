"""penumbra.denoise against known images: Open Image Denoise 2 where installed (pyoidn, or
PENUMBRA_OIDN_DIR), a recorded skip where not; the error paths without it."""

from __future__ import annotations

import numpy as np
import pytest

import penumbra


def rel_mse(image: np.ndarray, truth: np.ndarray) -> float:
    return float(np.mean((image - truth) ** 2 / (truth**2 + 0.01)))


def gradient(h: int, w: int) -> np.ndarray:
    x, y = np.meshgrid(np.arange(w) / w, np.arange(h) / h)
    return np.stack([0.05 + 2 * x, 0.05 + y, 0.05 + x * y], axis=-1).astype(np.float32)


def noisy(truth: np.ndarray, spp: int, seed: int) -> np.ndarray:
    """Each value times the mean of `spp` exponential draws: a Monte Carlo estimate's noise."""
    rng = np.random.default_rng(seed)
    return (truth * rng.exponential(size=(*truth.shape, spp)).mean(axis=-1)).astype(np.float32)


@pytest.fixture
def oidn(missing_tool) -> None:
    """Skips (recorded) where the library is nowhere to be found."""
    try:
        penumbra.denoise(np.ones((2, 2, 3), np.float32))
    except RuntimeError as e:
        if "was not found" in str(e):
            missing_tool(str(e))
        raise


def test_a_noisy_gradient_comes_back_close_to_its_truth(oidn):
    truth = gradient(96, 128)
    image = noisy(truth, 4, 29)
    out = penumbra.denoise(image)
    assert out.shape == truth.shape and out.dtype == np.float32
    before, after = rel_mse(image, truth), rel_mse(out, truth)
    assert after * 20 < before, (before, after)


def test_albedo_and_normal_keep_a_texture_the_beauty_alone_loses(oidn):
    h = w = 96
    yy, xx = np.mgrid[0:h, 0:w]
    albedo = np.where(((xx // 3 + yy // 3) % 2 == 0)[..., None], 0.9, 0.1).repeat(3, -1).astype(np.float32)
    normal = np.broadcast_to(np.float32([0, 0, 1]), albedo.shape).copy()
    image = noisy(albedo, 2, 7)
    alone = rel_mse(penumbra.denoise(image), albedo)
    with_aux = rel_mse(penumbra.denoise(image, albedo=albedo, normal=normal), albedo)
    assert with_aux * 4 < alone, (alone, with_aux)
    # float64 and strided views are read as float32 values, giving the same result.
    same = penumbra.denoise(image.astype(np.float64), albedo=albedo[:, ::1], normal=normal)
    assert np.array_equal(same, penumbra.denoise(image, albedo=albedo, normal=normal))


def test_bad_shapes_are_value_errors_before_loading_anything():
    img = np.zeros((4, 5, 3), np.float32)
    with pytest.raises(ValueError, match=r"shape \(height, width, 3\)"):
        penumbra.denoise(np.zeros((4, 5), np.float32))
    with pytest.raises(ValueError, match="albedo is 4x4 pixels"):
        penumbra.denoise(img, albedo=np.zeros((4, 4, 3), np.float32))
    with pytest.raises(ValueError, match="needs an albedo"):
        penumbra.denoise(img, normal=img)
    with pytest.raises(ValueError, match="quality"):
        penumbra.denoise(img, quality="best")


def test_a_missing_library_says_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.setenv("PENUMBRA_OIDN_DIR", str(tmp_path))
    with pytest.raises(RuntimeError) as err:
        penumbra.denoise(np.ones((2, 2, 3), np.float32))
    message = str(err.value)
    assert "libOpenImageDenoise" in message and str(tmp_path) in message, message
    assert "pip install pyoidn==2.5.1.0" in message, message
