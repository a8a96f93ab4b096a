//! The lane arithmetic of the vertex: [`PathIntegrator::vertex`] for a triangle of a
//! Lambertian material lit by a planar emitter or the environment, on sixteen lanes at once,
//! its early returns turned into masks (the gathering and the answers are in the parent
//! module).

use super::{LaneInputs, LaneOutputs};
use crate::integrator::path::PathIntegrator;
use crate::math::lanes::{F32s, Vec3s};
use crate::math::Vec3;
use crate::sampling::warp::{circle_lanes, UNIFORM_HEMISPHERE_PDF};
use crate::scene::{ImportanceSampling, NextEventEstimation};
use std::f32::consts::FRAC_1_PI;

impl PathIntegrator {
    /// [`PathIntegrator::lane_vertex`] compiled for the widest instruction set present.
    pub(super) fn lane_vertex_dispatch(&self, x: &LaneInputs, out: &mut LaneOutputs) {
        crate::simd::dispatch!(*out = self.lane_vertex(x))
    }

    /// The vertex on every lane: [`PathIntegrator::vertex`] for a triangle of a Lambertian
    /// material, step by step (see there), its early returns turned into masks.
    #[inline(always)]
    fn lane_vertex(&self, x: &LaneInputs) -> LaneOutputs {
        let zero = F32s::splat(0.0);
        let one = F32s::splat(1.0);
        let vzero = Vec3s::splat(Vec3::ZERO);
        // The surface (`Scene::surface`): the shading normal is the geometric one but where
        // it was given.
        let w0 = one - x.u - x.v;
        let p = x.p0 * w0 + x.p1 * x.u + x.p2 * x.v;
        let ng = (x.p1 - x.p0).cross(x.p2 - x.p0).normalize();
        let ns = x.smooth.select3(x.ns, ng);

        // Emission seen here, weighted against light sampling (`Emitter::pdf_from`).
        let le = (-x.dir).dot(ng).gt(zero).select3(x.le, vzero);
        let weight = match self.nee {
            NextEventEstimation::Off => one,
            NextEventEstimation::On => zero,
            NextEventEstimation::Mis => {
                let pdf = area_pdf(x.origin, p, ng, x.le_area) * x.le_choice;
                power_heuristic(x.prev_pdf, pdf)
            }
        };
        let weight = x.full_weight.select(one, weight);
        let l = x.hit_emitter.select3(x.l + x.beta * le * weight, x.l);
        let reflects = !x.diffuse.is_zero();

        // The shading point, turned toward the viewer (`ShadingPoint::new`): `n` shades,
        // `ng` decides which side a direction leaves by.
        let wo = -x.dir.normalize();
        let front = !ng.dot(wo).lt(zero);
        let n = front.select3(ns, -ns);
        let ng = front.select3(ng, -ng);
        let brdf = x.diffuse * FRAC_1_PI;
        let cos_o = n.dot(wo);

        // Next event estimation: a point on the chosen emitter (`light_candidate`) or a
        // direction toward the environment (`environment_candidate`).
        let [ux, uy] = x.u_light;
        let s = ux.sqrt();
        let w0 = x.light_triangle.select(one - s, one);
        let w1 = x.light_triangle.select(s * (one - uy), ux);
        let w2 = x.light_triangle.select(s * uy, uy);
        let q = x.light_a * w0 + x.light_b * w1 + x.light_c * w2;
        let point_pdf = area_pdf(p, q, x.light_normal, x.light_area);
        let to = q - p;
        let d2 = to.dot(to);
        let env = x.light_env;
        let wi = env.select3(x.env_wi, to * (one / d2.sqrt()));
        let found = (env & x.env_pdf.gt(zero)) | (!env & point_pdf.gt(zero) & !d2.le(zero));
        let valid = found & !wi.dot(ng).le(zero);
        let shadow_origin = offset_ray_origin(p, ng, wi);
        let light_pdf = env.select(x.env_pdf, point_pdf * x.light_choice);
        let w = match self.nee {
            NextEventEstimation::Mis => power_heuristic(light_pdf, self.lane_pdf(n, wi)),
            _ => one,
        };
        let cos_i = n.dot(wi);
        let f = lambert(brdf, cos_i, cos_o);
        let radiance = env.select3(x.env_radiance, x.light_radiance);
        let shaded = f * radiance * (cos_i.max(zero) / light_pdf);
        let light_radiance = x.beta * shaded * w;

        // Roulette, then the next direction.
        let survive_p = (x.beta * x.eta_scale).max_element().min(one);
        let survives = x.u_roulette.lt(survive_p);
        let beta = (x.roulette & survives).select3(x.beta * (one / survive_p), x.beta);
        let goes_on = x.spawn & (!x.roulette | survives);
        let [ux, uy] = x.u_direction;
        let (c, s) = circle_lanes(uy);
        let local = match self.sampling {
            ImportanceSampling::Hemisphere => {
                let r = (one - ux * ux).max(zero).sqrt();
                Vec3s {
                    x: r * c,
                    y: r * s,
                    z: ux,
                }
            }
            ImportanceSampling::Cosine | ImportanceSampling::Brdf => {
                let r = ux.sqrt();
                Vec3s {
                    x: r * c,
                    y: r * s,
                    z: (one - ux).max(zero).sqrt(),
                }
            }
        };
        let dir = to_world(n, local);
        let pdf = self.lane_pdf(n, dir);
        let cos = n.dot(dir);
        let scattered = pdf.gt(zero) & !cos.le(zero) & !dir.dot(ng).le(zero);
        let beta = beta * (lambert(brdf, cos, cos_o) * (cos / pdf));
        let continues = reflects & goes_on & scattered & !beta.is_zero() & beta.is_finite();
        LaneOutputs {
            l,
            light: reflects & x.nee & valid,
            light_radiance,
            shadow_origin,
            shadow_dir: env.select3(wi, q - shadow_origin),
            shadow_far: env,
            continues,
            beta,
            origin: offset_ray_origin(p, ng, dir),
            dir,
            pdf,
        }
    }

    /// [`PathIntegrator::direction_pdf`] of a Lambertian material, per lane.
    #[inline(always)]
    fn lane_pdf(&self, n: Vec3s, wi: Vec3s) -> F32s {
        let zero = F32s::splat(0.0);
        let cos = n.dot(wi);
        match self.sampling {
            ImportanceSampling::Hemisphere => cos
                .gt(zero)
                .select(F32s::splat(UNIFORM_HEMISPHERE_PDF), zero),
            ImportanceSampling::Cosine => cos.max(zero) * FRAC_1_PI,
            // `Material::pdf` without a specular lobe.
            ImportanceSampling::Brdf => cos.le(zero).select(zero, cos * FRAC_1_PI),
        }
    }
}

/// `Material::eval` without a specular lobe: `brdf` (the diffuse colour over pi) above the
/// surface on both sides, else zero.
#[inline(always)]
fn lambert(brdf: Vec3s, cos_i: F32s, cos_o: F32s) -> Vec3s {
    let zero = F32s::splat(0.0);
    (cos_i.le(zero) | cos_o.le(zero)).select3(Vec3s::splat(Vec3::ZERO), brdf)
}

/// `Emitter::area_pdf` of a planar emitter of area `area`, per lane.
#[inline(always)]
fn area_pdf(p: Vec3s, q: Vec3s, n: Vec3s, area: F32s) -> F32s {
    let zero = F32s::splat(0.0);
    let to = q - p;
    let d2 = to.dot(to);
    let dot = -to.dot(n);
    (dot.gt(zero) & d2.gt(zero)).select(d2 * d2.sqrt() / (dot * area), zero)
}

/// `lighting::power_heuristic`, per lane.
#[inline(always)]
fn power_heuristic(a: F32s, b: F32s) -> F32s {
    let (a2, b2) = (a * a, b * b);
    let sum = a2 + b2;
    sum.eq(F32s::splat(0.0)).select(F32s::splat(0.0), a2 / sum)
}

/// `math::offset_ray_origin`, per lane.
#[inline(always)]
fn offset_ray_origin(p: Vec3s, ng: Vec3s, dir: Vec3s) -> Vec3s {
    let off = ng
        * (F32s::splat(crate::math::SURFACE_OFFSET) * p.abs().max_element().max(F32s::splat(1.0)));
    ng.dot(dir).ge(F32s::splat(0.0)).select3(p + off, p - off)
}

/// `warp::to_world` (with `math::orthonormal_basis`), per lane.
#[inline(always)]
fn to_world(n: Vec3s, local: Vec3s) -> Vec3s {
    let one = F32s::splat(1.0);
    let sign = n.z.map(|z| 1.0f32.copysign(z));
    let a = -one / (sign + n.z);
    let b = n.x * n.y * a;
    let t = Vec3s {
        x: one + sign * n.x * n.x * a,
        y: sign * b,
        z: -sign * n.x,
    };
    let bt = Vec3s {
        x: b,
        y: sign + n.y * n.y * a,
        z: -n.y,
    };
    t * local.x + bt * local.y + n * local.z
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::lanes::F32S_LANES;
    use crate::sampling::Pcg32;

    /// Lanes of made-up inputs covering every case of the vertex (light or not, roulette or
    /// not, black or not, emitters hit from either side).
    fn inputs(seed: u64) -> LaneInputs {
        let mut rng = Pcg32::new(seed, 3);
        let mut f = move || rng.next_f32();
        let mut x = LaneInputs::default();
        for k in 0..F32S_LANES {
            let mut v = |scale: f32| Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5) * scale;
            x.origin.set(k, v(4.0));
            x.dir.set(k, v(2.0));
            x.p0.set(k, v(2.0));
            x.p1.set(k, v(2.0));
            x.p2.set(k, v(2.0));
            x.diffuse
                .set(k, if k % 5 == 0 { Vec3::ZERO } else { v(1.0) + 0.5 });
            x.le.set(k, v(1.0) + 3.0);
            x.beta.set(k, v(1.0) + 0.6);
            x.l.set(k, v(1.0) + 0.5);
            x.light_a.set(k, v(2.0));
            x.light_b.set(k, v(2.0));
            x.light_c.set(k, v(2.0));
            x.light_normal.set(k, v(1.0).normalize());
            x.light_radiance.set(k, v(1.0) + 5.0);
            let mut g = || {
                let (a, b) = (f(), f());
                [a, b]
            };
            [x.u.0[k], x.v.0[k]] = g();
            x.v.0[k] *= 1.0 - x.u.0[k];
            [x.le_area.0[k], x.le_choice.0[k]] = g();
            [x.prev_pdf.0[k], x.eta_scale.0[k]] = g();
            [x.light_area.0[k], x.light_choice.0[k]] = g();
            [x.u_light[0].0[k], x.u_light[1].0[k]] = g();
            [x.u_direction[0].0[k], x.u_direction[1].0[k]] = g();
            x.u_roulette.0[k] = g()[0];
            x.hit_emitter.0[k] = k % 3 == 0;
            x.full_weight.0[k] = k % 4 == 1;
            x.nee.0[k] = k % 7 != 2;
            x.light_triangle.0[k] = k % 2 == 0;
            x.spawn.0[k] = k != 9;
            x.roulette.0[k] = k % 3 != 1;
        }
        x
    }

    /// The lanes of `a` and `b` hold the same values, bit for bit (any NaN equal to any).
    #[cfg(target_arch = "x86_64")]
    fn assert_same(a: &LaneOutputs, b: &LaneOutputs) {
        let same = |x: f32, y: f32| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
        let f = |name, x: &F32s, y: &F32s| {
            for k in 0..F32S_LANES {
                assert!(
                    same(x.0[k], y.0[k]),
                    "{name}[{k}]: {} vs {}",
                    x.0[k],
                    y.0[k]
                );
            }
        };
        let v = |name, x: &Vec3s, y: &Vec3s| {
            f(name, &x.x, &y.x);
            f(name, &x.y, &y.y);
            f(name, &x.z, &y.z);
        };
        v("l", &a.l, &b.l);
        assert_eq!(a.light, b.light);
        v("light_radiance", &a.light_radiance, &b.light_radiance);
        v("shadow_origin", &a.shadow_origin, &b.shadow_origin);
        v("shadow_dir", &a.shadow_dir, &b.shadow_dir);
        assert_eq!(a.continues, b.continues);
        v("beta", &a.beta, &b.beta);
        v("origin", &a.origin, &b.origin);
        v("dir", &a.dir, &b.dir);
        f("pdf", &a.pdf, &b.pdf);
    }

    #[test]
    fn the_lane_vertex_is_the_same_on_every_instruction_set() {
        // The levels this host lacks are reported as skips.
        #[cfg(target_arch = "x86_64")]
        let (avx2, avx512) = {
            use crate::simd::{Avx2, Avx512, Level};
            use crate::test_support::simd_level_runs;
            (
                simd_level_runs(Level::Avx2).then(Avx2::new).flatten(),
                simd_level_runs(Level::Avx512).then(Avx512::new).flatten(),
            )
        };
        for nee in [
            NextEventEstimation::Off,
            NextEventEstimation::On,
            NextEventEstimation::Mis,
        ] {
            for sampling in [
                ImportanceSampling::Hemisphere,
                ImportanceSampling::Cosine,
                ImportanceSampling::Brdf,
            ] {
                let integrator = PathIntegrator::new(5, nee, Some(2), sampling);
                for seed in 0..8 {
                    let x = inputs(seed);
                    let baseline = integrator.lane_vertex(&x);
                    assert!(baseline.continues.0.iter().any(|&c| c));
                    #[cfg(target_arch = "x86_64")]
                    {
                        if let Some(level) = avx2 {
                            assert_same(&baseline, &level.run(|| integrator.lane_vertex(&x)));
                        }
                        if let Some(level) = avx512 {
                            assert_same(&baseline, &level.run(|| integrator.lane_vertex(&x)));
                        }
                    }
                }
            }
        }
    }
}
