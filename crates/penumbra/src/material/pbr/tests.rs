//! Tests of the glTF material against its specification, transcribed again here in f64 (glTF
//! 2.0 Appendix B and `KHR_materials_transmission`'s BTDF), integrated by quadrature.
use super::*;
use crate::math::orthonormal_basis;
use crate::sampling::warp::to_world;
use crate::sampling::Pcg32;
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::PI;

fn surface(base: Vec3, metallic: f32, roughness: f32, transmission: f32) -> PbrSurface {
    PbrSurface {
        base_color: base,
        metallic,
        roughness,
        transmission,
        ior: 1.5,
    }
}

/// The spec's BSDF times |N.L|, for the shading normal +z, `v` toward the viewer (above) and
/// `l` toward the light. `smooth` leaves out the specular and transmission lobes (their limit
/// for roughness 0 is a delta, see [`smooth_delta_energy`]).
fn spec_f_cos(p: &PbrSurface, v: DVec3, l: DVec3, smooth: bool) -> DVec3 {
    let chi = |x: f64| if x > 0.0 { 1.0 } else { 0.0 };
    let base = p.base_color.as_dvec3();
    let (metallic, transmission) = (p.metallic as f64, p.transmission as f64);
    let alpha = (p.roughness as f64).powi(2);
    let a2 = alpha * alpha;
    let d = |nh: f64| a2 * chi(nh) / (PI * (nh * nh * (a2 - 1.0) + 1.0).powi(2));
    let ior = p.ior as f64;
    let dielectric_f0 = ((1.0 - ior) / (1.0 + ior)).powi(2);
    let (nv, nl) = (v.z, l.z);
    let f = if nl > 0.0 {
        let h = (l + v).normalize();
        let fresnel_w = (1.0 - v.dot(h).abs()).powi(5);
        // Vis = G / (4 |N.L| |N.V|), the height-correlated Smith joint form.
        let vis = chi(h.dot(l)) * chi(h.dot(v))
            / (2.0
                * (nv.abs() * (a2 + (1.0 - a2) * nl * nl).sqrt()
                    + nl.abs() * (a2 + (1.0 - a2) * nv * nv).sqrt()));
        let specular_brdf = if smooth { 0.0 } else { vis * d(h.z) };
        let diffuse_brdf = base / PI;
        // mix(diffuse_brdf, specular_btdf * baseColor, transmission): the BTDF is zero above.
        let base_layer = diffuse_brdf * (1.0 - transmission);
        let dielectric_fresnel = dielectric_f0 + (1.0 - dielectric_f0) * fresnel_w;
        let dielectric_brdf = base_layer.lerp(DVec3::splat(specular_brdf), dielectric_fresnel);
        let metal_fresnel = base + (DVec3::ONE - base) * fresnel_w;
        let metal_brdf = metal_fresnel * specular_brdf;
        dielectric_brdf.lerp(metal_brdf, metallic)
    } else if nl < 0.0 && !smooth {
        // H_T = normalize(V - 2 (N.L) N + L): the half vector of V and L mirrored; the step
        // functions on the mirrored L (see the module's notes).
        let l_mirror = l - DVec3::Z * (2.0 * nl);
        let ht = (v + l_mirror).normalize();
        let vis_t = chi(ht.dot(l_mirror)) * chi(ht.dot(v))
            / ((nl.abs() + (a2 + (1.0 - a2) * nl * nl).sqrt())
                * (nv.abs() + (a2 + (1.0 - a2) * nv * nv).sqrt()));
        let specular_btdf = vis_t * d(ht.z);
        let fresnel_w = (1.0 - v.dot(ht).abs()).powi(5);
        let dielectric_fresnel = dielectric_f0 + (1.0 - dielectric_f0) * fresnel_w;
        // fresnel_mix(base = specular_btdf * baseColor * transmission, layer = specular_brdf,
        // zero below); the metal transmits nothing.
        let dielectric_btdf = base * (specular_btdf * transmission * (1.0 - dielectric_fresnel));
        dielectric_btdf * (1.0 - metallic)
    } else {
        DVec3::ZERO
    };
    f * nl.abs()
}

/// The reflected and transmitted energy of the delta lobes of a smooth surface at `cos_o`:
/// the spec's specular lobes as alpha goes to 0 (D Vis |N.L| tends to a delta with unit
/// weight, H to N), so the Fresnel terms are taken at N.V.
fn smooth_delta_energy(p: &PbrSurface, cos_o: f64) -> (DVec3, DVec3) {
    let base = p.base_color.as_dvec3();
    let (metallic, transmission) = (p.metallic as f64, p.transmission as f64);
    let fresnel_w = (1.0 - cos_o).powi(5);
    let dielectric_fresnel = 0.04 + 0.96 * fresnel_w;
    let metal_fresnel = base + (DVec3::ONE - base) * fresnel_w;
    let reflected = DVec3::splat(dielectric_fresnel).lerp(metal_fresnel, metallic);
    let transmitted = base * ((1.0 - dielectric_fresnel) * transmission * (1.0 - metallic));
    (reflected, transmitted)
}

/// Calls `visit(w, dA)` for the nodes of a quadrature over the unit sphere: polar coordinates
/// (psi, phi) about unit `c`, the midpoint rule in (s, phi) where s(psi) = (1 - L) psi / pi +
/// L (2 / pi) atan(tan(psi / 2) / beta) with L = 1/2: half the radial nodes spread evenly, half
/// packed within a few `beta` of `c`, where a lobe of that width peaks.
fn sphere_quadrature(
    c: DVec3,
    beta: f64,
    n_s: usize,
    n_phi: usize,
    mut visit: impl FnMut(DVec3, f64),
) {
    let lambda = 0.5;
    let s_of = |psi: f64| {
        (1.0 - lambda) * psi / PI + lambda * 2.0 / PI * ((psi / 2.0).tan() / beta).atan()
    };
    let ds_dpsi = |psi: f64| {
        let t2 = (psi / 2.0).tan().powi(2);
        (1.0 - lambda) / PI + lambda / PI * beta * (1.0 + t2) / (beta * beta + t2)
    };
    let (t, b) = orthonormal_basis(c.as_vec3());
    let (t, b) = (t.as_dvec3(), b.as_dvec3());
    let dphi = 2.0 * PI / n_phi as f64;
    for k in 0..n_s {
        let s = (k as f64 + 0.5) / n_s as f64;
        let (mut lo, mut hi) = (0.0, PI);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if s_of(mid) < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let psi = 0.5 * (lo + hi);
        let area = psi.sin() / ds_dpsi(psi) / n_s as f64 * dphi;
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) * dphi;
            let w = c * psi.cos() + (t * phi.cos() + b * phi.sin()) * psi.sin();
            visit(w, area);
        }
    }
}

/// Integrates `g` over the sphere with two quadratures: about the mirror direction of `wo`
/// for the upper hemisphere, about `-wo` for the lower one (the peaks of the reflection and
/// transmission lobes of width about 2 alpha).
fn lobe_quadrature(wo: DVec3, alpha: f64, mut visit: impl FnMut(DVec3, f64)) {
    let beta = alpha.max(1e-3);
    let (n_s, n_phi) = (600, 256);
    let mirror = DVec3::new(-wo.x, -wo.y, wo.z);
    sphere_quadrature(mirror, beta, n_s, n_phi, |w, a| {
        if w.z > 0.0 {
            visit(w, a)
        }
    });
    sphere_quadrature(-wo, beta, n_s, n_phi, |w, a| {
        if w.z < 0.0 {
            visit(w, a)
        }
    });
}

/// Local direction at cosine `cos` to the normal, in the xz plane.
fn at_cos(cos: f64) -> DVec3 {
    DVec3::new((1.0 - cos * cos).max(0.0).sqrt(), 0.0, cos)
}

/// The directional albedo by the spec, per channel: quadrature of f |cos| plus the delta lobes.
fn spec_albedo(p: &PbrSurface, cos_o: f64) -> DVec3 {
    let smooth = (p.roughness as f64).powi(2) < 1e-3;
    let wo = at_cos(cos_o);
    let mut sum = DVec3::ZERO;
    lobe_quadrature(wo, (p.roughness as f64).powi(2), |w, a| {
        sum += spec_f_cos(p, wo, w, smooth) * a
    });
    if smooth {
        let (r, t) = smooth_delta_energy(p, cos_o);
        sum += r + t;
    }
    sum
}

#[test]
fn directional_albedo_matches_quadrature_of_the_spec() {
    // E[weight] of `sample` is the directional albedo; against the spec's formulas
    // integrated by quadrature (the delta lobes added in closed form). The base colour's red
    // channel is 1: without a diffuse lobe (metallic 1 or transmission 1) the albedo stays at
    // most 1 there. With one it does not: fresnel_mix takes the diffuse lobe's Fresnel term at
    // V.H, and for a grazing V most directions L see a small F while the specular lobe reflects
    // F(N.V), near 1 (the spec's "Coupling Diffuse and Specular Reflection" says as much): a
    // smooth white dielectric at N.V = 0.08 reflects 1.61.
    let base = Vec3::new(1.0, 0.5, 0.1);
    let mut cases = Vec::new();
    for roughness in [0.0, 0.05, 0.3, 0.6, 1.0] {
        for (metallic, transmission) in [(0.0, 0.0), (0.0, 1.0), (0.5, 0.0), (0.5, 1.0), (1.0, 0.0)]
        {
            for cos_o in [1.0, 0.7, 0.3, 0.08] {
                cases.push((surface(base, metallic, roughness, transmission), cos_o));
            }
        }
    }
    // An f0 of zero (ior 1) at normal incidence, where the specular lobe is chosen by its
    // minimum weight only, and a black metal.
    let mut clear = surface(base, 0.0, 0.6, 0.0);
    clear.ior = 1.0;
    cases.push((clear, 1.0));
    cases.push((surface(Vec3::ZERO, 1.0, 0.6, 0.0), 1.0));
    let n = Vec3::new(0.3, -0.5, 0.8).normalize();
    let failures: Vec<String> = cases
        .par_iter()
        .enumerate()
        .filter_map(|(k, (p, cos_o))| {
            let truth = spec_albedo(p, *cos_o);
            let wo = to_world(n, at_cos(*cos_o).as_vec3());
            let mut rng = Pcg32::new(k as u64, 11);
            let count = 200_000;
            let (mut sum, mut sum2) = (DVec3::ZERO, DVec3::ZERO);
            for _ in 0..count {
                let u = rng.next_f32();
                let v = Vec2::new(rng.next_f32(), rng.next_f32());
                if let Some(s) = p.sample(n, wo, u, v) {
                    let w = s.weight.as_dvec3();
                    sum += w;
                    sum2 += w * w;
                }
            }
            let mean = sum / count as f64;
            let se = ((sum2 / count as f64 - mean * mean).max(DVec3::ZERO) / count as f64)
                .map(f64::sqrt);
            // Five standard errors of the mean, plus the quadrature's error (below 5e-5
            // against four times the nodes each way) and f32 rounding.
            let tol = se * 5.0 + DVec3::splat(2e-4);
            let off = (mean - truth).abs();
            let diffuse = p.metallic < 1.0 && p.transmission < 1.0;
            let bad = off.cmpgt(tol).any() || (!diffuse && truth.x > 1.0 + 1e-3);
            bad.then(|| format!("{p:?} cos_o {cos_o}: sampled {mean} (se {se}), spec {truth}"))
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Configurations without delta lobes, for the density tests.
fn rough_cases() -> Vec<(PbrSurface, f64)> {
    let base = Vec3::new(0.9, 0.6, 0.3);
    let mut cases = Vec::new();
    for roughness in [0.1, 0.4, 1.0] {
        for (metallic, transmission) in [(0.0, 0.0), (0.0, 0.7), (0.5, 1.0), (1.0, 0.0)] {
            for cos_o in [0.95, 0.5, 0.1] {
                cases.push((surface(base, metallic, roughness, transmission), cos_o));
            }
        }
    }
    cases
}

#[test]
fn pdf_integrates_to_the_kept_samples_and_samples_follow_it() {
    // Over the sphere, pdf integrates to the probability that `sample` returns a direction
    // (microfacet reflections into the surface are lost); the sampled directions fall into
    // bins (16 bands of z by 8 of azimuth, plus "lost") as the pdf's quadrature over each
    // bin says (chi-square); and each sample's pdf is `pdf` of its direction.
    const BANDS: usize = 16;
    const SECTORS: usize = 8;
    let bin = |w: DVec3| {
        let band = (((w.z + 1.0) / 2.0 * BANDS as f64) as usize).min(BANDS - 1);
        let turn = w.y.atan2(w.x) / (2.0 * PI) + 0.5;
        let sector = ((turn * SECTORS as f64) as usize).min(SECTORS - 1);
        band * SECTORS + sector
    };
    let failures: Vec<String> = rough_cases()
        .par_iter()
        .enumerate()
        .filter_map(|(k, (p, cos_o))| {
            // A tilted normal, so that the directions go through the frame's rounding.
            let n = Vec3::new(0.3, -0.5, 0.8).normalize();
            let (t, b) = orthonormal_basis(n);
            let local = |w: Vec3| DVec3::new(w.dot(t) as f64, w.dot(b) as f64, w.dot(n) as f64);
            let wo = at_cos(*cos_o);
            let wo32 = to_world(n, wo.as_vec3());
            let mut expected = vec![0.0f64; BANDS * SECTORS + 1];
            let mut total = 0.0;
            lobe_quadrature(wo, (p.roughness as f64).powi(2), |w, a| {
                let q = p.pdf(n, wo32, to_world(n, w.as_vec3())) as f64 * a;
                expected[bin(w)] += q;
                total += q;
            });
            let count = 100_000;
            let mut observed = vec![0.0f64; BANDS * SECTORS + 1];
            let mut rng = Pcg32::new(k as u64, 5);
            let mut worst_pdf = 0.0f32;
            for _ in 0..count {
                let u = rng.next_f32();
                let v = Vec2::new(rng.next_f32(), rng.next_f32());
                match p.sample(n, wo32, u, v) {
                    Some(s) => {
                        observed[bin(local(s.wi))] += 1.0;
                        let q = p.pdf(n, wo32, s.wi);
                        worst_pdf = worst_pdf.max((s.pdf - q).abs() / q);
                        assert!(!s.delta);
                    }
                    None => observed[BANDS * SECTORS] += 1.0,
                }
            }
            let lost = observed[BANDS * SECTORS] / count as f64;
            expected[BANDS * SECTORS] = 1.0 - total;
            // Binomial standard error of the lost fraction, plus the quadrature's error (below
            // 2e-4 against four times the nodes each way: they straddle the horizon, where the
            // specular density is cut).
            let se = (lost * (1.0 - lost) / count as f64).sqrt();
            let (mut chi2, mut dof) = (0.0, 0usize);
            for (o, e) in observed.iter().zip(&expected) {
                let e = e * count as f64;
                if e > 20.0 {
                    chi2 += (o - e).powi(2) / e;
                    dof += 1;
                }
            }
            let dof = dof.saturating_sub(1) as f64;
            // The chi-square bound: its mean plus six standard deviations.
            let chi2_max = dof + 6.0 * (2.0 * dof).sqrt();
            // pdf is computed twice from directions a world-local round trip apart; the
            // narrowest lobe's density is sensitive to its half vector in f32.
            let pdf_tol = if p.roughness < 0.2 { 0.05 } else { 1e-3 };
            let bad = (total + lost - 1.0).abs() > 5.0 * se + 1e-3
                || chi2 > chi2_max
                || worst_pdf > pdf_tol;
            bad.then(|| {
                format!(
                    "{p:?} cos_o {cos_o}: pdf integrates to {total}, lost {lost}; \
                     chi2 {chi2} over {dof} (max {chi2_max}); pdf off by {worst_pdf}"
                )
            })
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A uniformly random unit vector.
fn random_dir(rng: &mut Pcg32) -> Vec3 {
    let z = 1.0 - 2.0 * rng.next_f32();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * rng.next_f32();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

#[test]
fn eval_is_reciprocal() {
    // Reflection: f(wo, wi) = f(wi, wo). Transmission through the sheet: seen from the other
    // side (normal -n) with the directions exchanged, the same value.
    let mut rng = Pcg32::new(21, 2);
    let base = Vec3::new(0.8, 0.4, 0.2);
    for roughness in [0.0, 0.05, 0.3, 1.0] {
        for (metallic, transmission) in [(0.0, 0.0), (0.3, 0.6), (1.0, 0.0), (0.0, 1.0)] {
            let p = surface(base, metallic, roughness, transmission);
            for _ in 0..2000 {
                let n = random_dir(&mut rng);
                let (a, b) = (random_dir(&mut rng), random_dir(&mut rng));
                let wo = if a.dot(n) > 0.0 { a } else { -a };
                let (f, g) = if b.dot(n) > 0.0 {
                    (p.eval(n, wo, b), p.eval(n, b, wo))
                } else {
                    (p.eval(n, wo, b), p.eval(-n, b, wo))
                };
                assert!(f.is_finite() && f.min_element() >= 0.0, "{p:?}: {f}");
                let tol = 1e-4 * f.max_element().max(g.max_element()) + 1e-6;
                assert!(
                    (f - g).abs().max_element() <= tol,
                    "{p:?} {wo} {b}: {f} vs {g}"
                );
                if b.dot(n) < 0.0 && roughness > 0.0 && transmission > 0.0 && metallic < 1.0 {
                    assert!(f.max_element() > 0.0, "{p:?}: no transmission {wo} {b}");
                }
            }
        }
    }
}

#[test]
fn smooth_metal_reflects_everything_exactly() {
    // Metallic 1, base colour 1, roughness 0: a single delta lobe, the mirror, of weight 1 at
    // every angle (a constant environment is reflected exactly).
    let p = surface(Vec3::ONE, 1.0, 0.0, 0.0);
    assert!(p.has_delta() && p.is_delta_only());
    let n = Vec3::new(-0.2, 0.4, 0.9).normalize();
    let mut rng = Pcg32::new(3, 8);
    for k in 0..=1000 {
        let cos = (k as f32 / 1000.0).max(1e-4);
        let wo = to_world(n, Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos));
        let s = p
            .sample(
                n,
                wo,
                rng.next_f32(),
                Vec2::new(rng.next_f32(), rng.next_f32()),
            )
            .unwrap();
        assert!(s.delta && s.pdf == 1.0, "{s:?}");
        assert_eq!(s.weight, Vec3::ONE, "cos {cos}");
        let mirror = n * (2.0 * n.dot(wo)) - wo;
        assert!((s.wi - mirror).length() < 1e-6, "{s:?}");
        assert_eq!(p.eval(n, wo, s.wi), Vec3::ZERO);
        assert_eq!(p.pdf(n, wo, s.wi), 0.0);
    }
}

/// Schlick's Fresnel with f0 = 0.04 (ior 1.5) at `cos`.
fn schlick_004(cos: f32) -> f32 {
    0.04 + 0.96 * (1.0 - cos).powi(5)
}

#[test]
fn smooth_dielectric_reflects_by_schlick() {
    // Metallic 0, roughness 0: the mirror lobe's weight times its probability is Schlick's
    // F(0.04) at n.wo; with a black base colour it is the only lobe.
    let n = Vec3::Z;
    for base in [Vec3::ZERO, Vec3::splat(0.5)] {
        let p = surface(base, 0.0, 0.0, 0.0);
        assert!(p.has_delta());
        assert_eq!(p.is_delta_only(), base == Vec3::ZERO);
        for k in 1..=100 {
            let cos = k as f32 / 100.0;
            let wo = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
            let s = p.sample(n, wo, 0.0, Vec2::splat(0.5)).unwrap();
            assert!(s.delta);
            let want = schlick_004(cos);
            let got = s.weight * s.pdf;
            assert!(
                (got - Vec3::splat(want)).abs().max_element() < 1e-6,
                "{cos}: {got}"
            );
            if base == Vec3::ZERO {
                assert_eq!(s.pdf, 1.0);
            } else {
                // The last lobe is the diffuse one, not a delta.
                let d = p.sample(n, wo, 0.999_999, Vec2::splat(0.5)).unwrap();
                assert!(!d.delta && d.wi.z > 0.0, "{d:?}");
            }
        }
    }
}

#[test]
fn smooth_thin_transmission_passes_straight_through() {
    // Transmission 1, metallic 0, roughness 0: two delta lobes, the mirror and -wo, whose
    // energies are F and (1 - F) base: together at most 1 for a base colour at most 1.
    let base = Vec3::new(0.9, 0.6, 0.3);
    let p = surface(base, 0.0, 0.0, 1.0);
    assert!(p.is_delta_only());
    let n = Vec3::new(0.1, 0.2, 0.97).normalize();
    for k in 1..=50 {
        let cos = k as f32 / 50.0;
        let wo = to_world(n, Vec3::new(0.0, (1.0 - cos * cos).sqrt(), cos));
        let (mut reflected, mut transmitted) = (Vec3::ZERO, Vec3::ZERO);
        // u sweeps [0, 1): each lobe is hit in proportion to its probability.
        let steps = 1000;
        for i in 0..steps {
            let u = (i as f32 + 0.5) / steps as f32;
            let s = p.sample(n, wo, u, Vec2::splat(0.3)).unwrap();
            assert!(s.delta);
            if s.wi.dot(n) < 0.0 {
                assert_eq!(s.wi, -wo);
                transmitted += s.weight / steps as f32;
            } else {
                assert!((s.wi - (n * (2.0 * n.dot(wo)) - wo)).length() < 1e-6);
                reflected += s.weight / steps as f32;
            }
        }
        let f = schlick_004(cos);
        let total = reflected + transmitted;
        let want = Vec3::splat(f) + base * (1.0 - f);
        // The sweep's resolution, 1 / steps, against each lobe's weight.
        assert!(
            (total - want).abs().max_element() < 3e-3,
            "{cos}: {total} vs {want}"
        );
        assert!(total.max_element() <= 1.0 + 3e-3);
        assert!(transmitted.min_element() > 0.0 && reflected.min_element() > 0.0);
    }
}

#[test]
fn rough_transmission_energy_by_quadrature() {
    // Transmission 1, base colour 1: the reflected and transmitted energy, by quadrature of
    // `eval` (the code) over the sphere, equal the spec's and stay at most 1.
    for roughness in [0.2f32, 0.5, 1.0] {
        let p = surface(Vec3::ONE, 0.0, roughness, 1.0);
        for cos_o in [0.9, 0.4, 0.1] {
            let wo = at_cos(cos_o);
            let (mut code, mut spec) = (0.0, 0.0);
            lobe_quadrature(wo, (roughness as f64).powi(2), |w, a| {
                let f = p.eval(Vec3::Z, wo.as_vec3(), w.as_vec3()).x as f64;
                code += f * w.z.abs() * a;
                spec += spec_f_cos(&p, wo, w, false).x * a;
            });
            assert!(
                (code - spec).abs() < 1e-3,
                "{roughness} {cos_o}: {code} vs {spec}"
            );
            assert!(
                spec <= 1.0 + 1e-3 && spec > 0.2,
                "{roughness} {cos_o}: {spec}"
            );
        }
    }
}

#[test]
fn degenerate_inputs_give_finite_values() {
    // Parameters out of range, the smooth limit on both sides, grazing and below-horizon
    // directions: no NaN, no infinity; below the horizon nothing scatters.
    let mut rng = Pcg32::new(77, 1);
    let n = Vec3::Z;
    for roughness in [0.0, 1e-20, 0.0316, 0.0317, 0.5, 1.0, 7.0, -1.0] {
        for (metallic, transmission) in [(0.0, 0.0), (-0.5, 2.0), (1.5, 0.5), (0.5, 1.0)] {
            let p = surface(Vec3::new(1.2, -0.1, 0.5), metallic, roughness, transmission);
            for _ in 0..2000 {
                let mut wo = random_dir(&mut rng);
                wo.z = wo.z.abs().max(1e-7);
                let wo = wo.normalize();
                let u = rng.next_f32();
                let v = Vec2::new(rng.next_f32(), rng.next_f32());
                if let Some(s) = p.sample(n, wo, u, v) {
                    assert!(
                        s.wi.is_finite() && s.weight.is_finite() && s.pdf > 0.0,
                        "{s:?}"
                    );
                    let (f, q) = (p.eval(n, wo, s.wi), p.pdf(n, wo, s.wi));
                    assert!(f.is_finite() && q.is_finite(), "{p:?}: f {f} pdf {q}");
                }
                let below = Vec3::new(wo.x, wo.y, -wo.z);
                assert!(p.sample(n, below, u, v).is_none());
                assert_eq!(p.eval(n, below, wo), Vec3::ZERO);
                assert_eq!(p.pdf(n, below, wo), 0.0);
            }
        }
    }
}
