"""Writing rendered images: 8-bit PNG and float OpenEXR, as the ``penumbra`` CLI writes them."""

from __future__ import annotations

import os

import numpy as np

from . import _penumbra


def save_png(image: np.ndarray, path: str | os.PathLike, *, gamma: float = 1.0) -> None:
    """Writes float (height, width, 3) linear radiance as 8-bit PNG: encoded as c^(1/gamma),
    clamped to [0, 1], rounded, exactly as the ``penumbra`` CLI does. Atomic: the file is
    written under a temporary name, flushed and renamed."""
    _penumbra.save_png(image, os.fspath(path), float(gamma))


def save_exr(image: np.ndarray, path: str | os.PathLike) -> None:
    """Writes float (height, width, 3) linear radiance as an OpenEXR file (32-bit float B, G, R
    scanlines, no compression, values as they are: no gamma, no clamping), by the library's
    writer, as the ``penumbra`` CLI does. Atomic, as :func:`save_png`."""
    _penumbra.save_exr(image, os.fspath(path))
