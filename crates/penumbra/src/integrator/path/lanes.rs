//! The path vertex of sixteen paths at once, for the common case of the wavefront: a hit on a
//! flat triangle of the scene's batch mesh whose material is diffuse only (Lambertian), lit
//! by planar emitters (quad lights, emissive triangles).
//!
//! The scalar vertex ([`PathIntegrator::vertex`]) spends most of its time in arithmetic on
//! one path; here that arithmetic runs over sixteen lanes ([`crate::math::lanes`]), in one
//! 16-wide instruction each under AVX-512 (two under AVX2). What cannot be vectorised stays
//! per path: reading its triangle, emitter and material, drawing its sampler's numbers (in
//! the order the scalar vertex draws them), and writing its answers back. Every lane does
//! the scalar vertex's IEEE operations in the same order, so the results are bit for bit
//! those of the scalar vertex (the wavefront-against-one-path tests hold them to it). Paths
//! outside the case (other objects, vertex normals, glossy or glass materials, a light
//! sample that picks a sphere) take the scalar vertex.

use super::{PathIntegrator, PathState, PendingLight, VertexStep};
use crate::light::{Emitter, EmitterShape};
use crate::math::lanes::{F32s, Mask, Vec3s, LANES};
use crate::math::{Ray, Vec3};
use crate::sampling::warp::{circle, UNIFORM_HEMISPHERE_PDF};
use crate::sampling::{Sampler, SamplerLanes};
use crate::scene::{ImportanceSampling, NextEventEstimation, Scene, SceneHit};
use std::f32::consts::FRAC_1_PI;

/// Up to [`LANES`] paths whose vertices wait for the lanes, their inputs gathered.
#[derive(Default)]
pub(super) struct LaneGroup {
    /// The paths, in lane order.
    paths: [usize; LANES],
    /// Lanes filled; the others hold what an earlier group left (computed, not read).
    len: usize,
    inputs: Box<LaneInputs>,
    outputs: Box<LaneOutputs>,
    samplers: Box<SamplerLanes>,
}

impl LaneGroup {
    /// Whether a group of sixteen is ready.
    #[inline]
    pub(super) fn is_full(&self) -> bool {
        self.len == LANES
    }
}

/// The inputs of all lanes, one array per quantity.
#[derive(Default)]
struct LaneInputs {
    origin: Vec3s,
    dir: Vec3s,
    /// Barycentrics of the hit (second and third vertex).
    u: F32s,
    v: F32s,
    p0: Vec3s,
    p1: Vec3s,
    p2: Vec3s,
    diffuse: Vec3s,
    /// The triangle hit is an emitter: its radiance, area and probability of being chosen.
    hit_emitter: Mask,
    le: Vec3s,
    le_area: F32s,
    le_choice: F32s,
    beta: Vec3s,
    l: Vec3s,
    prev_pdf: F32s,
    /// Emission found here counts in full (camera ray, or the ray left a delta lobe).
    full_weight: Mask,
    eta_scale: F32s,
    /// Next event estimation draws the point `a w0 + b w1 + c w2` of a planar emitter (see
    /// [`planar_corners`]), the one that `u_pick` chooses.
    nee: Mask,
    u_pick: F32s,
    light_triangle: Mask,
    light_a: Vec3s,
    light_b: Vec3s,
    light_c: Vec3s,
    light_normal: Vec3s,
    light_area: F32s,
    light_radiance: Vec3s,
    light_choice: F32s,
    u_light: [F32s; 2],
    /// The vertex may spawn a ray (within the depth limit).
    spawn: Mask,
    /// Russian roulette decides whether it does, with `u_roulette`.
    roulette: Mask,
    u_roulette: F32s,
    u_direction: [F32s; 2],
}

/// What the vertex leaves in each lane.
#[derive(Default)]
struct LaneOutputs {
    /// Radiance gathered, the emission found here included.
    l: Vec3s,
    /// A light sample to test: its shadow ray and the radiance it brings if unblocked.
    light: Mask,
    light_radiance: Vec3s,
    shadow_origin: Vec3s,
    shadow_dir: Vec3s,
    /// The path goes on with this throughput along this ray, of this density.
    continues: Mask,
    beta: Vec3s,
    origin: Vec3s,
    dir: Vec3s,
    pdf: F32s,
}

/// The corners and kind of a planar emitter, as the lanes sample it: the point for `u` is
/// `a w0 + b w1 + c w2`, with weights `(1, u.x, u.y)` for a parallelogram (corner and two
/// edges: [`Emitter::sample_area`]'s `corner + ab u.x + ac u.y`, since `corner * 1` is
/// `corner`) and the square-root parametrisation's for a triangle. `None` for spheres.
#[inline]
fn planar_corners(e: &Emitter) -> Option<([Vec3; 3], bool)> {
    match e.shape {
        EmitterShape::Parallelogram { corner, ab, ac } => Some(([corner, ab, ac], false)),
        EmitterShape::Triangle { p } => Some((p, true)),
        EmitterShape::Sphere(_) | EmitterShape::Ellipsoid(_) => None,
    }
}

/// Draws lane `k`'s numbers from `s` in the scalar vertex's order (its flags set by
/// `lane_flags`), with the emitter that light sampling picks; false when that emitter is
/// not planar.
fn draw_lane(
    scene: &Scene,
    x: &mut LaneInputs,
    k: usize,
    sampling: ImportanceSampling,
    s: &mut Sampler,
) -> bool {
    if x.nee.0[k] {
        let u = s.next_f32();
        if !picks_planar(scene, u) {
            return false;
        }
        x.u_pick.0[k] = u;
        let u = s.next_2d();
        x.u_light[0].0[k] = u.x;
        x.u_light[1].0[k] = u.y;
    }
    if x.spawn.0[k] {
        if x.roulette.0[k] {
            x.u_roulette.0[k] = s.next_f32();
        }
        let u = s.next_2d();
        x.u_direction[0].0[k] = u.x;
        x.u_direction[1].0[k] = u.y;
        if sampling == ImportanceSampling::Brdf {
            s.next_f32();
        }
    }
    true
}

/// Whether the lanes run with AVX-512 (F, BW, DQ, VL; `PENUMBRA_SIMD` can turn it off).
#[cfg(target_arch = "x86_64")]
#[inline]
fn lanes_avx512() -> bool {
    crate::accel::wide::avx512_enabled()
        && std::is_x86_feature_detected!("avx512bw")
        && std::is_x86_feature_detected!("avx512dq")
        && std::is_x86_feature_detected!("avx512vl")
}

/// Whether the emitter that `u` picks is planar.
#[inline]
fn picks_planar(scene: &Scene, u: f32) -> bool {
    scene
        .pick_emitter(u)
        .is_some_and(|(i, _)| planar_corners(&scene.emitters[i]).is_some())
}

/// The emitters that the first `len` lanes' `u_pick` choose, for those that sample one: their
/// corners, normal, area, radiance and the probability of the choice. One pass over all
/// lanes after their draws: each choice waits on its draw and on the emitter's data, and
/// sixteen of them side by side overlap.
fn pick_lights(scene: &Scene, x: &mut LaneInputs, len: usize) {
    for k in 0..len {
        if !x.nee.0[k] {
            continue;
        }
        let Some((i, choice)) = scene.pick_emitter(x.u_pick.0[k]) else {
            continue;
        };
        let e = &scene.emitters[i];
        // Planar: checked when the lane was drawn (or all emitters are).
        let Some((corners, triangle)) = planar_corners(e) else {
            continue;
        };
        x.light_triangle.0[k] = triangle;
        x.light_a.set(k, corners[0]);
        x.light_b.set(k, corners[1]);
        x.light_c.set(k, corners[2]);
        x.light_normal.set(k, e.normal);
        x.light_area.0[k] = e.area;
        x.light_radiance.set(k, e.radiance);
        x.light_choice.0[k] = choice;
    }
}

impl PathIntegrator {
    /// Queues the vertex of path `path` for the lanes if its hit is of their case, drawing
    /// its sampler's numbers; returns false (touching nothing) if the scalar vertex must
    /// take it.
    #[inline]
    pub(super) fn queue_lane(
        &self,
        scene: &Scene,
        group: &mut LaneGroup,
        path: usize,
        hit: Option<&SceneHit>,
        (state, sampler): (&PathState, &mut Sampler),
    ) -> bool {
        let Some(hit) = hit else {
            return false;
        };
        let Some(t) = scene.flat_batch_triangle(hit) else {
            return false;
        };
        let m = scene.material_at(t.material);
        if m.is_dielectric() || m.specular != Vec3::ZERO || m.specular_probability() != 0.0 {
            return false;
        }
        let k = group.len;
        let x = &mut *group.inputs;
        self.lane_flags(scene, x, k, state);
        // With only planar emitters the numbers are drawn for all lanes at once when they
        // run (`draw_lanes`); else here, where a sphere may be picked: from a copy, kept
        // only if none is.
        if !scene.emitters_planar() {
            let mut copy = sampler.clone();
            if !draw_lane(scene, x, k, self.sampling, &mut copy) {
                return false;
            }
            *sampler = copy;
        }
        x.origin.set(k, state.ray.origin);
        x.dir.set(k, state.ray.dir);
        x.u.0[k] = hit.u;
        x.v.0[k] = hit.v;
        x.p0.set(k, t.p[0]);
        x.p1.set(k, t.p[1]);
        x.p2.set(k, t.p[2]);
        x.diffuse.set(k, m.diffuse);
        x.beta.set(k, state.beta);
        x.l.set(k, state.l);
        x.prev_pdf.0[k] = state.prev_pdf;
        x.full_weight.0[k] = state.vertex == 1 || state.prev_delta;
        x.eta_scale.0[k] = state.eta_scale;
        x.hit_emitter.0[k] = t.emitter.is_some();
        if let Some(ei) = t.emitter {
            let e = &scene.emitters[ei as usize];
            x.le.set(k, e.radiance);
            x.le_area.0[k] = e.area;
            x.le_choice.0[k] = scene.emitter_probability(ei as usize);
        }
        group.paths[k] = path;
        group.len += 1;
        true
    }

    /// Which of its numbers lane `k`'s vertex draws: the light sample's, roulette's and the
    /// next direction's, as the scalar vertex decides.
    #[inline]
    fn lane_flags(&self, scene: &Scene, x: &mut LaneInputs, k: usize, path: &PathState) {
        x.nee.0[k] = path.vertex <= self.max_bounces
            && self.nee != NextEventEstimation::Off
            && !scene.emitters.is_empty();
        x.spawn.0[k] = path.vertex <= self.spawn_limit(false);
        x.roulette.0[k] =
            x.spawn.0[k] && self.roulette_from.is_some_and(|from| path.vertex >= from);
    }

    /// Draws the numbers of the group's lanes from their samplers, all lanes at once in
    /// the scalar vertex's order: light choice and point, roulette, direction (and the BRDF
    /// sampling's lobe choice).
    #[inline(always)]
    fn draw_lanes_in(&self, group: &mut LaneGroup, samplers: &mut [Sampler]) {
        let len = group.len;
        let s = &mut *group.samplers;
        for (k, &i) in group.paths[..len].iter().enumerate() {
            s.load(k, &samplers[i]);
        }
        let live = Mask::from_fn(|k| k < len);
        let x = &mut *group.inputs;
        let nee = x.nee & live;
        x.u_pick = s.next_f32(nee);
        x.u_light = s.next_2d(nee);
        let spawn = x.spawn & live;
        x.u_roulette = s.next_f32(spawn & x.roulette);
        x.u_direction = s.next_2d(spawn);
        if self.sampling == ImportanceSampling::Brdf {
            // The lobe choice of `Material::sample`: always the diffuse lobe here.
            s.next_f32(spawn);
        }
        for (k, &i) in group.paths[..len].iter().enumerate() {
            s.store(k, &mut samplers[i]);
        }
    }

    /// Runs the vertices of the group's paths and empties the group: each path's
    /// [`VertexStep`] goes to `done` with its index, as the scalar vertex's would.
    pub(super) fn run_lanes(
        &self,
        scene: &Scene,
        group: &mut LaneGroup,
        (paths, samplers): (&mut [PathState], &mut [Sampler]),
        done: &mut impl FnMut(usize, VertexStep),
    ) {
        if group.len == 0 {
            return;
        }
        if scene.emitters_planar() {
            self.draw_lanes(group, samplers);
        }
        pick_lights(scene, &mut group.inputs, group.len);
        self.lane_vertex_dispatch(&group.inputs, &mut group.outputs);
        let out = &*group.outputs;
        for (k, &i) in group.paths[..group.len].iter().enumerate() {
            let path = &mut paths[i];
            let time = path.ray.time;
            path.l = out.l.lane(k);
            let light = out.light.0[k].then(|| PendingLight {
                shadow: Ray::segment(
                    out.shadow_origin.lane(k),
                    out.shadow_dir.lane(k),
                    1.0 - 1e-4,
                )
                .at_time(time),
                radiance: out.light_radiance.lane(k),
            });
            let continues = out.continues.0[k];
            if continues {
                path.beta = out.beta.lane(k);
                path.prev_pdf = out.pdf.0[k];
                path.prev_delta = false;
                path.ray = Ray::new(out.origin.lane(k), out.dir.lane(k)).at_time(time);
                path.vertex += 1;
            }
            done(i, VertexStep { light, continues });
        }
        group.len = 0;
    }

    /// [`PathIntegrator::draw_lanes_in`] compiled for the widest instruction set present.
    fn draw_lanes(&self, group: &mut LaneGroup, samplers: &mut [Sampler]) {
        #[cfg(target_arch = "x86_64")]
        {
            if lanes_avx512() {
                // SAFETY: the CPU has these AVX-512 subsets (checked at run time).
                return unsafe { self.draw_lanes_avx512(group, samplers) };
            }
            if crate::accel::wide::avx2_enabled() {
                // SAFETY: the CPU has AVX2 (checked at run time).
                return unsafe { self.draw_lanes_avx2(group, samplers) };
            }
        }
        self.draw_lanes_in(group, samplers);
    }

    /// # Safety
    /// The CPU must support AVX-512F, BW, DQ and VL.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl")]
    unsafe fn draw_lanes_avx512(&self, group: &mut LaneGroup, samplers: &mut [Sampler]) {
        self.draw_lanes_in(group, samplers);
    }

    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn draw_lanes_avx2(&self, group: &mut LaneGroup, samplers: &mut [Sampler]) {
        self.draw_lanes_in(group, samplers);
    }

    /// [`PathIntegrator::lane_vertex`] compiled for the widest instruction set present.
    fn lane_vertex_dispatch(&self, x: &LaneInputs, out: &mut LaneOutputs) {
        #[cfg(target_arch = "x86_64")]
        {
            if lanes_avx512() {
                // SAFETY: the CPU has these AVX-512 subsets (checked at run time).
                return unsafe { self.lane_vertex_avx512(x, out) };
            }
            if crate::accel::wide::avx2_enabled() {
                // SAFETY: the CPU has AVX2 (checked at run time).
                return unsafe { self.lane_vertex_avx2(x, out) };
            }
        }
        *out = self.lane_vertex(x);
    }

    /// # Safety
    /// The CPU must support AVX-512F, BW, DQ and VL.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl")]
    unsafe fn lane_vertex_avx512(&self, x: &LaneInputs, out: &mut LaneOutputs) {
        *out = self.lane_vertex(x);
    }

    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn lane_vertex_avx2(&self, x: &LaneInputs, out: &mut LaneOutputs) {
        *out = self.lane_vertex(x);
    }

    /// The vertex on every lane: [`PathIntegrator::vertex`] for a flat triangle of a
    /// Lambertian material, step by step (see there), its early returns turned into masks.
    #[inline(always)]
    fn lane_vertex(&self, x: &LaneInputs) -> LaneOutputs {
        let zero = F32s::splat(0.0);
        let one = F32s::splat(1.0);
        let vzero = Vec3s::splat(Vec3::ZERO);
        // The surface (`Scene::surface`): the shading normal is the geometric one.
        let w0 = one - x.u - x.v;
        let p = x.p0 * w0 + x.p1 * x.u + x.p2 * x.v;
        let ng = (x.p1 - x.p0).cross(x.p2 - x.p0).normalize();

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

        // The shading point, turned toward the viewer.
        let wo = -x.dir.normalize();
        let front = !ng.dot(wo).lt(zero);
        let n = front.select3(ng, -ng);
        let brdf = x.diffuse * FRAC_1_PI;
        let cos_o = n.dot(wo);

        // Next event estimation: a point on the chosen emitter (`light_candidate`).
        let [ux, uy] = x.u_light;
        let s = ux.sqrt();
        let w0 = x.light_triangle.select(one - s, one);
        let w1 = x.light_triangle.select(s * (one - uy), ux);
        let w2 = x.light_triangle.select(s * uy, uy);
        let q = x.light_a * w0 + x.light_b * w1 + x.light_c * w2;
        let light_pdf = area_pdf(p, q, x.light_normal, x.light_area);
        let to = q - p;
        let d2 = to.dot(to);
        let wi = to * (one / d2.sqrt());
        let valid = light_pdf.gt(zero) & !d2.le(zero) & !wi.dot(n).le(zero);
        let shadow_origin = offset_ray_origin(p, n, wi);
        let light_pdf = light_pdf * x.light_choice;
        let w = match self.nee {
            NextEventEstimation::Mis => power_heuristic(light_pdf, self.lane_pdf(n, wi)),
            _ => one,
        };
        let cos_i = n.dot(wi);
        let f = lambert(brdf, cos_i, cos_o);
        let shaded = f * x.light_radiance * (cos_i.max(zero) / light_pdf);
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
        let scattered = pdf.gt(zero) & !cos.le(zero) & !dir.dot(n).le(zero);
        let beta = beta * (lambert(brdf, cos, cos_o) * (cos / pdf));
        let continues = reflects & goes_on & scattered & !beta.is_zero() & beta.is_finite();
        LaneOutputs {
            l,
            light: reflects & x.nee & valid,
            light_radiance,
            shadow_origin,
            shadow_dir: q - shadow_origin,
            continues,
            beta,
            origin: offset_ray_origin(p, n, dir),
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

/// `warp::circle` of each lane (the scalar function, which is branch-free, on each lane).
#[inline(always)]
fn circle_lanes(u: F32s) -> (F32s, F32s) {
    let mut c = F32s::splat(0.0);
    let mut s = F32s::splat(0.0);
    for k in 0..LANES {
        let v = circle(u.0[k]);
        c.0[k] = v.x;
        s.0[k] = v.y;
    }
    (c, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    /// Lanes of made-up inputs covering every case of the vertex (light or not, roulette or
    /// not, black or not, emitters hit from either side).
    fn inputs(seed: u64) -> LaneInputs {
        let mut rng = Pcg32::new(seed, 3);
        let mut f = move || rng.next_f32();
        let mut x = LaneInputs::default();
        for k in 0..LANES {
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
    fn assert_same(a: &LaneOutputs, b: &LaneOutputs) {
        let same = |x: f32, y: f32| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
        let f = |name, x: &F32s, y: &F32s| {
            for k in 0..LANES {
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
        let mut checked = 0;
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
                        let mut out = LaneOutputs::default();
                        if std::is_x86_feature_detected!("avx2") {
                            // SAFETY: checked just above.
                            unsafe { integrator.lane_vertex_avx2(&x, &mut out) };
                            assert_same(&baseline, &out);
                            checked += 1;
                        }
                        if lanes_avx512() {
                            // SAFETY: checked just above.
                            unsafe { integrator.lane_vertex_avx512(&x, &mut out) };
                            assert_same(&baseline, &out);
                            checked += 1;
                        }
                    }
                }
            }
        }
        if checked == 0 {
            eprintln!("no AVX2 or AVX-512 here: only the baseline lanes ran");
        }
    }
}
