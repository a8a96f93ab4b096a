//! Shared pieces of the Monte Carlo integrators: shading frames, light sampling (emitters
//! and the environment; the shadow rays left to the caller, which traces them in batches),
//! and the power heuristic.

use crate::light::{Emitter, EnvironmentLight};
use crate::material::Material;
use crate::math::{offset_ray_origin, Ray, Vec2, Vec3};
use crate::sampling::Sampler;
use crate::scene::{Scene, SurfaceInteraction};

/// The far end of a shadow ray toward a point `q` of a light (its direction the segment to
/// `q`): short of the light's own surface, which must not count as a blocker.
pub(crate) const SHADOW_T_MAX: f32 = 1.0 - 1e-4;

/// A hit prepared for shading: normals turned toward the viewer, the unit direction to it.
#[derive(Clone, Copy, Debug)]
pub struct ShadingPoint {
    /// Hit point.
    pub p: Vec3,
    /// Geometric normal on the viewer's side.
    pub ng: Vec3,
    /// Shading normal on the viewer's side.
    pub n: Vec3,
    /// Unit direction toward the viewer.
    pub wo: Vec3,
    /// Time of the ray that found the point: rays leaving it are cast at the same time.
    pub time: f32,
    /// The viewer is on the surface's front side (`ng`, `n` are the surface's own normals,
    /// not flipped): the outward normal of a dielectric is `n` if so, `-n` if not.
    pub front: bool,
}

impl ShadingPoint {
    /// Orients `si` toward the origin of `ray` (surfaces are shaded on both sides).
    #[inline]
    pub fn new(si: &SurfaceInteraction, ray: &Ray) -> Self {
        let wo = -ray.dir.normalize();
        let front = !(si.ng.dot(wo) < 0.0);
        let (ng, n) = if !front {
            (-si.ng, -si.ns)
        } else {
            (si.ng, si.ns)
        };
        ShadingPoint {
            p: si.p,
            ng,
            n,
            wo,
            time: ray.time,
            front,
        }
    }

    /// A ray leaving the surface toward `dir`.
    #[inline]
    pub fn spawn(&self, dir: Vec3) -> Ray {
        Ray::new(offset_ray_origin(self.p, self.ng, dir), dir).at_time(self.time)
    }
}

/// Radiance an emitter sends back along `ray` at a hit on it.
#[inline]
pub fn emitted(scene: &Scene, si: &SurfaceInteraction, ray: &Ray) -> Vec3 {
    match si.emitter {
        Some(e) => scene.emitters[e as usize].radiance_toward(si.ng, -ray.dir),
        None => Vec3::ZERO,
    }
}

/// A light sample: direction, distance, radiance arriving, and the solid-angle density.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction to the light point.
    pub wi: Vec3,
    /// Radiance arriving from it (zero if it faces away).
    pub radiance: Vec3,
    /// Density of the sample per unit solid angle.
    pub pdf: f32,
}

/// A point on `e` sampled as seen from `sp` (see [`Emitter::sample_from`]) and the shadow ray
/// that decides whether it is seen, not yet traced (the callers trace shadow rays in
/// batches). `None` when the point faces away (behind the surface unless `both_sides`).
#[inline]
pub fn light_candidate(
    sp: &ShadingPoint,
    e: &Emitter,
    u: Vec2,
    both_sides: bool,
) -> Option<(LightSample, Ray)> {
    let s = e.sample_from(sp.p, u);
    let q = s.point;
    let to = q - sp.p;
    let d2 = to.length_squared();
    if !(s.pdf > 0.0) || d2 <= 0.0 {
        return None;
    }
    let wi = to * (1.0 / d2.sqrt());
    if wi.dot(sp.ng) <= 0.0 && !(both_sides && wi.dot(sp.ng) < 0.0) {
        return None;
    }
    let origin = offset_ray_origin(sp.p, sp.ng, wi);
    let shadow = Ray::segment(origin, q - origin, SHADOW_T_MAX).at_time(sp.time);
    let sample = LightSample {
        wi,
        radiance: e.radiance,
        pdf: s.pdf,
    };
    Some((sample, shadow))
}

/// The light of next event estimation at `sp`: the environment with probability
/// [`Scene::environment_probability`], else an emitter chosen as the scene's light selection
/// says ([`Scene::pick_emitter`], at `sp.p` with normal `sp.n`, from the same number
/// stretched over the rest), sampled as [`environment_candidate`] or [`light_candidate`]
/// do, its shadow ray untested; the density includes the probability of the choice. One
/// shadow ray per vertex however many lights there are (the path tracer's light sampling).
/// Without an environment the choice probability of the environment is 0 and every number
/// and product is what emitter sampling alone gives.
#[inline]
pub fn one_light_candidate(
    scene: &Scene,
    sampler: &mut Sampler,
    sp: &ShadingPoint,
    both_sides: bool,
) -> Option<(LightSample, Ray)> {
    let p_env = scene.environment_probability();
    let u = match light_choice(p_env, sampler.next_f32()) {
        LightChoice::Environment => {
            let env = scene.environment.as_ref()?;
            let (mut s, shadow) = environment_candidate(sp, env, sampler.next_2d(), both_sides)?;
            s.pdf *= p_env;
            return Some((s, shadow));
        }
        LightChoice::Emitter(u) => u,
    };
    let (i, p) = scene.pick_emitter(u, sp.p, sp.n)?;
    let u = sampler.next_2d();
    let (mut s, shadow) = light_candidate(sp, &scene.emitters[i], u, both_sides)?;
    s.pdf *= p * (1.0 - p_env);
    Some((s, shadow))
}

/// What the number `u` of [`one_light_candidate`]'s light choice picks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightChoice {
    /// The environment.
    Environment,
    /// An emitter, chosen by this number (`u` stretched over the emitters' share).
    Emitter(f32),
}

/// The light that `u` chooses where the environment is chosen with probability `p_env`
/// (0 without one: then every `u` goes to the emitters unchanged).
#[inline]
pub fn light_choice(p_env: f32, u: f32) -> LightChoice {
    if !(p_env > 0.0) {
        LightChoice::Emitter(u)
    } else if u < p_env {
        LightChoice::Environment
    } else {
        LightChoice::Emitter(((u - p_env) / (1.0 - p_env)).min(ONE_MINUS_EPSILON))
    }
}

/// The largest f32 below 1: where a number in [0, 1) is stretched, it stays below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// The probability that [`one_light_candidate`] at `p` (shading normal `n`) chooses emitter
/// `i`: the MIS weight of a path that hits it.
#[inline]
pub fn emitter_choice_probability(scene: &Scene, i: usize, p: Vec3, n: Vec3) -> f32 {
    scene.emitter_probability(i, p, n) * (1.0 - scene.environment_probability())
}

/// A direction toward the environment drawn with `u` ([`EnvironmentLight::sample`]) as seen
/// from `sp`, and its shadow ray, which reaches to infinity (anything at all in the way
/// blocks it). `None` where the draw fell on a pole or the direction lies behind the surface
/// (unless `both_sides`).
#[inline]
pub fn environment_candidate(
    sp: &ShadingPoint,
    env: &EnvironmentLight,
    u: Vec2,
    both_sides: bool,
) -> Option<(LightSample, Ray)> {
    let s = env.sample(u)?;
    let wi = s.wi;
    if wi.dot(sp.ng) <= 0.0 && !(both_sides && wi.dot(sp.ng) < 0.0) {
        return None;
    }
    let shadow = Ray::new(offset_ray_origin(sp.p, sp.ng, wi), wi).at_time(sp.time);
    let sample = LightSample {
        wi,
        radiance: s.radiance,
        pdf: s.pdf,
    };
    Some((sample, shadow))
}

/// The MIS weight of the environment seen along `dir` by a ray that a surface sampled with
/// density `bsdf_pdf` (not a delta lobe), under next event estimation `nee`: full without
/// light sampling, none under NEE on (the light sample counted it), the power heuristic
/// against the environment's density times its choice probability under MIS.
#[inline]
pub fn environment_miss_weight(
    scene: &Scene,
    env: &EnvironmentLight,
    nee: crate::scene::NextEventEstimation,
    bsdf_pdf: f32,
    dir: Vec3,
) -> f32 {
    use crate::scene::NextEventEstimation;
    match nee {
        NextEventEstimation::Off => 1.0,
        NextEventEstimation::On => 0.0,
        NextEventEstimation::Mis => {
            power_heuristic(bsdf_pdf, env.pdf(dir) * scene.environment_probability())
        }
    }
}

/// The power heuristic (beta = 2) weight of a sample from the strategy of density `a`.
/// Lane twin: `power_heuristic` in `integrator/path/lanes/vertex.rs` (the same operations per lane).
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 == 0.0 {
        0.0
    } else {
        a2 / (a2 + b2)
    }
}

/// The material's reflected radiance from one light sample.
#[inline]
pub fn shade(m: &Material, sp: &ShadingPoint, s: &LightSample) -> Vec3 {
    m.eval(sp.n, sp.wo, s.wi) * s.radiance * (sp.n.dot(s.wi).max(0.0) / s.pdf)
}
