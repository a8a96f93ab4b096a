mod environment;

use super::lighting::{
    emitted, light_candidate, punctual_candidate, shade, LightSample, ShadingPoint,
};
use super::TraceContext;
use crate::math::{Ray, Vec2, Vec3};
use crate::scene::Scene;

/// `integrator direct`: Monte Carlo direct lighting from area lights. Each light gets
/// `lightsamples` points, uniform over its area, on a jittered sqrt(n) x sqrt(n) grid with
/// `lightstratify on`. Each punctual light (point, spot, directional) is sampled once per
/// point, whatever `lightsamples` says: its one direction is exact.
///
/// Smooth dielectrics (delta lobes, which no light sample can find) are looked through: the
/// ray is reflected or refracted (chosen by Fresnel) up to `maxdepth` times, and what it then
/// meets is lit (or seen, if an emitter). Rough dielectrics are lit from both sides.
///
/// The environment (`envmap`, `envcolor`) lights every point too, by `lightsamples` samples
/// of it and as many of the surface's scattering, combined by MIS (`direct/environment.rs`);
/// a ray that escapes sees it (a camera ray only under `envvisible on`).
#[derive(Clone, Copy, Debug)]
pub struct DirectIntegrator {
    samples: u32,
    stratify: bool,
}

/// Shadow rays of one light traced as one batch (a 5 x 5 grid of samples fits).
const SHADOW_BATCH: usize = 32;

/// Shadow rays from one point and the light each brings if unblocked, traced together, up
/// to [`SHADOW_BATCH`] at a time.
struct ShadowBatch {
    shadows: [Ray; SHADOW_BATCH],
    values: [Vec3; SHADOW_BATCH],
    blocked: [bool; SHADOW_BATCH],
    len: usize,
}

impl ShadowBatch {
    fn new() -> Self {
        ShadowBatch {
            shadows: [Ray::new(Vec3::ZERO, Vec3::Z); SHADOW_BATCH],
            values: [Vec3::ZERO; SHADOW_BATCH],
            blocked: [false; SHADOW_BATCH],
            len: 0,
        }
    }

    /// Whether no more rays fit.
    fn is_full(&self) -> bool {
        self.len == SHADOW_BATCH
    }

    /// Adds a shadow ray and the light `value` it brings if unblocked.
    fn push(&mut self, shadow: Ray, value: Vec3) {
        self.shadows[self.len] = shadow;
        self.values[self.len] = value;
        self.len += 1;
    }

    /// Traces the rays added (counted in `rays`), adds the values of the unblocked ones to
    /// `sum` in the order they came, and empties the batch.
    fn trace(&mut self, scene: &Scene, rays: &mut u64, sum: &mut Vec3) {
        let n = self.len;
        *rays += n as u64;
        scene.occluded_batch(&self.shadows[..n], &mut self.blocked[..n]);
        scene.add_unblocked(
            sum,
            &self.values[..n],
            &self.shadows[..n],
            &self.blocked[..n],
        );
        self.len = 0;
    }
}

impl DirectIntegrator {
    /// With `samples` per light, stratified or not.
    pub fn new(samples: u32, stratify: bool) -> Self {
        DirectIntegrator {
            samples: samples.max(1),
            stratify,
        }
    }

    /// Radiance along `ray`.
    pub fn radiance(&self, scene: &Scene, ray: &Ray, ctx: &mut TraceContext) -> Vec3 {
        let max_delta = match scene.settings.max_depth {
            d if d < 0 => 1024,
            d => d as u32,
        };
        let mut beta = Vec3::ONE;
        let mut ray = *ray;
        let mut bounces = 0u32;
        let mut cone = scene.camera_cone();
        loop {
            ctx.rays += 1;
            let Some(hit) = scene.intersect(&ray) else {
                return beta * scene.environment_seen(&ray, bounces == 0);
            };
            let mut si = scene.surface(&ray, &hit);
            cone = cone.advance(hit.t * ray.dir.length());
            let m = &*scene.shade(&ray, &hit, &mut si, cone.width);
            if !m.is_delta_dielectric() || si.emitter.is_some() {
                return self.lit(scene, ctx, &si, &ray, m, beta);
            }
            if bounces >= max_delta {
                return Vec3::ZERO;
            }
            let sp = ShadingPoint::new(&si, &ray);
            let n = if sp.front { sp.n } else { -sp.n };
            let u = ctx.sampler.next_2d();
            let Some(s) = m.dielectric_sample(n, sp.wo, ctx.sampler.next_f32(), u) else {
                return Vec3::ZERO;
            };
            if (s.wi.dot(sp.ng) > 0.0) == s.transmitted {
                return Vec3::ZERO;
            }
            beta *= s.weight;
            if scene.has_textures() {
                cone = if s.transmitted {
                    scene.cone_after_bounce(cone)
                } else {
                    scene.cone_after_mirror(cone, &hit, sp.n.dot(sp.wo))
                };
            }
            ray = sp.spawn(s.wi);
            bounces += 1;
        }
    }

    /// Emitted and directly reflected (or, for rough dielectrics, transmitted) light at `si`,
    /// times `beta`.
    fn lit(
        &self,
        scene: &Scene,
        ctx: &mut TraceContext,
        si: &crate::scene::SurfaceInteraction,
        ray: &Ray,
        m: &crate::material::Material,
        beta: Vec3,
    ) -> Vec3 {
        let mut l = beta * emitted(scene, si, ray);
        if si.emitter.is_some() {
            return l;
        }
        let sp = ShadingPoint::new(si, ray);
        let dielectric = m.is_dielectric();
        let n_out = if sp.front { sp.n } else { -sp.n };
        // What a light sample brings toward the viewer if unblocked; `None` where shading
        // and geometric normals disagree on its side (no light).
        let value = |s: &LightSample| {
            if !dielectric {
                Some(shade(m, &sp, s))
            } else if (n_out.dot(s.wi) > 0.0) == (si.ng.dot(s.wi) > 0.0) {
                Some(
                    m.dielectric_eval(n_out, sp.wo, s.wi)
                        * s.radiance
                        * (n_out.dot(s.wi).abs() / s.pdf),
                )
            } else {
                None
            }
        };
        // Each light's samples are drawn, then their shadow rays traced as batches of
        // SHADOW_BATCH (all from this point), then the unblocked ones summed in order.
        let mut batch = ShadowBatch::new();
        for i in 0..scene.emitters.len() {
            let mut sum = Vec3::ZERO;
            let mut k = 0;
            while k < self.samples {
                let end = self.samples.min(k + SHADOW_BATCH as u32);
                for k in k..end {
                    let u = self.grid_point(k, ctx.sampler.next_2d());
                    let Some((s, shadow)) = light_candidate(&sp, scene, i, u, dielectric) else {
                        continue;
                    };
                    if let Some(v) = value(&s) {
                        batch.push(shadow, v);
                    }
                }
                batch.trace(scene, &mut ctx.rays, &mut sum);
                k = end;
            }
            l += beta * (sum / self.samples as f32);
        }
        if scene.has_punctual_lights() {
            // One sample of each, which draws no number: a delta light's is exact.
            let mut sum = Vec3::ZERO;
            for light in scene.punctual_lights() {
                let Some((s, shadow)) = punctual_candidate(&sp, light, dielectric) else {
                    continue;
                };
                if let Some(v) = value(&s) {
                    batch.push(shadow, v);
                }
                if batch.is_full() {
                    batch.trace(scene, &mut ctx.rays, &mut sum);
                }
            }
            batch.trace(scene, &mut ctx.rays, &mut sum);
            l += beta * sum;
        }
        if let Some(env) = &scene.environment {
            l += beta * self.environment_lit(scene, ctx, (&sp, m), env);
        }
        l
    }

    /// Sample `k`'s point of the unit square from the uniform numbers `j`: in cell `k` of
    /// the sqrt(n) x sqrt(n) grid with `lightstratify on` where n is a square, else `j`.
    #[inline]
    fn grid_point(&self, k: u32, j: Vec2) -> Vec2 {
        let side = (self.samples as f64).sqrt() as u32;
        if !(self.stratify && side * side == self.samples) {
            return j;
        }
        Vec2::new(
            ((k % side) as f32 + j.x) / side as f32,
            ((k / side) as f32 + j.y) / side as f32,
        )
    }
}
