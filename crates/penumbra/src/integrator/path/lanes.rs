//! The path vertex of sixteen paths at once, for the common case of the wavefront: a hit on a
//! triangle of the scene's batch mesh whose material is diffuse only (Lambertian), lit by
//! planar emitters (quad lights, emissive triangles) and the environment.
//!
//! The scalar vertex ([`PathIntegrator::vertex`]) spends most of its time in arithmetic on
//! one path; here that arithmetic runs over sixteen lanes ([`crate::math::lanes`], the
//! `vertex` submodule), in one 16-wide instruction each under AVX-512 (two under AVX2), and
//! so do the sampler draws ([`SamplerLanes`], in the order the scalar vertex draws). What
//! cannot be vectorised stays per path: reading its triangle, material, state and chosen
//! emitter into the lanes, the shading normal of a triangle with vertex normals or a normal
//! or bump map, a direction drawn from the environment's distribution, and writing the
//! answers back. Every lane does
//! the scalar vertex's IEEE operations in the same order, so the results are bit for bit
//! those of the scalar vertex (the wavefront-against-one-path tests hold them to it). Paths
//! outside the case (other objects, glossy or glass materials, a light sample that picks a
//! sphere or a two-sided emitter, a hit on a two-sided emitter, a light selection other than
//! by power, or point, spot and directional lights in the scene, with next event
//! estimation: `fast_paths::lane_vertices`) take the scalar vertex.

mod vertex;

use super::{Bounce, PathIntegrator, PathState};
use crate::fast_paths::{lane_vertices, light_read, LightRead};
use crate::integrator::lighting::SHADOW_T_MAX;
use crate::light::planar::PlanarEmitters;
use crate::light::EnvironmentLight;
use crate::math::lanes::{F32s, Mask, Vec3s, F32S_LANES};
use crate::math::{Ray, Vec2, Vec3};
use crate::sampling::{Sampler, SamplerLanes};
use crate::scene::{
    ImportanceSampling, LightChoice, LightSplit, NextEventEstimation, Scene, SceneHit,
};

/// Up to [`F32S_LANES`] paths whose vertices wait for the lanes, their inputs gathered.
#[derive(Default)]
pub(super) struct LaneGroup {
    /// The paths, in lane order, and their rays' times.
    paths: [usize; F32S_LANES],
    times: [f32; F32S_LANES],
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
        self.len == F32S_LANES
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
    /// Where `smooth`, the shading normal ([`Scene::surface`] and [`Scene::shade`], not yet
    /// turned toward the viewer); elsewhere the geometric normal is.
    smooth: Mask,
    ns: Vec3s,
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
    /// The lanes whose `u_pick` chose the environment: the direction drawn from it, the
    /// radiance from there and the density (solid angle, times the choice's probability;
    /// 0 where the draw fell on a pole).
    light_env: Mask,
    env_wi: Vec3s,
    env_radiance: Vec3s,
    env_pdf: F32s,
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
    /// The shadow ray goes to infinity (toward the environment), not to a point.
    shadow_far: Mask,
    /// The path goes on with this throughput along this ray, of this density.
    continues: Mask,
    beta: Vec3s,
    origin: Vec3s,
    dir: Vec3s,
    pdf: F32s,
}

/// The lanes of `nee` whose `u_pick` chooses the environment (as `split` says) draw a
/// direction from it with `u_light` ([`EnvironmentLight::sample_each`]: the draws walk the
/// distribution's tables together); the others' `u_pick` is stretched over the emitters'
/// share, as [`LightSplit::choose`] does.
#[inline(always)]
fn choose_environment(env: &EnvironmentLight, split: LightSplit, nee: Mask, x: &mut LaneInputs) {
    let p_env = split.environment();
    let mut lanes = [0usize; F32S_LANES];
    let mut u = [Vec2::ZERO; F32S_LANES];
    let mut n = 0;
    for k in (0..F32S_LANES).filter(|&k| nee.0[k]) {
        match split.choose(x.u_pick.0[k]) {
            LightChoice::Environment => {
                x.light_env.0[k] = true;
                (lanes[n], u[n]) = (k, Vec2::new(x.u_light[0].0[k], x.u_light[1].0[k]));
                n += 1;
            }
            LightChoice::Emitter(u) => x.u_pick.0[k] = u,
            LightChoice::Punctual(_) => {
                unreachable!("no lane samples a scene with punctual lights (lane_vertices)")
            }
        }
    }
    let mut samples = [None; F32S_LANES];
    env.sample_each(&u[..n], &mut samples[..n]);
    for (&k, s) in lanes[..n].iter().zip(&samples[..n]) {
        let (wi, radiance, pdf) = match s {
            Some(s) => (s.wi, s.radiance, s.pdf * p_env),
            None => (Vec3::Z, Vec3::ZERO, 0.0),
        };
        x.env_wi.set(k, wi);
        x.env_radiance.set(k, radiance);
        x.env_pdf.0[k] = pdf;
    }
}

/// Whether the light that `u` picks is planar or the environment.
#[inline]
fn picks_planar(scene: &Scene, u: f32) -> bool {
    match scene.light_split().choose(u) {
        LightChoice::Environment => true,
        LightChoice::Emitter(u) => scene
            .pick_emitter_by_power(u)
            .is_some_and(|(i, _)| scene.planar_emitters().planar[i]),
        LightChoice::Punctual(_) => false,
    }
}

/// The emitters that the lanes' `u_pick` choose: their corners, normal, area, radiance and
/// the probability of the choice, gathered for all lanes at once (lanes that sample none, or
/// are not filled, gather some emitter's, never read), read as [`light_read`] says. Lanes that sample one chose a planar
/// emitter (checked when they were queued, or all emitters are).
#[inline(always)]
fn pick_lights(scene: &Scene, x: &mut LaneInputs) {
    let table = scene.planar_emitters();
    if table.is_empty() {
        return;
    }
    let index = table.pick(x.u_pick);
    let emitter_share = scene.light_split().emitters();
    x.light_triangle = Mask::from_fn(|k| table.triangle[index[k] as usize]);
    match light_read(crate::simd::level(), table.len()) {
        #[cfg(target_arch = "x86_64")]
        LightRead::Permute => {
            // SAFETY: `light_read` permutes only at the AVX-512 level, and every index is
            // below the table's length (`pick`), which is at most sixteen there.
            let at = unsafe {
                std::mem::transmute::<[u32; F32S_LANES], std::arch::x86_64::__m512i>(index)
            };
            read_lights(x, table, emitter_share, |values| unsafe {
                permuted(values, at)
            })
        }
        #[cfg(target_arch = "x86_64")]
        LightRead::PermuteHalves => {
            // SAFETY: `light_read` permutes halves only at the AVX2 level or above, and every
            // index is below the table's length (`pick`), which is at most eight there.
            let at = unsafe {
                std::mem::transmute::<[u32; F32S_LANES], [std::arch::x86_64::__m256i; 2]>(index)
            };
            read_lights(x, table, emitter_share, |values| unsafe {
                permuted_halves(values, at)
            })
        }
        _ => read_lights(x, table, emitter_share, |values| {
            F32s::gather(values, &index)
        }),
    }
}

/// The chosen lights' data into `x`, each array of `table` read by `read`; the emitters are
/// chosen with probability `emitter_share` (the rest goes to the environment).
#[inline(always)]
fn read_lights(
    x: &mut LaneInputs,
    table: &PlanarEmitters,
    emitter_share: f32,
    read: impl Fn(&[f32]) -> F32s,
) {
    let read3 = |v: &[Vec<f32>; 3]| Vec3s {
        x: read(&v[0]),
        y: read(&v[1]),
        z: read(&v[2]),
    };
    x.light_a = read3(&table.a);
    x.light_b = read3(&table.b);
    x.light_c = read3(&table.c);
    x.light_normal = read3(&table.normal);
    x.light_area = read(&table.area);
    x.light_radiance = read3(&table.radiance);
    // `one_light_candidate`'s `p * (1 - p_env)`.
    x.light_choice = read(&table.choice) * F32s::splat(emitter_share);
}

crate::simd::avx512_fn! {
    /// Lane `k` is `values[at[k]]` for a table of at most sixteen values: one permute of the
    /// table in a register, where a gather of sixteen lanes is two of eight (LLVM widens the
    /// indices to 64 bits) at about ten cycles each on Zen 4.
    ///
    /// # Safety
    /// The CPU must support AVX-512F; `values` has at most sixteen entries, and every index
    /// is below its length.
    #[inline]
    unsafe fn permuted(values: &[f32], at: std::arch::x86_64::__m512i) -> F32s {
        use std::arch::x86_64::*;
        debug_assert!(values.len() <= F32S_LANES);
        let present = ((1u32 << values.len()) - 1) as u16;
        let table = _mm512_maskz_loadu_ps(present, values.as_ptr());
        std::mem::transmute::<__m512, F32s>(_mm512_permutexvar_ps(at, table))
    }
}

crate::simd::avx2_fn! {
    /// [`permuted`] for AVX2: lane `k` is `values[at[k]]` for a table of at most eight values,
    /// one permute of eight lanes for each half of the lanes (AVX2's gathers are slower still
    /// than AVX-512's, and a gather one lane at a time is sixteen loads and stores).
    ///
    /// # Safety
    /// The CPU must support AVX2; `values` has at most eight entries, and every index is below
    /// its length.
    #[inline]
    unsafe fn permuted_halves(values: &[f32], at: [std::arch::x86_64::__m256i; 2]) -> F32s {
        use std::arch::x86_64::*;
        debug_assert!(values.len() <= F32S_LANES / 2);
        // Entry `i` of the load mask has its sign bit set where `i < values.len()`.
        let present = _mm256_cmpgt_epi32(
            _mm256_set1_epi32(values.len() as i32),
            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        );
        let table = _mm256_maskload_ps(values.as_ptr(), present);
        let halves = [
            _mm256_permutevar8x32_ps(table, at[0]),
            _mm256_permutevar8x32_ps(table, at[1]),
        ];
        std::mem::transmute::<[__m256; 2], F32s>(halves)
    }
}

impl PathIntegrator {
    /// Queues the vertex of path `path`, whose ray `ray` found `hit`, for the lanes if the
    /// hit is of their case; returns false (touching nothing but the lane's scratch) if the
    /// scalar vertex must take it.
    #[inline]
    pub(super) fn queue_lane(
        &self,
        scene: &Scene,
        group: &mut LaneGroup,
        (path, ray): (usize, &Ray),
        hit: Option<&SceneHit>,
        (state, sampler): (&mut PathState, &mut Sampler),
    ) -> bool {
        let Some(hit) = hit else {
            return false;
        };
        if !lane_vertices(
            scene.light_selection(),
            self.nee,
            scene.has_punctual_lights(),
        ) {
            return false;
        }
        let Some(t) = scene.batch_triangle(hit) else {
            return false;
        };
        if !scene.is_lambertian(t.material) {
            return false;
        }
        // The lanes see emission from a triangle's front only.
        if t.emitter
            .is_some_and(|e| scene.emitters[e as usize].two_sided)
        {
            return false;
        }
        let k = group.len;
        let x = &mut *group.inputs;
        self.lane_flags(scene, x, k, state);
        // The numbers are drawn when the lanes run (`draw_lanes`). Where light sampling may
        // pick a sphere, which the lanes leave to the scalar vertex, the choice's number is
        // looked at here already, on a copy of the sampler.
        if !scene.emitters_planar()
            && x.nee.0[k]
            && !picks_planar(scene, sampler.clone().next_f32())
        {
            return false;
        }
        x.origin.set(k, ray.origin);
        x.dir.set(k, ray.dir);
        x.u.0[k] = hit.u;
        x.v.0[k] = hit.v;
        x.p0.set(k, t.p[0]);
        x.p1.set(k, t.p[1]);
        x.p2.set(k, t.p[2]);
        if scene.has_textures() {
            state.cone = state.cone.advance(hit.t * ray.dir.length());
        }
        let cone_width = state.cone.width;
        let m = scene.material_at(t.material);
        x.smooth.0[k] = t.smooth || m.maps.bends_normal();
        if x.smooth.0[k] {
            // The scalar vertex's surface and material, for the shading normal.
            let mut si = scene.surface(ray, hit);
            x.diffuse
                .set(k, scene.shade(ray, hit, &mut si, cone_width).diffuse);
            x.ns.set(k, si.ns);
        } else if scene.has_textures() {
            x.diffuse
                .set(k, scene.diffuse_at(ray, hit, t.material, cone_width));
        } else {
            x.diffuse.set(k, m.diffuse);
        }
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
            // `emitter_choice_probability`.
            x.le_choice.0[k] =
                scene.emitter_probability_by_power(ei as usize) * scene.light_split().emitters();
        }
        group.samplers.load_lane(k, sampler);
        group.paths[k] = path;
        group.times[k] = ray.time;
        group.len += 1;
        true
    }

    /// Which of its numbers lane `k`'s vertex draws: the light sample's, roulette's and the
    /// next direction's, as the scalar vertex decides.
    #[inline]
    fn lane_flags(&self, scene: &Scene, x: &mut LaneInputs, k: usize, path: &PathState) {
        x.nee.0[k] = path.vertex <= self.max_bounces
            && self.nee != NextEventEstimation::Off
            && (!scene.emitters.is_empty() || scene.environment.is_some());
        x.spawn.0[k] = path.vertex <= self.spawn_limit(false);
        x.roulette.0[k] =
            x.spawn.0[k] && self.roulette_from.is_some_and(|from| path.vertex >= from);
    }

    /// Draws the numbers of the group's lanes from their samplers, all lanes at once in
    /// the scalar vertex's order: light choice and point, roulette, direction (and the BRDF
    /// sampling's lobe choice); then gathers the chosen lights ([`pick_lights`]).
    #[inline(always)]
    fn draw_lanes_in(&self, group: &mut LaneGroup, samplers: &mut [Sampler], scene: &Scene) {
        let len = group.len;
        // The lanes' samplers were loaded when their paths were queued (`queue_lane`).
        let s = &mut *group.samplers;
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
        s.store(samplers, &group.paths[..len]);
        x.light_env = Mask::from_fn(|_| false);
        if let Some(env) = &scene.environment {
            choose_environment(env, scene.light_split(), nee, x);
        }
        pick_lights(scene, x);
    }

    /// Runs the vertices of the group's paths and empties the group: each path's state is
    /// updated and its step appended to `bounce`, as the scalar vertex's would be, but for
    /// the path's next ray, which goes to `bounce` alone (see `radiance_batch`). The
    /// answers are written without branches (see [`Bounce`]): the state of a path that
    /// ends is written too, as nothing reads it but its radiance.
    pub(super) fn run_lanes(
        &self,
        scene: &Scene,
        group: &mut LaneGroup,
        (paths, samplers): (&mut [PathState], &mut [Sampler]),
        bounce: &mut Bounce,
    ) {
        if group.len == 0 {
            return;
        }
        self.draw_lanes(group, samplers, scene);
        self.lane_vertex_dispatch(&group.inputs, &mut group.outputs);
        let out = &*group.outputs;
        for (k, &i) in group.paths[..group.len].iter().enumerate() {
            let path = &mut paths[i];
            let time = group.times[k];
            path.l = out.l.lane(k);
            let t_max = if out.shadow_far.0[k] {
                f32::INFINITY
            } else {
                SHADOW_T_MAX
            };
            let shadow = Ray::segment(out.shadow_origin.lane(k), out.shadow_dir.lane(k), t_max);
            bounce.push_light(
                i,
                out.light.0[k],
                shadow.at_time(time),
                out.light_radiance.lane(k),
            );
            path.beta = out.beta.lane(k);
            path.prev_pdf = out.pdf.0[k];
            path.prev_delta = false;
            path.vertex += 1;
            if scene.has_textures() {
                path.cone = scene.cone_after_bounce(path.cone);
            }
            let ray = Ray::new(out.origin.lane(k), out.dir.lane(k)).at_time(time);
            bounce.push_path(i, out.continues.0[k], ray);
        }
        group.len = 0;
    }

    /// [`PathIntegrator::draw_lanes_in`] compiled for the widest instruction set present.
    fn draw_lanes(&self, group: &mut LaneGroup, samplers: &mut [Sampler], scene: &Scene) {
        crate::simd::dispatch!(self.draw_lanes_in(group, samplers, scene))
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::simd::Level;
    use crate::test_support::simd_level_runs;

    /// A table of `n` values and sixteen indices below `n` that reach every entry.
    fn table(n: usize) -> (Vec<f32>, [u32; F32S_LANES]) {
        let values = (0..n).map(|i| i as f32 * 1.25 - 7.0).collect();
        (values, std::array::from_fn(|k| ((k * 5 + 3) % n) as u32))
    }

    #[test]
    fn permuted_tables_read_what_gathers_read() {
        if !simd_level_runs(Level::Avx512) {
            return;
        }
        for n in 1..=F32S_LANES {
            let (values, index) = table(n);
            // SAFETY: AVX-512 checked above; every index is below `n`, at most sixteen.
            let at = unsafe {
                std::mem::transmute::<[u32; F32S_LANES], std::arch::x86_64::__m512i>(index)
            };
            let got = unsafe { permuted(&values, at) };
            assert_eq!(got, F32s::gather(&values, &index), "{n} entries");
        }
    }

    #[test]
    fn half_permuted_tables_read_what_gathers_read() {
        if !simd_level_runs(Level::Avx2) {
            return;
        }
        for n in 1..=F32S_LANES / 2 {
            let (values, index) = table(n);
            // SAFETY: AVX2 checked above; every index is below `n`, at most eight.
            let at = unsafe {
                std::mem::transmute::<[u32; F32S_LANES], [std::arch::x86_64::__m256i; 2]>(index)
            };
            let got = unsafe { permuted_halves(&values, at) };
            assert_eq!(got, F32s::gather(&values, &index), "{n} entries");
        }
    }
}
