"""The one known difference of the `metals` scene's conversion, computed independently of both
renderers: a white metal's directional albedo E(mu) = integral of f cos over the hemisphere,
with f = F D G / (4 cos_o cos_i), F = 1 (a white metal's Schlick Fresnel with F0 = 1), GGX D
with alpha = roughness^2, and G either glTF's (penumbra's) height-correlated Smith
G2 = 1 / (1 + Lambda(wo) + Lambda(wi)) or Mitsuba's separable G1(wo) G1(wi) =
1 / ((1 + Lambda(wo)) (1 + Lambda(wi))), which is never larger. Midpoint quadrature over the
half vector in GGX's own variables (so that narrow lobes are resolved), checked against Monte
Carlo to four digits.

It also checks that Mitsuba's `principled` (metallic 1) is that separable BRDF with Schlick
F0 = base colour at the half vector, by evaluating the plugin itself at random directions.

    bench/.venv/bin/python bench/suite/smith.py
"""

import numpy as np

ROUGHNESS = (0.15, 0.3, 0.5, 0.7)


def ggx_d(cos_h, alpha):
    a2 = alpha * alpha
    return a2 / (np.pi * (cos_h * cos_h * (a2 - 1) + 1) ** 2)


def ggx_lambda(cos, alpha):
    t2 = np.maximum(1 - cos * cos, 0) / (cos * cos)
    return (np.sqrt(1 + alpha * alpha * t2) - 1) / 2


def brdf(wo, wi, alpha, base=1.0, correlated=True):
    """f (no cosine) of a metal in the local frame (z up), Schlick F0 = base at wo.h."""
    h = wo + wi
    h = h / np.linalg.norm(h, axis=-1, keepdims=True)
    lo, li = ggx_lambda(wo[..., 2], alpha), ggx_lambda(wi[..., 2], alpha)
    g = 1 / (1 + lo + li) if correlated else 1 / ((1 + lo) * (1 + li))
    cos_oh = np.clip(np.sum(wo * h, axis=-1), 0, 1)
    f = base + (1 - base) * (1 - cos_oh) ** 5
    return f * ggx_d(h[..., 2], alpha) * g / (4 * wo[..., 2] * wi[..., 2])


def albedo(mu, alpha, correlated, n=1000):
    """E(mu) of a white metal by midpoint quadrature over the half vector, in the variables
    (u, phi) where GGX's D cos_h dw_h is du dphi / (2 pi) (tan^2 theta_h = alpha^2 u / (1 - u)):
    E = integral of G (wo.h) / (cos_o cos_h) over h with wo.h > 0 and wi above the surface."""
    u = (np.arange(n) + 0.5) / n
    p = (np.arange(2 * n) + 0.5) / (2 * n) * 2 * np.pi
    uu, pp = np.meshgrid(u, p, indexing="ij")
    cos_h = 1 / np.sqrt(1 + alpha * alpha * uu / (1 - uu))
    sin_h = np.sqrt(1 - cos_h * cos_h)
    h = np.stack([sin_h * np.cos(pp), sin_h * np.sin(pp), cos_h], axis=-1)
    wo = np.array([np.sqrt(1 - mu * mu), 0.0, mu])
    oh = h @ wo
    wi = 2 * oh[..., None] * h - wo
    ok = (oh > 0) & (wi[..., 2] > 1e-9)
    ci = np.where(ok, wi[..., 2], 1.0)
    lo, li = ggx_lambda(mu, alpha), ggx_lambda(ci, alpha)
    g = 1 / (1 + lo + li) if correlated else 1 / ((1 + lo) * (1 + li))
    return float(np.sum(np.where(ok, g * oh / (mu * cos_h), 0.0)) / (n * 2 * n))


def table():
    rows = []
    for r in ROUGHNESS:
        a = r * r
        for mu in (1.0, 0.7, 0.4, 0.2):
            e2, e1 = albedo(mu, a, True), albedo(mu, a, False)
            rows.append((r, mu, e2, e1, e1 / e2 - 1))
    return rows


def disk_average(alpha, correlated, m=32, n=300):
    """E averaged over a sphere's silhouette as a camera sees it (mu = cos theta_o has density
    2 mu over the disk): what a sphere's mean shows under uniform light."""
    mu = (np.arange(m) + 0.5) / m
    return float(np.sum([albedo(x, alpha, correlated, n) * 2 * x for x in mu]) / m)


def mitsuba_principled_check(samples=2000, seed=3):
    """Max relative deviation of Mitsuba's principled (metallic 1) eval from `brdf` with the
    separable G (and from the height-correlated one, for contrast), per roughness."""
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    rng = np.random.default_rng(seed)
    base = np.array([1.0, 0.78, 0.34])
    out = {}
    for r in ROUGHNESS:
        b = mi.load_dict(
            {
                "type": "principled",
                "base_color": {"type": "rgb", "value": base.tolist()},
                "metallic": 1.0,
                "roughness": r,
            }
        )
        dev_sep, dev_cor = [], []
        for _ in range(samples):
            v = rng.normal(size=(2, 3))
            v[:, 2] = np.abs(v[:, 2]) + 0.05
            wo, wi = v / np.linalg.norm(v, axis=1, keepdims=True)
            si = mi.SurfaceInteraction3f()
            si.wi = mi.Vector3f(*wo)
            si.n = si.sh_frame.n = mi.Normal3f(0, 0, 1)
            m = np.array(b.eval(mi.BSDFContext(), si, mi.Vector3f(*wi)))  # f cos(wi)
            want_sep = np.array([brdf(wo, wi, r * r, c, False) for c in base]) * wi[2]
            want_cor = np.array([brdf(wo, wi, r * r, c, True) for c in base]) * wi[2]
            if want_sep.max() > 1e-3:
                dev_sep.append(np.max(np.abs(m / want_sep - 1)))
                dev_cor.append(np.max(np.abs(m / want_cor - 1)))
        out[r] = (max(dev_sep), float(np.median(dev_cor)))
    return out


if __name__ == "__main__":
    print("white metal directional albedo E(mu): height-correlated (glTF, penumbra) vs separable (Mitsuba)")
    print("| roughness | mu = cos theta_o | E correlated | E separable | separable / correlated - 1 |")
    print("|---:|---:|---:|---:|---:|")
    for r, mu, e2, e1, d in table():
        print(f"| {r} | {mu} | {e2:.4f} | {e1:.4f} | {d * 100:+.2f} % |")
    print("\nAveraged over a sphere's disk (density 2 mu), uniform light:")
    for r in ROUGHNESS:
        e2, e1 = disk_average(r * r, True), disk_average(r * r, False)
        print(
            f"  roughness {r}: correlated {e2:.4f}, separable {e1:.4f}, "
            f"separable / correlated - 1 = {(e1 / e2 - 1):+.2%}"
        )
    print("\nMitsuba principled (metallic 1) eval against the separable formula (max rel dev) and the")
    print("height-correlated one (median rel dev), 2000 random direction pairs each:")
    for r, (sep, cor) in mitsuba_principled_check().items():
        print(f"  roughness {r}: separable max {sep:.2e}, correlated median {cor:.3%}")
