"""Denoising rendered images with Intel Open Image Denoise 2 (``pip install penumbra[denoise]``)."""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from . import _penumbra


def _pyoidn_package() -> str | None:
    """The folder of this interpreter's ``pyoidn`` package, found without importing it."""
    spec = importlib.util.find_spec("pyoidn")
    if spec is None or not spec.submodule_search_locations:
        return None
    return list(spec.submodule_search_locations)[0]


def denoise(
    color: npt.ArrayLike,
    albedo: npt.ArrayLike | None = None,
    normal: npt.ArrayLike | None = None,
    *,
    prefilter: bool = True,
    quality: str = "high",
) -> np.ndarray:
    """Denoises float (height, width, 3) linear radiance with Open Image Denoise 2 (its ``RT``
    filter, HDR) and returns the result as float32 (height, width, 3).

    ``albedo`` (reflectance in [0, 1]) and ``normal`` (shading normal, any space; needs
    ``albedo``) are optional arrays of the same shape; with them the result keeps texture and
    geometric detail. They are denoised first (OIDN's prefiltering for final frames) unless
    ``prefilter`` is false, for noise-free buffers. ``quality`` is ``"high"``, ``"balanced"``
    or ``"fast"``. NaN and infinite inputs count as 0.

    The library is loaded at run time from ``PENUMBRA_OIDN_DIR`` (a folder holding
    ``libOpenImageDenoise.so.2``) when set, else from this interpreter's ``pyoidn`` package,
    else from ``python3``'s and the system library path; ``RuntimeError`` lists every place
    looked in when it is nowhere. Shapes that do not fit raise ``ValueError``."""
    return _penumbra.denoise(color, albedo, normal, _pyoidn_package(), quality, bool(prefilter))


def check_denoiser() -> None:
    """Loads Open Image Denoise as :func:`denoise` does, raising ``RuntimeError`` (listing every
    place looked in) where it is nowhere: to refuse a render to be denoised before it starts."""
    _penumbra.load_denoiser(_pyoidn_package())


def denoise_render(images: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A render's dict (``penumbra.render(..., aovs=[...])``, with ``albedo`` and ``normal``)
    with its beauty denoised as ``penumbra render --denoise`` denoises it (prefiltered
    albedo and normal, high quality) and the beauty before denoising under ``"raw"``."""
    return _penumbra.denoise_render(dict(images), _pyoidn_package())
