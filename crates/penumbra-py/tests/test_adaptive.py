"""Adaptive sampling from Python (docs/adaptive.md): render(noise_target=...) stops pixels at
their own counts, the same bits for any thread count, and refuses bad settings first."""

from __future__ import annotations

import numpy as np
import pytest

import penumbra

UNEVEN = """size 24 18
sampler sobol
camera 0 1 4 0 0 0 0 1 0 45
integrator pathtracer
nexteventestimation mis
maxdepth 4
spp 128
diffuse 0.7 0.7 0.7
vertex -3 -1 -3
vertex 3 -1 -3
vertex 3 -1 3
vertex -3 -1 3
tri 0 1 2
tri 0 2 3
diffuse 0 0 0
transmission 1 1 1
ior 1.5
sphere 0.6 -0.4 0 0.5
transmission 0 0 0
emission 30 30 30
sphere -0.5 1.2 0 0.1
"""


def test_pixels_stop_at_their_own_counts_and_threads_do_not_matter():
    scene = penumbra.loads(UNEVEN)
    one = penumbra.render(scene, noise_target=0.1, aovs=["samples"], threads=1, progress=False)
    two = penumbra.render(scene, noise_target=0.1, aovs=["samples"], threads=2, progress=False)
    counts = one["samples"]
    assert counts.dtype == np.uint32 and counts.min() < 128 and counts.max() == 128
    assert np.array_equal(one["beauty"].view(np.uint32), two["beauty"].view(np.uint32))
    assert np.array_equal(counts, two["samples"])


def test_bad_settings_are_refused_before_rendering():
    scene = penumbra.loads(UNEVEN)
    for bad in (0.0, 1.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="noise_target must be a relative error above 0 and below 1"):
            penumbra.render(scene, noise_target=bad, progress=False)
    with pytest.raises(ValueError, match=r"\(64\) is more than the maximum \(32\)"):
        penumbra.render(scene, noise_target=0.1, min_spp=64, max_spp=32, progress=False)
    with pytest.raises(ValueError, match="need noise_target"):
        penumbra.render(scene, max_spp=32, progress=False)
    with pytest.raises(ValueError, match="one setting"):
        penumbra.render(scene, noise_target=0.1, spp=64, max_spp=32, progress=False)
