//! Shared pieces of the Monte Carlo integrators: shading frames, light sampling (emitters,
//! punctual lights and the environment; the shadow rays left to the caller, which traces
//! them in batches), and the power heuristic.

use crate::light::{EnvSample, EnvironmentLight, Light};
use crate::material::Material;
use crate::math::{offset_ray_origin, Ray, Vec2, Vec3};
use crate::sampling::Sampler;
use crate::scene::{LightChoice, NextEventEstimation, Scene, SurfaceInteraction};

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
        Some(e) => scene.emitted_toward(e as usize, si.p, si.ng, -ray.dir),
        None => Vec3::ZERO,
    }
}

/// A light sample: direction, radiance arriving, and the solid-angle density; or, from a
/// delta light (point, spot, directional), the light it brings and the probability that it
/// was chosen.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction to the light point.
    pub wi: Vec3,
    /// Radiance arriving from it (zero if it faces away); from a delta light, the irradiance
    /// it brings to a surface facing it.
    pub radiance: Vec3,
    /// Density of the sample per unit solid angle (times the probability of choosing its
    /// light, where a light was chosen); from a delta light, whose direction is certain, the
    /// probability of the choice alone. Either way `f radiance cos / pdf` estimates the light.
    pub pdf: f32,
    /// From a delta light: no scattered ray can find it, so its MIS weight is 1
    /// ([`light_weight`]).
    pub delta: bool,
}

/// Whether a light sample toward `wi` lights `sp`: in front of its geometric normal, or
/// behind it too (not grazing) with `both_sides`.
#[inline]
fn on_lit_side(sp: &ShadingPoint, wi: Vec3, both_sides: bool) -> bool {
    !(wi.dot(sp.ng) <= 0.0 && !(both_sides && wi.dot(sp.ng) < 0.0))
}

/// A point on the scene's emitter `i` sampled as seen from `sp` (see
/// [`crate::light::Emitter::sample_from`]), with its radiance there ([`Scene::emitter_radiance`]), and the
/// shadow ray that decides whether it is seen, not yet traced (the callers trace shadow rays
/// in batches). `None` when the point faces away (behind the surface unless `both_sides`).
#[inline]
pub fn light_candidate(
    sp: &ShadingPoint,
    scene: &Scene,
    i: usize,
    u: Vec2,
    both_sides: bool,
) -> Option<(LightSample, Ray)> {
    let s = scene.emitters[i].sample_from(sp.p, u);
    let q = s.point;
    let to = q - sp.p;
    let d2 = to.length_squared();
    if !(s.pdf > 0.0) || d2 <= 0.0 {
        return None;
    }
    let wi = to * (1.0 / d2.sqrt());
    if !on_lit_side(sp, wi, both_sides) {
        return None;
    }
    let origin = offset_ray_origin(sp.p, sp.ng, wi);
    let shadow = Ray::segment(origin, q - origin, SHADOW_T_MAX).at_time(sp.time);
    let sample = LightSample {
        wi,
        radiance: scene.emitter_radiance(i, q),
        pdf: s.pdf,
        delta: false,
    };
    Some((sample, shadow))
}

/// The light that the punctual light `light` sends to `sp` ([`Light::incident`]) as a delta
/// sample of probability 1, and its shadow ray, not yet traced. `None` where it sends none or
/// lies behind the surface (unless `both_sides`).
#[inline]
pub fn punctual_candidate(
    sp: &ShadingPoint,
    light: &Light,
    both_sides: bool,
) -> Option<(LightSample, Ray)> {
    let inc = light.incident(sp.p)?;
    if !on_lit_side(sp, inc.wi, both_sides) {
        return None;
    }
    let shadow = inc.shadow_ray(sp.p, sp.ng, SHADOW_T_MAX).at_time(sp.time);
    let sample = LightSample {
        wi: inc.wi,
        radiance: inc.light,
        pdf: 1.0,
        delta: true,
    };
    Some((sample, shadow))
}

/// An environment draw made ahead of the vertex that uses it, with the numbers `u` it was
/// drawn with: [`EnvironmentLight::sample_each`] across a batch lets the loads of many draws
/// overlap, where one vertex at a time waits for each of them in turn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvironmentDraw {
    /// The numbers of the draw.
    pub u: Vec2,
    /// `EnvironmentLight::sample(u)`, bit for bit.
    pub sample: Option<EnvSample>,
}

/// The light of next event estimation at `sp`: the environment, a punctual light or an
/// emitter, as [`Scene::light_split`] chooses by one number; a punctual light in proportion
/// to its power ([`Scene::pick_punctual`]), an emitter as the scene's light selection says
/// ([`Scene::pick_emitter`], at `sp.p` with normal `sp.n`), each from the number stretched
/// over its kind's share; sampled as [`environment_candidate`], [`punctual_candidate`] or
/// [`light_candidate`] do, its shadow ray untested; the density (or a delta light's
/// probability) includes the probability of the choice. One shadow ray per vertex however
/// many lights there are (the path tracer's light sampling). Without an environment and
/// punctual lights every number and product is what emitter sampling alone gives.
///
/// The environment's sample comes from `drawn` where that was drawn with the same numbers
/// (a draw is a function of its numbers alone: the same bits either way).
#[inline]
pub fn one_light_candidate(
    scene: &Scene,
    sampler: &mut Sampler,
    sp: &ShadingPoint,
    both_sides: bool,
    drawn: Option<&EnvironmentDraw>,
) -> Option<(LightSample, Ray)> {
    let split = scene.light_split();
    let u = match split.choose(sampler.next_f32()) {
        LightChoice::Environment => {
            let env = scene.environment.as_ref()?;
            let u = sampler.next_2d();
            let s = match drawn {
                Some(d) if d.u == u => d.sample,
                _ => env.sample(u),
            };
            let (mut s, shadow) = environment_candidate_from(sp, s?, both_sides)?;
            s.pdf *= split.environment();
            return Some((s, shadow));
        }
        LightChoice::Punctual(u) => {
            let (light, p) = scene.pick_punctual(u)?;
            // Drawn and left unused: every light sample takes three numbers, so that the
            // numbers after it keep their dimensions (Sobol) whichever light was chosen.
            sampler.next_2d();
            let (mut s, shadow) = punctual_candidate(sp, light, both_sides)?;
            s.pdf *= p * split.punctual();
            return Some((s, shadow));
        }
        LightChoice::Emitter(u) => u,
    };
    let (i, p) = scene.pick_emitter(u, sp.p, sp.n)?;
    let u = sampler.next_2d();
    let (mut s, shadow) = light_candidate(sp, scene, i, u, both_sides)?;
    s.pdf *= p * split.emitters();
    Some((s, shadow))
}

/// The numbers that [`one_light_candidate`] would give the environment if the next draws of
/// `sampler` (a copy: it is left as it was) are a light sample's: `None` where they choose
/// another light.
#[inline]
pub fn environment_numbers_ahead(scene: &Scene, sampler: &Sampler) -> Option<Vec2> {
    let mut s = sampler.clone();
    match scene.light_split().choose(s.next_f32()) {
        LightChoice::Environment => Some(s.next_2d()),
        _ => None,
    }
}

/// The MIS weight of the light sample `s` under next event estimation `nee`, against the
/// density `bsdf_pdf` with which the surface's own sampling draws its direction (asked only
/// where it counts): the power heuristic under MIS, 1 under NEE on, and 1 for a delta light,
/// which no scattered ray can find.
#[inline(always)]
pub fn light_weight(
    s: &LightSample,
    nee: NextEventEstimation,
    bsdf_pdf: impl FnOnce() -> f32,
) -> f32 {
    if nee == NextEventEstimation::Mis && !s.delta {
        power_heuristic(s.pdf, bsdf_pdf())
    } else {
        1.0
    }
}

/// The probability that [`one_light_candidate`] at `p` (shading normal `n`) chooses emitter
/// `i`: the MIS weight of a path that hits it.
#[inline]
pub fn emitter_choice_probability(scene: &Scene, i: usize, p: Vec3, n: Vec3) -> f32 {
    scene.emitter_probability(i, p, n) * scene.light_split().emitters()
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
    environment_candidate_from(sp, env.sample(u)?, both_sides)
}

/// [`environment_candidate`] of the environment's sample `s`.
#[inline]
fn environment_candidate_from(
    sp: &ShadingPoint,
    s: EnvSample,
    both_sides: bool,
) -> Option<(LightSample, Ray)> {
    let wi = s.wi;
    if !on_lit_side(sp, wi, both_sides) {
        return None;
    }
    let shadow = Ray::new(offset_ray_origin(sp.p, sp.ng, wi), wi).at_time(sp.time);
    let sample = LightSample {
        wi,
        radiance: s.radiance,
        pdf: s.pdf,
        delta: false,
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
    nee: NextEventEstimation,
    bsdf_pdf: f32,
    dir: Vec3,
) -> f32 {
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
