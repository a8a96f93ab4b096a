"""Rendering a :class:`Scene`: the whole image, or the per-pass sums of a tile that a
distributed render adds up."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _penumbra
from ._denoise import check_denoiser, denoise_render
from ._scene import Scene, native_scene


def render(
    scene: Scene,
    *,
    spp: int | None = None,
    seed: int = 0,
    threads: int | None = None,
    progress: bool = True,
    max_memory: int | None = _penumbra.DEFAULT_MAX_MEMORY,
    aovs: Sequence[str] | None = None,
    noise_target: float | None = None,
    min_spp: int | None = None,
    max_spp: int | None = None,
    denoise: bool = False,
    device: str = "cpu",
) -> np.ndarray | dict[str, np.ndarray]:
    """Renders ``scene``: float32 (height, width, 3) linear radiance; with ``aovs``, a dict.

    ``aovs`` names arbitrary output variables to make beside the beauty (``albedo``,
    ``normal``, ``depth``, ``position``, ``object``, ``material``, ``primitive``, ``samples``,
    ``variance``; defined in docs/aovs.md); the result is then a dict of numpy arrays keyed
    by those names and ``beauty``: three-channel AOVs (h, w, 3), the others (h, w); ids and
    sample counts uint32, the rest float32. An unknown name raises ``ValueError`` before
    rendering.

    ``spp`` overrides the scene's samples per pixel; ``seed`` picks the sample pattern;
    ``threads`` defaults to all cores (the image does not depend on it). A progress bar is
    drawn on stderr when it is a terminal and ``progress`` is true. The GIL is released while
    rendering; Ctrl-C stops the render within a tile and raises ``KeyboardInterrupt``.

    ``noise_target`` turns on adaptive sampling (docs/adaptive.md): each pixel stops once the
    estimated RMS relative error of its 3x3 neighbourhood is below it (``0 < noise_target <
    1``), after at least ``min_spp`` samples (default 32) and at most ``max_spp`` (default:
    ``spp`` or the scene's; not both); the ``samples`` AOV then holds each pixel's count. Out
    of range settings raise ``ValueError`` before rendering.

    ``denoise`` denoises the beauty with Open Image Denoise 2 as ``penumbra render --denoise``
    does (:func:`penumbra.denoise` with the render's own albedo and normal, prefiltered): the
    result is the denoised image, or with ``aovs`` the dict with the denoised ``beauty``, the
    beauty before denoising under ``"raw"``, and ``albedo`` and ``normal`` beside the AOVs
    asked for. The library is loaded before rendering: where it is missing, ``RuntimeError``
    (listing where it was looked for) comes first.

    An image whose render buffers (48 bytes a pixel) would take more than ``max_memory`` bytes
    (default :data:`penumbra.DEFAULT_MAX_MEMORY`, 4 GiB; ``None`` for no limit) raises
    ``ValueError`` before anything is allocated, naming the scene's ``size`` line when it came
    from a file.

    ``device`` is where it renders, as ``penumbra render --device`` (docs/gpu.md): ``"cpu"``;
    ``"gpu"``, the GPU path tracer (a hardware adapter, else a CPU Vulkan one such as
    lavapipe), with ``aovs`` and ``denoise`` as on the CPU, where what the GPU lacks (a
    feature of the scene, or ``noise_target``) raises ``ValueError`` and a missing adapter or a device
    failure ``RuntimeError``; ``"auto"``, a hardware GPU where the scene allows it, else the
    CPU with a ``RuntimeWarning`` saying why. The GPU image equals the CPU's in expectation,
    not bit for bit; ``threads`` and Ctrl-C apply to the CPU only.
    """
    limit = memory_limit(max_memory)
    names = None if aovs is None else aov_names(aovs)
    if denoise:
        check_denoiser()
    out = _penumbra.render(
        native_scene(scene),
        spp,
        int(seed),
        threads,
        bool(progress),
        limit,
        _penumbra.aov_list(names or [], True) if denoise else names,
        None if noise_target is None else float(noise_target),
        min_spp,
        max_spp,
        str(device),
    )
    if not denoise:
        return out
    out = denoise_render(out)
    return out if names is not None else out["beauty"]


def aov_names(aovs: Any) -> list[str]:
    """``aovs`` as a list of names: a sequence of strings (a lone string is refused, as
    ``"albedo"`` would otherwise read as six one-letter names)."""
    if isinstance(aovs, str) or not all(isinstance(a, str) for a in aovs):
        raise TypeError(f"aovs must be a sequence of names, got {aovs!r}")
    return list(aovs)


def memory_limit(max_memory: Any) -> int | None:
    """``max_memory`` as the extension takes it: bytes, or ``None`` for no limit."""
    limit = None if max_memory is None else int(max_memory)
    if limit is not None and limit < 0:
        raise ValueError(f"max_memory must be a number of bytes (or None for no limit), got {max_memory!r}")
    return limit


def passes(spp: int) -> list[tuple[int, int]]:
    """The canonical passes (start, end) of a render of ``spp`` samples per pixel."""
    return _penumbra.passes(int(spp))


def render_tile_sums(
    scene: Scene,
    *,
    x0: int,
    y0: int,
    x1: int,
    y1: int,
    sample_start: int,
    sample_end: int,
    spp: int,
    seed: int = 0,
    threads: int | None = None,
    aovs: Sequence[str] | None = None,
    active: np.ndarray | None = None,
) -> tuple[np.ndarray, int] | tuple[np.ndarray, int, tuple[np.ndarray, np.ndarray | None]]:
    """Per-pass sums of the samples [sample_start, sample_end) of the tile [x0, x1) x [y0, y1):
    float64 (passes, y1 - y0, x1 - x0, 3), and the rays traced. The range must be whole
    canonical passes (:func:`passes`). Add them with :class:`Accumulator` pass by pass, in
    order, to reproduce :func:`render` bit for bit.

    With ``aovs`` (names, as :func:`render` takes them) a third element holds the AOVs' sums:
    ``(values, ids)``, float64 (passes, rows, columns, k) and, when the range starts at sample
    0 and an id is asked for, uint32 (rows, columns, 3) (else ``None``), for
    ``Accumulator.add(x0, y0, sums[p], aov_values=values[p], ids=ids if p == 0 else None)``.

    ``active`` (bool (y1 - y0, x1 - x0); ``None``: all) samples only the pixels it marks, as
    adaptive sampling does with those that have not stopped: the others' sums stay 0 (and so
    do their AOV sums).

    Everything after the scene is keyword-only: the eight integers are too easy to pass in
    the wrong order."""
    return _penumbra.render_tile_sums(
        native_scene(scene),
        x0=x0,
        y0=y0,
        x1=x1,
        y1=y1,
        sample_start=sample_start,
        sample_end=sample_end,
        spp=spp,
        seed=seed,
        threads=threads,
        aovs=None if aovs is None else aov_names(aovs),
        active=active,
    )
