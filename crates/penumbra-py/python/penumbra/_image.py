"""Writing rendered images: 8-bit PNG and float OpenEXR, as the ``penumbra`` CLI writes them."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np

from . import _penumbra


def save_png(image: np.ndarray | Mapping[str, np.ndarray], path: str | os.PathLike, *, gamma: float = 1.0) -> None:
    """Writes float (height, width, 3) linear radiance as 8-bit PNG: encoded as c^(1/gamma),
    clamped to [0, 1], rounded, exactly as the ``penumbra`` CLI does. Atomic: the file is
    written under a temporary name, flushed and renamed.

    Given the dict that ``penumbra.render(..., aovs=[...])`` returns, writes its beauty to
    ``path`` and each AOV beside it as ``OUT.NAME.png`` (``OUT`` the name without ``.png``),
    mapped to 8 bits as docs/aovs.md states: the files ``penumbra render --aov`` writes, byte
    for byte (a ``"raw"`` beauty is not written, as the CLI writes none)."""
    if isinstance(image, Mapping):
        _penumbra.save_aovs(dict(image), os.fspath(path), "png", float(gamma))
    else:
        _penumbra.save_png(image, os.fspath(path), float(gamma))


def save_exr(image: np.ndarray | Mapping[str, np.ndarray], path: str | os.PathLike) -> None:
    """Writes float (height, width, 3) linear radiance as an OpenEXR file (32-bit float B, G, R
    scanlines, no compression, values as they are: no gamma, no clamping), by the library's
    writer, as the ``penumbra`` CLI does. Atomic, as :func:`save_png`.

    Given the dict that ``penumbra.render(..., aovs=[...])`` returns (``"beauty"``, AOVs by
    name, and ``"raw"`` after denoising), writes one EXR of named channels: the beauty as
    ``R, G, B``, each AOV as its layer (``albedo.R/G/B``, ``depth.Z``, ids and sample counts
    as UINT ``object.id``, ``samples.N``, ...; docs/aovs.md) and ``raw.R/G/B``: the file
    ``penumbra render --aov`` writes, byte for byte. Float planes may be float32 or float64
    (rounded to float32); ids and counts must be uint32. Unknown names and arrays of another
    shape raise ``ValueError`` before anything is written."""
    if isinstance(image, Mapping):
        _penumbra.save_aovs(dict(image), os.fspath(path), "exr", 1.0)
    else:
        _penumbra.save_exr(image, os.fspath(path))
