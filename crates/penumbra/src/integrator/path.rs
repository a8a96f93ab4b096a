mod ahead;
mod bounce;
mod lanes;
mod pbr;

use bounce::Bounce;

use super::lighting::{
    emitter_choice_probability, environment_miss_weight, light_weight, one_light_candidate,
    power_heuristic, shade, EnvironmentDraw, ShadingPoint,
};
use super::TraceContext;
use crate::material::Material;
use crate::math::{Ray, Vec3};
use crate::sampling::warp::{
    cosine_hemisphere, to_world, uniform_hemisphere, UNIFORM_HEMISPHERE_PDF,
};
use crate::sampling::Sampler;
use crate::scene::{ImportanceSampling, NextEventEstimation, Scene};
use crate::scene::{SceneHit, SurfaceInteraction};
use crate::texture::RayCone;
use std::f32::consts::FRAC_1_PI;

/// `integrator pathtracer`: Monte Carlo path tracing with the course's options.
///
/// Depth: `maxdepth` N bounds the number of reflections a light path makes before reaching the
/// camera. Emitters seen directly count 0; light found by next event estimation at the k-th
/// hit counts k; an emitter hit by the ray leaving the k-th hit counts k. So NEE off, on and
/// MIS estimate the same image for any N. `maxdepth -1` is unbounded (Russian roulette ends
/// paths; a path is cut after 1024 bounces all the same).
///
/// Dielectrics (materials with `transmission`) always sample their own scattering function,
/// whatever `importancesampling` says. A smooth one's vertex is a delta bounce: no next event
/// estimation there, and an emitter that the ray leaving it hits counts with full weight
/// under NEE on and MIS (as for camera rays); so that this light (which counts k at the k-th
/// hit) is not lost under NEE on, a delta vertex spawns its ray up to k = N. At rough
/// dielectrics next event estimation samples lights on both sides. Russian roulette looks
/// at the throughput with the radiance scaling of refractions (1/eta^2) undone, as pbrt-v4.
///
/// The environment (`envmap`, `envcolor`) is a light like the emitters: a ray that escapes
/// the scene sees it, weighed as a ray that hits an emitter is, and next event estimation
/// chooses it with its share of the power ([`Scene::light_split`]).
///
/// Point, spot and directional lights are delta lights: next event estimation chooses them
/// beside the environment and the emitters, and their samples count in full (MIS weight 1);
/// no scattered ray can hit one, so under `nexteventestimation off` they light nothing, and
/// light from them through a smooth dielectric (a caustic) is never found.
#[derive(Clone, Copy, Debug)]
pub struct PathIntegrator {
    max_bounces: u32,
    nee: NextEventEstimation,
    /// With Russian roulette: the first bounce it may end.
    roulette_from: Option<u32>,
    sampling: ImportanceSampling,
}

const UNLIMITED: u32 = 1024;

impl PathIntegrator {
    /// From the scene's settings.
    pub fn new(
        max_depth: i32,
        nee: NextEventEstimation,
        roulette_from: Option<u32>,
        sampling: ImportanceSampling,
    ) -> Self {
        let max_bounces = if max_depth < 0 {
            UNLIMITED
        } else {
            max_depth as u32
        };
        PathIntegrator {
            max_bounces,
            nee,
            roulette_from,
            sampling,
        }
    }

    /// Density of this integrator's direction sampling. Always inlined: called out of line,
    /// its vectors went through memory and their loads stalled on store forwarding (perf).
    #[inline(always)]
    fn direction_pdf(&self, m: &crate::material::Material, sp: &ShadingPoint, wi: Vec3) -> f32 {
        match self.sampling {
            ImportanceSampling::Hemisphere => {
                if sp.n.dot(wi) > 0.0 {
                    UNIFORM_HEMISPHERE_PDF
                } else {
                    0.0
                }
            }
            ImportanceSampling::Cosine => sp.n.dot(wi).max(0.0) * FRAC_1_PI,
            ImportanceSampling::Brdf => m.pdf(sp.n, sp.wo, wi),
        }
    }

    /// Radiance along `camera_ray`, the path traced one ray at a time.
    pub fn radiance(&self, scene: &Scene, camera_ray: &Ray, ctx: &mut TraceContext) -> Vec3 {
        let mut path = PathState::new(*camera_ray, scene.camera_cone());
        loop {
            ctx.rays += 1;
            let hit = scene.intersect(&path.ray);
            let step = self.vertex(scene, &mut path, hit.as_ref(), &mut ctx.sampler);
            if let Some(light) = step.light {
                ctx.rays += 1;
                if !scene.occluded(&light.shadow) {
                    path.l += light.radiance;
                } else if scene.has_tinted_shadows() {
                    path.l += light.radiance * scene.shadow_transmittance(&light.shadow);
                }
            }
            if !step.continues {
                return path.l;
            }
        }
    }

    /// The radiance of many paths at once (a wavefront): each bounce traces the rays of all
    /// paths still going as one batch, then their shadow rays as another
    /// ([`Scene::intersect_batch`], [`Scene::occluded_batch`]), so the queries can share
    /// work. Path `i` draws from `samplers[i]` and ends with its radiance in `paths[i].l`,
    /// bit for bit what [`PathIntegrator::radiance`] returns for it: every vertex does the
    /// same arithmetic in the same order, only the order of paths changes. Rays traced are
    /// added to `rays`. `scratch` holds the buffers between calls (allocated once, not per
    /// wavefront: their fresh pages cost a tenth of the Mitsuba box's time).
    pub fn radiance_batch(
        &self,
        scene: &Scene,
        paths: &mut [PathState],
        samplers: &mut [Sampler],
        rays: &mut u64,
        scratch: &mut BatchScratch,
    ) {
        debug_assert_eq!(paths.len(), samplers.len());
        let BatchScratch {
            active,
            queries,
            hits,
            blocked,
            bounce,
            group,
            scalar,
            ahead,
        } = scratch;
        active.clear();
        active.extend(0..paths.len());
        // The rays of the paths still going, in `active`'s order: the paths' own `ray` is
        // current only for the first bounce and after scalar vertices (the lanes write
        // their next rays here alone, `Bounce::push_path`).
        queries.clear();
        queries.extend(paths.iter().map(|p| p.ray));
        while !active.is_empty() {
            hits.resize(queries.len(), None);
            scene.intersect_batch(queries, hits);
            bounce.start(active.len());
            // The lanes take what they can; the rest (`scalar`, positions in `active`) go
            // one by one after the batch's work ahead of them. Paths are independent, so the
            // order in which their vertices run changes no number.
            scalar.clear();
            for (k, ((&i, hit), ray)) in active
                .iter()
                .zip(hits.iter())
                .zip(queries.iter())
                .enumerate()
            {
                let (path, sampler) = (&mut paths[i], &mut samplers[i]);
                if self.queue_lane(scene, group, (i, ray), hit.as_ref(), (path, sampler)) {
                    if group.is_full() {
                        self.run_lanes(scene, group, (paths, samplers), bounce);
                    }
                    continue;
                }
                scalar.push(k);
            }
            self.work_ahead(scene, (paths, samplers), (active, hits), scalar, ahead);
            for (n, &k) in scalar.iter().enumerate() {
                Self::prefetch_escape(scene, (hits, queries), scalar, n);
                let i = active[k];
                let path = &mut paths[i];
                path.ray = queries[k];
                let step = self.vertex(scene, path, hits[k].as_ref(), &mut samplers[i]);
                bounce.push(i, step, path.ray);
            }
            self.run_lanes(scene, group, (paths, samplers), bounce);
            let shadows = bounce.shadows();
            blocked.resize(shadows.len(), false);
            scene.occluded_batch(shadows, blocked);
            for ((i, radiance), &b) in bounce.lights().zip(blocked.iter()) {
                // A select, not a jump: whether a shadow ray is blocked is unpredictable.
                let l = paths[i].l;
                paths[i].l = if b { l } else { l + radiance };
            }
            if scene.has_tinted_shadows() {
                // Light through thin panes, which the opaque query counts as blocking.
                for (((i, radiance), &b), shadow) in
                    bounce.lights().zip(blocked.iter()).zip(shadows)
                {
                    if b {
                        paths[i].l += radiance * scene.shadow_transmittance(shadow);
                    }
                }
            }
            *rays += (queries.len() + shadows.len()) as u64;
            active.clear();
            active.extend_from_slice(bounce.next());
            bounce.take_rays(queries);
        }
    }

    /// One vertex of `path`: `hit` is what its ray found. Adds the emission seen there,
    /// draws the light sample of next event estimation (returned with its shadow ray, for the
    /// caller to trace) and the next direction, and says whether the path goes on.
    ///
    /// Lane twin: `lane_vertex` (`path/lanes/vertex.rs`) does the same steps for sixteen
    /// paths on flat Lambertian triangles; a change here goes there too, and the
    /// wavefront-against-one-path tests (`render/tile.rs`) fail until it does.
    fn vertex(
        &self,
        scene: &Scene,
        path: &mut PathState,
        hit: Option<&SceneHit>,
        sampler: &mut Sampler,
    ) -> VertexStep {
        let Some(hit) = hit else {
            path.escape(scene, self.nee);
            return VertexStep::END;
        };
        let ray = path.ray;
        let mut si = scene.surface(&ray, hit);
        if scene.has_tinted_shadows() && scene.material(&si).is_thin_pane() {
            return path.through_pane(scene.material(&si), hit);
        }
        if scene.has_textures() {
            path.cone = path.cone.advance(hit.t * ray.dir.length());
        }
        if let Some(ei) = si.emitter {
            let e = &scene.emitters[ei as usize];
            let le = scene.emitted_toward(ei as usize, si.p, si.ng, -ray.dir);
            let weight = if path.vertex == 1 || path.prev_delta {
                1.0
            } else {
                match self.nee {
                    NextEventEstimation::Off => 1.0,
                    NextEventEstimation::On => 0.0,
                    NextEventEstimation::Mis => power_heuristic(
                        path.prev_pdf,
                        e.pdf_from(ray.origin, si.p, si.ng)
                            * emitter_choice_probability(
                                scene,
                                ei as usize,
                                path.prev_p,
                                path.prev_n,
                            ),
                    ),
                }
            };
            path.l += path.beta * le * weight;
        }
        let m = &*scene.shade(&ray, hit, &mut si, path.cone.width);
        if m.is_dielectric() {
            return self.dielectric_vertex(scene, sampler, (m, &si, hit), path);
        }
        if m.brdf == crate::material::BrdfKind::Pbr {
            return self.pbr_vertex(scene, sampler, (m, &si, hit), path);
        }
        if m.diffuse == Vec3::ZERO && m.specular == Vec3::ZERO {
            return VertexStep::END;
        }
        let sp = ShadingPoint::new(&si, &ray);
        let mut light = None;
        if path.vertex <= self.max_bounces && self.nee != NextEventEstimation::Off {
            if let Some((s, shadow)) =
                one_light_candidate(scene, sampler, &sp, false, path.env_ahead.as_ref())
            {
                let w = light_weight(&s, self.nee, || self.direction_pdf(m, &sp, s.wi));
                light = Some(PendingLight {
                    shadow,
                    radiance: path.beta * shade(m, &sp, &s) * w,
                });
            }
        }
        let end = VertexStep {
            light,
            continues: false,
        };
        if !self.goes_on(sampler, path, false) {
            return end;
        }
        let u = sampler.next_2d();
        let wi = match self.sampling {
            ImportanceSampling::Hemisphere => to_world(sp.n, uniform_hemisphere(u)),
            ImportanceSampling::Cosine => to_world(sp.n, cosine_hemisphere(u)),
            ImportanceSampling::Brdf => m.sample(sp.n, sp.wo, sampler.next_f32(), u),
        };
        let pdf = self.direction_pdf(m, &sp, wi);
        let cos = sp.n.dot(wi);
        if !(pdf > 0.0) || cos <= 0.0 || wi.dot(sp.ng) <= 0.0 {
            return end;
        }
        path.beta *= m.eval(sp.n, sp.wo, wi) * (cos / pdf);
        (path.prev_p, path.prev_n) = (sp.p, sp.n);
        path.bounce_cone(scene, hit, None);
        path.advance(sp.spawn(wi), pdf, false, light)
    }

    /// Whether `path` spawns a ray at its vertex (`delta`: a smooth dielectric's): within the
    /// depth limit, and surviving roulette (which may scale its throughput).
    #[inline]
    fn goes_on(&self, sampler: &mut Sampler, path: &mut PathState, delta: bool) -> bool {
        path.vertex <= self.spawn_limit(delta)
            && self.survives_roulette(sampler, path.vertex, &mut path.beta, path.eta_scale)
    }

    /// The last vertex that may spawn a ray (`delta`: from a smooth dielectric): under NEE
    /// on, light found by the ray leaving vertex k counts k + 1 > N except at delta vertices.
    #[inline]
    fn spawn_limit(&self, delta: bool) -> u32 {
        if self.nee == NextEventEstimation::On && !delta {
            self.max_bounces.saturating_sub(1)
        } else {
            self.max_bounces
        }
    }

    /// Russian roulette on the bounce that leaves the `vertex`-th hit (bounce `vertex`), if
    /// roulette is on from that bounce: continues with p = min(max(beta eta_scale), 1) and
    /// divides `beta` by p; false when the path ends.
    #[inline]
    fn survives_roulette(
        &self,
        sampler: &mut Sampler,
        vertex: u32,
        beta: &mut Vec3,
        eta_scale: f32,
    ) -> bool {
        if self.roulette_from.is_none_or(|from| vertex < from) {
            return true;
        }
        let p = (*beta * eta_scale).max_element().min(1.0);
        if !(sampler.next_f32() < p) {
            return false;
        }
        *beta *= 1.0 / p;
        true
    }

    /// A vertex on a dielectric: next event estimation (rough ones only, toward lights on
    /// both sides), then the scattered ray, with its density and whether it left a delta
    /// lobe.
    fn dielectric_vertex(
        &self,
        scene: &Scene,
        sampler: &mut Sampler,
        (m, si, hit): (&Material, &SurfaceInteraction, &SceneHit),
        path: &mut PathState,
    ) -> VertexStep {
        let sp = ShadingPoint::new(si, &path.ray);
        // The outward shading normal: the dielectric's inside is behind it.
        let n = if sp.front { sp.n } else { -sp.n };
        let delta = m.is_delta_dielectric();
        let mut light = None;
        if !delta && path.vertex <= self.max_bounces && self.nee != NextEventEstimation::Off {
            // Shading and geometric normals must agree on the side (no leaks).
            if let Some((s, shadow)) =
                one_light_candidate(scene, sampler, &sp, true, path.env_ahead.as_ref())
                    .filter(|(s, _)| (n.dot(s.wi) > 0.0) == (si.ng.dot(s.wi) > 0.0))
            {
                let w = light_weight(&s, self.nee, || m.dielectric_pdf(n, sp.wo, s.wi));
                let f = m.dielectric_eval(n, sp.wo, s.wi);
                light = Some(PendingLight {
                    shadow,
                    radiance: path.beta * f * s.radiance * (n.dot(s.wi).abs() / s.pdf * w),
                });
            }
        }
        let end = VertexStep {
            light,
            continues: false,
        };
        if !self.goes_on(sampler, path, delta) {
            return end;
        }
        let u = sampler.next_2d();
        let Some(s) = m.dielectric_sample(n, sp.wo, sampler.next_f32(), u) else {
            return end;
        };
        // Reflections stay on the viewer's side of the geometry, refractions cross it.
        if (s.wi.dot(sp.ng) > 0.0) == s.transmitted || !(s.pdf > 0.0) {
            return end;
        }
        path.beta *= s.weight;
        path.eta_scale *= s.eta * s.eta;
        (path.prev_p, path.prev_n) = (sp.p, sp.n);
        let mirror = (s.delta && !s.transmitted).then(|| sp.n.dot(sp.wo));
        path.bounce_cone(scene, hit, mirror);
        path.advance(sp.spawn(s.wi), s.pdf, s.delta, light)
    }
}

/// The buffers of [`PathIntegrator::radiance_batch`], kept from one wavefront to the next.
#[derive(Default)]
pub struct BatchScratch {
    /// The paths still going.
    active: Vec<usize>,
    /// Their rays, and what the rays hit.
    queries: Vec<Ray>,
    hits: Vec<Option<SceneHit>>,
    /// Whether each shadow ray is blocked.
    blocked: Vec<bool>,
    bounce: Bounce,
    group: lanes::LaneGroup,
    /// The vertices of a bounce that the lanes leave, as positions in `active`.
    scalar: Vec<usize>,
    ahead: ahead::Ahead,
}

/// A path between two vertices: what [`PathIntegrator`] carries from one hit to the next.
#[derive(Clone, Copy, Debug)]
pub struct PathState {
    /// Radiance gathered so far.
    pub l: Vec3,
    /// Throughput: the product of BSDF weights along the path.
    beta: Vec3,
    /// The ray to trace next (in a wavefront, the batch keeps it instead: `radiance_batch`).
    ray: Ray,
    /// Density of the direction that produced `ray` (for MIS at an emitter it hits).
    prev_pdf: f32,
    /// The point and shading normal of the vertex that spawned `ray`, where next event
    /// estimation chose its light: the probability of that choice of an emitter that `ray`
    /// hits is asked there (MIS). Set by the scalar vertex only, which takes every vertex
    /// under a selection that looks at them ([`crate::fast_paths::lane_vertices`]).
    prev_p: Vec3,
    prev_n: Vec3,
    /// The ray left a delta lobe (smooth dielectric): no light sampling could find it.
    prev_delta: bool,
    /// Product of eta'^2 over refractions: `beta * eta_scale` is free of radiance scaling.
    eta_scale: f32,
    /// Index of the vertex that `ray` will find (1 for the camera ray's).
    vertex: u32,
    /// The ray cone about the path, advanced to the last vertex (kept only in scenes with
    /// textures, whose lookups it sizes: `texture/footprint.rs`).
    cone: RayCone,
    /// The environment's draw for this vertex's light sample, made ahead of it across the
    /// batch (`ahead.rs`); used only where the vertex draws the same numbers.
    env_ahead: Option<EnvironmentDraw>,
}

impl PathState {
    /// The step of a vertex that scattered into `ray` (direction density `pdf`, from a delta
    /// lobe or not) after its throughput was updated: the path goes on unless that
    /// throughput is zero or not finite.
    #[inline]
    fn advance(
        &mut self,
        ray: Ray,
        pdf: f32,
        delta: bool,
        light: Option<PendingLight>,
    ) -> VertexStep {
        if self.beta == Vec3::ZERO || !self.beta.is_finite() {
            return VertexStep {
                light,
                continues: false,
            };
        }
        self.prev_pdf = pdf;
        self.prev_delta = delta;
        self.ray = ray;
        self.vertex += 1;
        VertexStep {
            light,
            continues: true,
        }
    }

    /// Passes a thin pane ([`crate::material::Material::is_thin_pane`]) at `hit`: the same
    /// ray goes on past it, tinted, as if the pane were not a vertex (no bounce counted, the
    /// light-sampling state of the vertex before kept). So the light that next event
    /// estimation found through the pane (`Scene::shadow_transmittance`) is not counted again
    /// where this ray meets the light.
    #[inline(never)]
    fn through_pane(&mut self, pane: &Material, hit: &SceneHit) -> VertexStep {
        self.beta *= pane.transmission;
        self.ray.t_min = hit.t;
        VertexStep {
            light: None,
            continues: self.beta != Vec3::ZERO,
        }
    }

    /// Adds the environment seen by the ray that hit nothing, weighed as an emitter hit is:
    /// in full from the camera (where `envvisible` decides) or after a delta bounce, else as
    /// [`environment_miss_weight`] says for the density that sampled the ray.
    #[inline(never)]
    fn escape(&mut self, scene: &Scene, nee: NextEventEstimation) {
        let Some(env) = &scene.environment else {
            return;
        };
        let camera_ray = self.vertex == 1;
        let le = scene.environment_seen(&self.ray, camera_ray);
        let weight = if camera_ray || self.prev_delta {
            1.0
        } else {
            environment_miss_weight(scene, env, nee, self.prev_pdf, self.ray.dir)
        };
        self.l += self.beta * le * weight;
    }

    /// The cone leaving this path's vertex at `hit` (in scenes with textures): after a
    /// mirror reflection (`mirror`: the cosine between the ray and the shading normal) or
    /// any other bounce, as [`Scene::cone_after_mirror`] and [`Scene::cone_after_bounce`]
    /// say.
    #[inline]
    fn bounce_cone(&mut self, scene: &Scene, hit: &SceneHit, mirror: Option<f32>) {
        if scene.has_textures() {
            self.cone = match mirror {
                Some(cos) => scene.cone_after_mirror(self.cone, hit, cos),
                None => scene.cone_after_bounce(self.cone),
            };
        }
    }

    /// A path starting with `camera_ray`, whose cone is `cone` ([`Scene::camera_cone`]).
    pub fn new(camera_ray: Ray, cone: RayCone) -> Self {
        PathState {
            l: Vec3::ZERO,
            beta: Vec3::ONE,
            ray: camera_ray,
            prev_pdf: 0.0,
            prev_p: Vec3::ZERO,
            prev_n: Vec3::ZERO,
            prev_delta: false,
            eta_scale: 1.0,
            vertex: 1,
            cone,
            env_ahead: None,
        }
    }
}

/// Light found by next event estimation: `radiance` counts if `shadow` is unblocked.
#[derive(Clone, Copy)]
struct PendingLight {
    shadow: Ray,
    radiance: Vec3,
}

/// What a vertex leaves to do: a shadow ray to trace, and whether the path goes on.
#[derive(Clone, Copy)]
struct VertexStep {
    light: Option<PendingLight>,
    continues: bool,
}

impl VertexStep {
    /// The path ends with nothing left to trace.
    const END: VertexStep = VertexStep {
        light: None,
        continues: false,
    };
}
