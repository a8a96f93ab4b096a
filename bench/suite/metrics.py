"""Error and efficiency of one render against the reference.

relMSE = mean over pixels and channels of (x - ref)^2 / (ref^2 + 1e-2): the squared error
relative to the reference's square, with 1e-2 keeping dark pixels from dominating (the form
used in the denoising and path-guiding literature). Efficiency = 1 / (relMSE x render
seconds): halving either doubles it; at equal efficiency two renderers reach the same error in
the same time."""

import numpy as np

EPS = 1e-2


def rel_mse(img, ref):
    return float(np.mean((img - ref) ** 2 / (ref * ref + EPS)))


def efficiency(rel_mse_value, seconds):
    return 1.0 / (rel_mse_value * seconds) if rel_mse_value > 0 and seconds > 0 else float("nan")


def median(values):
    return float(np.median(np.asarray(values, dtype=np.float64)))
