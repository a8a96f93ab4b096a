//! Rays through cut-outs, partly opaque surfaces and the backs of one-sided surfaces.
//!
//! Every traversal kind (one ray, batches, streams, packets, the lanes) answers as for an
//! opaque world; where the scene has materials that may let rays through, the answer is then
//! checked here: a hit that the material's opacity lets through is skipped by tracing on from
//! it (`t_min` set to its t, so the same primitive is not found again), until an opaque hit
//! or none. Shadow rays ask the any-hit query first and fall back to this nearest-hit walk
//! only when the blocker found may be see-through. Stochastic opacity draws its number from a
//! hash of the ray (origin, direction, time) and the primitive: a ray is made from its pixel,
//! sample and bounce, so images stay the same for any thread count or tiling.
//!
//! Thin panes (dielectrics of index 1, which bend nothing: a window) block shadow rays for
//! [`Scene::occluded`], while [`Scene::shadow_transmittance`] lets light through them tinted;
//! the integrators that light through panes ask it for the shadow rays that the opaque query
//! found blocked.

use super::{Scene, SceneHit, Shape};
use crate::material::AlphaMode;
use crate::math::{Ray, Vec3};

/// The most surfaces a ray passes through before the next one counts as opaque: a bound on
/// the work of one query in a scene of stacked cut-outs.
pub const MAX_SEE_THROUGH: u32 = 256;

impl Scene {
    /// Whether the scene has any material that may let rays through.
    #[inline]
    pub fn has_see_through(&self) -> bool {
        self.see_through_any
    }

    /// Whether some material is a thin pane (`shadow_transmittance` differs from
    /// `occluded`).
    #[inline]
    pub fn has_tinted_shadows(&self) -> bool {
        self.panes_any
    }

    /// The fraction of light that passes along the shadow ray `ray`, per colour channel:
    /// zero at an opaque surface, the product of the tints of the thin panes crossed, past
    /// cut-outs.
    pub fn shadow_transmittance(&self, ray: &Ray) -> Vec3 {
        let mut r = *ray;
        let mut tint = Vec3::ONE;
        for _ in 0..MAX_SEE_THROUGH {
            let Some(hit) = self.intersect_opaque(&r) else {
                return tint;
            };
            if !self.lets_through(&r, &hit) {
                let m = self.material_at(self.hit_material(&hit));
                if !m.is_thin_pane() {
                    return Vec3::ZERO;
                }
                tint *= m.transmission;
                if tint == Vec3::ZERO {
                    return tint;
                }
            }
            r.t_min = hit.t;
        }
        Vec3::ZERO
    }

    /// Adds to `sum`, in order, the light `values[i]` that each shadow ray `shadows[i]`
    /// carries to a point: all of it where `blocked[i]` (the opaque query's answer) is
    /// false, what thin panes let through where it is true.
    #[inline]
    pub fn add_unblocked(
        &self,
        sum: &mut Vec3,
        values: &[Vec3],
        shadows: &[Ray],
        blocked: &[bool],
    ) {
        for ((v, &b), shadow) in values.iter().zip(blocked).zip(shadows) {
            if !b {
                *sum += *v;
            } else if self.has_tinted_shadows() {
                *sum += *v * self.shadow_transmittance(shadow);
            }
        }
    }

    /// `first`, the nearest opaque-world hit of `ray`, or the nearest hit beyond the
    /// surfaces that let `ray` through, found by `trace` from each.
    #[inline(never)]
    pub(super) fn through_see_through(
        &self,
        ray: &Ray,
        first: Option<SceneHit>,
        trace: impl Fn(&Ray) -> Option<SceneHit>,
    ) -> Option<SceneHit> {
        let mut hit = first?;
        let mut r = *ray;
        for _ in 0..MAX_SEE_THROUGH {
            if !self.lets_through(&r, &hit) {
                return Some(hit);
            }
            r.t_min = hit.t;
            hit = trace(&r)?;
        }
        Some(hit)
    }

    /// Whether the surface at `hit` lets `ray` pass (a hole of a cut-out, the chance of a
    /// partly opaque surface, or the back of a one-sided one).
    #[inline]
    pub(crate) fn lets_through(&self, ray: &Ray, hit: &SceneHit) -> bool {
        let material = self.hit_material(hit);
        if !self
            .see_through
            .get(material as usize)
            .copied()
            .unwrap_or(false)
        {
            return false;
        }
        let m = &self.materials[material as usize];
        if !m.double_sided && ray.dir.dot(self.surface(ray, hit).ng) > 0.0 {
            return true;
        }
        let mut alpha = m.opacity;
        if let Some(slot) = m.maps.alpha {
            if let Some(uv) = self.hit_uv(ray, hit, slot.uv_set) {
                alpha *= self.texture_channel(slot, uv);
            }
        }
        if m.maps.vertex_alpha {
            alpha *= self.vertex_color(hit).w;
        }
        if alpha >= 1.0 {
            return false;
        }
        let u = match m.alpha_mode {
            AlphaMode::Mask(_) => 0.0,
            AlphaMode::Blend => ray_hash_unit(ray, hit),
        };
        m.alpha_mode.passes(alpha, u)
    }

    /// The material index at `hit` (out of range for quad lights: black and opaque).
    #[inline]
    pub(crate) fn hit_material(&self, hit: &SceneHit) -> u32 {
        let obj = &self.objects[hit.object as usize];
        match &obj.shape {
            Shape::Mesh { mesh, .. } => {
                self.meshes[*mesh as usize].material_of(hit.prim, obj.material)
            }
            Shape::Emitter(_) => u32::MAX,
            _ => obj.material,
        }
    }
}

/// A number in [0, 1) from the bits of `ray` and the primitive `hit` is on.
#[inline]
fn ray_hash_unit(ray: &Ray, hit: &SceneHit) -> f32 {
    let words = [
        ray.origin.x.to_bits(),
        ray.origin.y.to_bits(),
        ray.origin.z.to_bits(),
        ray.dir.x.to_bits(),
        ray.dir.y.to_bits(),
        ray.dir.z.to_bits(),
        ray.time.to_bits(),
        hit.object,
        hit.prim,
    ];
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    for w in words {
        h = (h ^ w as u64).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^= h >> 31;
    }
    h = h.wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^= h >> 29;
    (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

#[cfg(test)]
mod tests {
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::math::{Ray, Vec3};
    use crate::scene::Scene;
    use std::path::PathBuf;

    /// A 2 x 2 RGBA PNG in a fresh directory: opaque top-left and bottom-right texels,
    /// transparent (alpha 0) others, or alpha `a` everywhere with `uniform`.
    fn alpha_png(name: &str, uniform: Option<u8>) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("penumbra-alpha-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("alpha.png");
        let a = |opaque: bool| uniform.unwrap_or(if opaque { 255 } else { 0 });
        let texels = [
            [200, 10, 10, a(true)],
            [10, 200, 10, a(false)],
            [10, 10, 200, a(false)],
            [200, 200, 10, a(true)],
        ];
        let img = image::RgbaImage::from_fn(2, 2, |x, y| image::Rgba(texels[(y * 2 + x) as usize]));
        img.save(&path).unwrap();
        path
    }

    /// A unit square in the plane z = 0 over [0, 1]^2 with uv = (x, y), cut by `alphamap`
    /// `mode`, behind it an opaque wall at z = -1; one more object (a far sphere) so the
    /// top level is used.
    fn cut_scene(png: &std::path::Path, mode: &str) -> Scene {
        let text = format!(
            "size 8 8\ncamera 0.5 0.5 3 0.5 0.5 0 0 1 0 40\n\
             texture leaf {} linear\ndiffuse 1 1 1\nalphamap leaf {mode}\n\
             vertextex 0 0 0 0 0\nvertextex 1 0 0 1 0\nvertextex 1 1 0 1 1\nvertextex 0 1 0 0 1\n\
             tritex 0 1 2\ntritex 0 2 3\nalphamap none\n\
             vertex -5 -5 -1\nvertex 5 -5 -1\nvertex 5 5 -1\nvertex -5 5 -1\n\
             tri 0 1 2\ntri 0 2 3\nsphere 100 100 100 1\n",
            png.display()
        );
        load_str("cut.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene
    }

    fn down_at(x: f32, y: f32) -> Ray {
        Ray::new(Vec3::new(x, y, 2.0), -Vec3::Z)
    }

    #[test]
    fn cut_out_holes_pass_every_ray_kind() {
        let scene = cut_scene(&alpha_png("mask", None), "");
        assert!(scene.has_see_through());
        // Texel rows from the top of the image: v = 1 - row; opaque top-left (u < .5, v > .5)
        // and bottom-right.
        let cases = [
            (0.25, 0.75, true),
            (0.75, 0.75, false),
            (0.25, 0.25, false),
            (0.75, 0.25, true),
        ];
        let rays: Vec<Ray> = cases.iter().map(|&(x, y, _)| down_at(x, y)).collect();
        let mut hits = vec![None; rays.len()];
        scene.intersect_batch(&rays, &mut hits);
        for (((x, y, opaque), ray), batch) in cases.iter().zip(&rays).zip(&hits) {
            let hit = scene.intersect(ray).expect("the wall is behind");
            let want_t = if *opaque { 2.0 } else { 3.0 };
            assert!((hit.t - want_t).abs() < 1e-4, "({x}, {y}): t {}", hit.t);
            assert_eq!(batch.map(|h| h.t), Some(hit.t), "batch at ({x}, {y})");
            // A shadow ray from the wall toward the camera side is blocked exactly by the
            // opaque texels.
            let up = Ray::segment(Vec3::new(*x, *y, -0.999), Vec3::Z, 2.0);
            assert_eq!(scene.occluded(&up), *opaque, "shadow at ({x}, {y})");
            let mut blocked = [false];
            scene.occluded_batch(&[up], &mut blocked);
            assert_eq!(blocked[0], *opaque, "shadow batch at ({x}, {y})");
        }
    }

    #[test]
    fn a_cut_outs_shadow_has_its_shape() {
        // Shadow rays from a grid of wall points straight up: blocked where the texel above is
        // opaque, so the shadow is the checker of the alpha map.
        let scene = cut_scene(&alpha_png("shape", None), "0.5");
        for i in 0..16 {
            for j in 0..16 {
                let (x, y) = ((i as f32 + 0.5) / 16.0, (j as f32 + 0.5) / 16.0);
                let opaque = (x < 0.5) == (y > 0.5);
                let up = Ray::segment(Vec3::new(x, y, -0.999), Vec3::Z, 2.0);
                assert_eq!(scene.occluded(&up), opaque, "({x}, {y})");
            }
        }
    }

    #[test]
    fn stochastic_opacity_passes_its_share_deterministically() {
        // Alpha 64/255 everywhere, blended: about three rays in four pass.
        let scene = cut_scene(&alpha_png("blend", Some(64)), "blend");
        let alpha = 64.0 / 255.0;
        let n = 4000;
        let mut passed = 0;
        for k in 0..n {
            let x = 0.05 + 0.9 * ((k as f32 * 0.618_034) % 1.0);
            let y = 0.05 + 0.9 * ((k as f32 * 0.414_214) % 1.0);
            let ray = down_at(x, y);
            let hit = scene.intersect(&ray).unwrap();
            assert_eq!(scene.intersect(&ray).unwrap().t, hit.t, "deterministic");
            passed += (hit.t > 2.5) as u32;
        }
        let share = passed as f64 / n as f64;
        let sd = ((1.0 - alpha) * alpha / n as f64).sqrt();
        assert!(
            (share - (1.0 - alpha)).abs() < 5.0 * sd,
            "{share} vs {}",
            1.0 - alpha
        );
    }

    #[test]
    fn thin_panes_tint_shadow_rays_and_block_opaque_queries() {
        let text = "size 4 4\ncamera 0 0 3 0 0 0 0 1 0 40\n\
                    ior 1\ntransmission 0.5 0.25 1\n\
                    vertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 0\nvertex -1 1 0\n\
                    tri 0 1 2\ntri 0 2 3\ntransmission 0 0 0\nior 1.5\ndiffuse 1 1 1\n\
                    vertex -1 -1 0.5\nvertex 1 -1 0.5\nvertex 1 1 0.5\nvertex -1 1 0.5\n\
                    tri 4 5 6\ntri 4 6 7\n";
        let scene = load_str("pane.test", text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        assert!(scene.has_tinted_shadows());
        let through_pane = Ray::segment(Vec3::new(0.2, 0.1, -1.0), Vec3::Z, 1.2);
        assert!(scene.occluded(&through_pane));
        assert_eq!(
            scene.shadow_transmittance(&through_pane),
            Vec3::new(0.5, 0.25, 1.0)
        );
        let through_both = Ray::segment(Vec3::new(0.2, 0.1, -1.0), Vec3::Z, 3.0);
        assert_eq!(scene.shadow_transmittance(&through_both), Vec3::ZERO);
        let beside = Ray::segment(Vec3::new(2.0, 0.1, -1.0), Vec3::Z, 3.0);
        assert_eq!(scene.shadow_transmittance(&beside), Vec3::ONE);
    }
}
