//! Tests of the dielectric model against closed forms and its own densities.
use super::*;
use crate::sampling::Pcg32;
use std::f32::consts::{PI, TAU};

fn glass(ior: f32, roughness: Option<f32>) -> Material {
    Material {
        ambient: Vec3::ZERO,
        transmission: Vec3::ONE,
        ior,
        brdf: if roughness.is_some() {
            BrdfKind::Ggx
        } else {
            BrdfKind::Phong
        },
        roughness: roughness.unwrap_or(1.0),
        ..Material::default()
    }
}

fn uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// eta'^2 of the crossing from `wo`'s side to `wi`'s: undoes the radiance scaling, so
/// that a non-absorbing interface conserves energy (power, not radiance).
fn etap2(n: Vec3, wo: Vec3, wi: Vec3, eta: f32) -> f32 {
    let (co, ci) = (n.dot(wo), n.dot(wi));
    if co * ci >= 0.0 {
        1.0
    } else if co > 0.0 {
        eta * eta
    } else {
        1.0 / (eta * eta)
    }
}

#[test]
fn fresnel_at_normal_incidence_is_the_closed_form() {
    for eta in [1.33f32, 1.5, 1.7, 2.4, 0.75] {
        let r0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
        // From outside and from inside alike.
        assert!((fresnel_dielectric(1.0, eta) - r0).abs() < 1e-6, "{eta}");
        assert!((fresnel_dielectric(-1.0, eta) - r0).abs() < 1e-6, "{eta}");
    }
    assert_eq!(fresnel_dielectric(0.7, 1.0), 0.0);
    // Grazing incidence reflects everything.
    assert!((fresnel_dielectric(1e-7, 1.5) - 1.0).abs() < 1e-4);
}

#[test]
fn total_internal_reflection_beyond_the_critical_angle() {
    let eta = 1.5f32;
    // Leaving glass: sin(theta_c) = 1 / eta.
    let cos_c = (1.0 - 1.0 / (eta * eta)).sqrt();
    for cos in [0.01f32, 0.3, cos_c - 1e-3] {
        assert_eq!(fresnel_dielectric(-cos, eta), 1.0, "cos {cos}");
        let w = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, -cos);
        assert!(refract(w, Vec3::Z, eta).is_none());
    }
    for cos in [cos_c + 1e-3, 0.9, 1.0] {
        assert!(fresnel_dielectric(-cos, eta) < 1.0, "cos {cos}");
        let w = Vec3::new((1.0 - cos * cos).max(0.0).sqrt(), 0.0, -cos);
        assert!(refract(w, Vec3::Z, eta).is_some());
    }
    // Entering never reflects totally.
    assert!(fresnel_dielectric(0.01, eta) < 1.0);
}

#[test]
fn fresnel_is_reciprocal_and_refraction_follows_snell() {
    // F is the same for a pair of directions related by Snell's law, whichever side the
    // light comes from, and F(cos, eta) = F(-cos, 1/eta).
    for eta in [1.2f32, 1.5, 1.7, 0.8] {
        for k in 1..20 {
            let cos_i = k as f32 / 20.0;
            let sin_i = (1.0 - cos_i * cos_i).sqrt();
            let w = Vec3::new(sin_i, 0.0, cos_i);
            let f_out = fresnel_dielectric(cos_i, eta);
            assert!((f_out - fresnel_dielectric(-cos_i, 1.0 / eta)).abs() < 1e-6);
            let Some((t, etap)) = refract(w, Vec3::Z, eta) else {
                assert!(eta < 1.0, "entering a denser medium always refracts");
                assert_eq!(f_out, 1.0);
                continue;
            };
            assert_eq!(etap, eta);
            assert!((t.length() - 1.0).abs() < 1e-5 && t.z < 0.0);
            // Snell: sin_i = eta sin_t, in the plane of incidence, on the other side.
            assert!((sin_i - eta * t.x.abs()).abs() < 1e-5, "{eta} {cos_i}");
            assert!(t.x < 0.0 && t.y.abs() < 1e-6);
            let f_in = fresnel_dielectric(t.z, eta);
            assert!(
                (f_out - f_in).abs() < 2e-5,
                "{eta} {cos_i}: {f_out} vs {f_in}"
            );
            // Back through the interface: the original direction.
            let (back, etab) = refract(t, Vec3::Z, eta).unwrap();
            assert!((back - w).length() < 1e-5 && (etab - 1.0 / eta).abs() < 1e-6);
        }
    }
}

#[test]
fn smooth_dielectric_samples_by_fresnel() {
    let m = glass(1.5, None);
    assert!(m.is_delta_dielectric());
    let n = Vec3::Z;
    let wo = Vec3::new(0.6, 0.0, 0.8);
    let f = fresnel_dielectric(0.8, 1.5);
    let r = m.dielectric_sample(n, wo, f * 0.5, Vec2::ZERO).unwrap();
    assert!(!r.transmitted && r.delta && r.weight == Vec3::ONE);
    assert!((r.wi - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6);
    let t = m
        .dielectric_sample(n, wo, 0.5 + f * 0.5, Vec2::ZERO)
        .unwrap();
    assert!(t.transmitted && (t.pdf - (1.0 - f)).abs() < 1e-6);
    assert!((t.weight - Vec3::splat(1.0 / 2.25)).length() < 1e-6);
    // Leaving: radiance grows by eta^2.
    let back = m.dielectric_sample(n, t.wi, 0.999, Vec2::ZERO).unwrap();
    assert!((back.weight - Vec3::splat(2.25)).length() < 1e-5);
    assert!((back.wi - wo).length() < 1e-5);
    assert_eq!(m.dielectric_eval(n, wo, t.wi), Vec3::ZERO);
}

/// Mean and standard error of a sum and sum of squares over `n` samples.
fn stats(sum: f64, sum2: f64, n: usize) -> (f64, f64) {
    let n = n as f64;
    let mean = sum / n;
    (mean, ((sum2 / n - mean * mean).max(0.0) / n).sqrt())
}

#[test]
fn rough_dielectric_sampling_matches_its_pdf_and_eval() {
    // For directions outside and inside: the sample weight equals f |cos| / pdf, the pdf
    // integrates to at most 1 (lost samples carry none) and the importance-sampled
    // estimate of the integral of f |cos| matches a uniform-sphere estimate, within five
    // standard errors.
    let n = Vec3::new(0.2, -0.3, 0.9).normalize();
    let frame = Frame::new(n);
    let mut rng = Pcg32::new(11, 5);
    let next2 = |rng: &mut Pcg32| Vec2::new(rng.next_f32(), rng.next_f32());
    for (ior, alpha) in [(1.5f32, 0.3f32), (1.5, 0.7), (1.0 / 1.33, 0.4), (2.0, 0.15)] {
        let m = glass(ior, Some(alpha));
        assert!(!m.is_delta_dielectric());
        for wo_local in [
            Vec3::new(0.3, 0.1, 0.9),
            Vec3::new(0.8, 0.0, 0.35),
            Vec3::new(-0.4, 0.2, -0.85),
        ] {
            let wo = frame.world(wo_local.normalize());
            let count = 300_000;
            let mut sums = [0.0f64; 6];
            let sphere_pdf = 1.0 / (4.0 * PI);
            let mut add = |k: usize, x: f64| {
                sums[2 * k] += x;
                sums[2 * k + 1] += x * x;
            };
            for _ in 0..count {
                let w = uniform_sphere(next2(&mut rng));
                add(0, (m.dielectric_pdf(n, wo, w) / sphere_pdf) as f64);
                let f = m.dielectric_eval(n, wo, w).x;
                add(1, (f * n.dot(w).abs() / sphere_pdf) as f64);
                let uc = rng.next_f32();
                let Some(s) = m.dielectric_sample(n, wo, uc, next2(&mut rng)) else {
                    add(2, 0.0);
                    continue;
                };
                add(2, s.weight.x as f64);
                let f = m.dielectric_eval(n, wo, s.wi).x;
                let p = m.dielectric_pdf(n, wo, s.wi);
                let expect = f * n.dot(s.wi).abs() / p;
                assert!(
                    (s.weight.x - expect).abs() <= 2e-3 * expect.max(1.0),
                    "weight {} vs f cos / pdf {expect} ({ior}, {alpha})",
                    s.weight.x
                );
                assert!(
                    (p - s.pdf).abs() <= 2e-3 * p.max(0.01),
                    "pdf {p} vs sampled {} ({ior}, {alpha}, {wo_local}, {s:?})",
                    s.pdf
                );
            }
            let (pdf_int, pdf_se) = stats(sums[0], sums[1], count);
            let (uni, uni_se) = stats(sums[2], sums[3], count);
            let (imp, imp_se) = stats(sums[4], sums[5], count);
            let at = format!("ior {ior} alpha {alpha} wo {wo_local}");
            assert!(
                pdf_int < 1.0 + 5.0 * pdf_se && pdf_int > 0.6,
                "{at}: pdf integrates to {pdf_int} +- {pdf_se}"
            );
            let se = (uni_se * uni_se + imp_se * imp_se).sqrt();
            assert!(
                (uni - imp).abs() < 5.0 * se + 1e-3,
                "{at}: uniform {uni} vs importance {imp} (+- {se})"
            );
        }
    }
}

#[test]
fn rough_dielectric_conserves_energy() {
    // A clear rough dielectric's directional albedo, reflection plus transmission with the
    // radiance scaling undone, is at most one (every sample's weight is G / G1 <= 1), and
    // near one at low roughness. Single scattering loses more as roughness grows, most
    // for light leaving the denser side (its refracted lobe spreads toward the horizon).
    let n = Vec3::Z;
    let mut rng = Pcg32::new(2, 8);
    // (ior, alpha, lowest albedo from the rarer side, from the denser side)
    for (ior, alpha, lo_rare, lo_dense) in [
        (1.5f32, 0.02f32, 0.99, 0.99),
        (1.5, 0.1, 0.97, 0.95),
        (1.0 / 1.33, 0.05, 0.99, 0.97),
        (1.5, 0.5, 0.8, 0.6),
        (1.5, 1.0, 0.6, 0.35),
    ] {
        let m = glass(ior, Some(alpha));
        for cos in [0.95f32, 0.6, 0.3, -0.95, -0.5] {
            let wo = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
            let count = 100_000;
            let mut sum = 0.0f64;
            for _ in 0..count {
                let uc = rng.next_f32();
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                if let Some(s) = m.dielectric_sample(n, wo, uc, u) {
                    let undone = s.weight.x * etap2(n, wo, s.wi, ior);
                    assert!(undone <= 1.0 + 1e-5, "{undone}");
                    sum += undone as f64;
                }
            }
            let albedo = sum / count as f64;
            let dense = (cos < 0.0) == (ior > 1.0);
            let lo = if dense { lo_dense } else { lo_rare };
            assert!(
                albedo <= 1.0 && albedo >= lo,
                "ior {ior} alpha {alpha} cos {cos}: albedo {albedo}, expected in [{lo}, 1]"
            );
        }
    }
}

#[test]
fn visible_normals_follow_their_density() {
    // The visible normal density integrates to one over the normals facing wo, and the
    // sampled normals' mean cosine matches the one that density gives.
    let mut rng = Pcg32::new(7, 1);
    let next = |rng: &mut Pcg32| Vec2::new(rng.next_f32(), rng.next_f32());
    for alpha in [0.3f32, 0.8] {
        for wo in [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.7, 0.2, 0.3).normalize(),
        ] {
            let count = 300_000;
            let mut sums = [0.0f64; 6];
            let mut add = |k: usize, x: f64| {
                sums[2 * k] += x;
                sums[2 * k + 1] += x * x;
            };
            let pdf = crate::sampling::warp::UNIFORM_HEMISPHERE_PDF;
            for _ in 0..count {
                let h = crate::sampling::warp::uniform_hemisphere(next(&mut rng));
                let d = if wo.dot(h) > 0.0 {
                    d_visible(wo, h, alpha) / pdf
                } else {
                    0.0
                };
                add(0, d as f64);
                add(1, (d * h.z) as f64);
                let m = sample_visible_normal(wo, alpha, next(&mut rng));
                assert!(m.z > 0.0 && (m.length() - 1.0).abs() < 1e-4);
                assert!(wo.dot(m) > -1e-4, "a normal facing away from {wo}");
                add(2, m.z as f64);
            }
            let (integral, se) = stats(sums[0], sums[1], count);
            assert!(
                (integral - 1.0).abs() < 5.0 * se + 1e-3,
                "{alpha}: {integral}"
            );
            let (a, sa) = stats(sums[4], sums[5], count);
            let (b, sb) = stats(sums[2], sums[3], count);
            let se = (sa * sa + sb * sb).sqrt();
            assert!(
                (a - b).abs() < 5.0 * se,
                "{alpha} {wo}: E[cos m] {a} vs {b} +- {se}"
            );
        }
    }
}

#[test]
fn extreme_roughness_gives_finite_values() {
    let n = Vec3::Z;
    let mut rng = Pcg32::new(3, 1);
    for roughness in [1e-3, 50.0, 1e10, 1e20, f32::MAX] {
        let m = glass(1.5, Some(roughness));
        for _ in 0..2000 {
            let wo = uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            let wi = uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            let (f, p) = (m.dielectric_eval(n, wo, wi), m.dielectric_pdf(n, wo, wi));
            assert!(
                f.is_finite() && p.is_finite(),
                "roughness {roughness}: f {f} pdf {p}"
            );
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            if let Some(s) = m.dielectric_sample(n, wo, rng.next_f32(), u) {
                assert!(
                    s.wi.is_finite() && s.weight.is_finite() && s.pdf.is_finite(),
                    "roughness {roughness}: {s:?}"
                );
            }
        }
    }
}
