//! Emitters whose radiance an emission map gives (`emissionmap`, MTL `map_Ke`, glTF
//! `emissiveTexture`): the map's value at a point of the emitter, the same function whether
//! next event estimation sampled the point or a ray hit it, so that the MIS weights of the
//! two strategies sum to one over the same integrand.
//!
//! The radiance is the map's full-resolution bilinear lookup ([`Footprint::POINT`]) at the
//! point's uv, for both strategies: a ray's cone would filter what it hits but not what
//! light sampling finds, and the two would estimate different integrals. An emitter's power
//! (light choice, the light BVH, `analyticdirect`) is its map's mean: over a triangle the
//! mean of lookups at the centroids of its 36 sub-triangles, each filtered at the MIP level
//! of a sub-triangle's uv width; over a sphere the map's overall mean (the
//! coarsest MIP level, not weighted by the sphere's area element). Cylinders, cones, boxes
//! and disks emit their map's overall mean everywhere, seen and sampled alike (their area
//! sampling gives no uv).

use super::Scene;
use crate::light::{Emitter, EmitterShape};
use crate::material::TextureSlot;
use crate::math::{Vec2, Vec3, Vec4};
use crate::texture::{Footprint, Texture};

/// Each triangle's mean is taken at the centroids of its subdivision into this many
/// squared congruent triangles (exact for a map linear over the triangle).
const MEAN_SPLITS: usize = 6;

/// An emitter's emission map and how a point of the emitter finds its uv.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmissionMap {
    /// The texture (its colour channels are the radiance).
    pub slot: TextureSlot,
    /// The uv parameterisation of the emitter's surface.
    pub uv: EmissionUv,
}

/// How a point of a textured emitter finds its texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EmissionUv {
    /// A triangle's corner uvs, interpolated at the point's barycentrics (mesh triangles,
    /// and a polygon's triangles, whose planar uv is affine in position).
    Corners([Vec2; 3]),
    /// A sphere's natural parameterisation about this centre (an ellipsoid's: the
    /// direction from its centre, as its hits take it).
    Sphere {
        /// World-space centre.
        centre: Vec3,
    },
}

impl Scene {
    /// Radiance that emitter `i` sends from its point `q` (any direction on its emitting
    /// side): constant, or its emission map's value at `q`.
    #[inline]
    pub fn emitter_radiance(&self, i: usize, q: Vec3) -> Vec3 {
        let e = &self.emitters[i];
        if !e.is_textured() {
            return e.radiance;
        }
        self.mapped_radiance(e, q)
    }

    /// Radiance that emitter `i` sends from its point `q` with normal `n` toward `w`
    /// (pointing away): [`Scene::emitter_radiance`] on its emitting side (either side of a
    /// two-sided one), zero behind.
    #[inline]
    pub fn emitted_toward(&self, i: usize, q: Vec3, n: Vec3, w: Vec3) -> Vec3 {
        if self.emitters[i].emits_toward(n, w) {
            self.emitter_radiance(i, q)
        } else {
            Vec3::ZERO
        }
    }

    /// Whether some emitter's radiance comes from an emission map.
    pub fn has_textured_emitters(&self) -> bool {
        !self.emission_maps.is_empty()
    }

    /// The emission map of textured emitter `e` at its point `q`.
    #[inline(never)]
    fn mapped_radiance(&self, e: &Emitter, q: Vec3) -> Vec3 {
        let map = &self.emission_maps[e.texture as usize];
        let uv = match (map.uv, e.shape) {
            (EmissionUv::Corners(uv), EmitterShape::Triangle { p }) => {
                let (b1, b2) = barycentrics(p, q);
                uv[0] * (1.0 - b1 - b2) + uv[1] * b1 + uv[2] * b2
            }
            (EmissionUv::Sphere { centre }, _) => {
                super::texturing::sphere_uv((q - centre).normalize_or_zero())
            }
            // Not made (`emission_map`): constant radiance instead.
            (EmissionUv::Corners(_), _) => return e.radiance,
        };
        let t = &self.textures[map.slot.texture as usize];
        t.eval(uv, Footprint::POINT).truncate().max(Vec3::ZERO)
    }
}

/// The barycentric coordinates (of `p[1]`, `p[2]`) of `q`, projected onto the triangle's
/// plane.
#[inline]
fn barycentrics(p: [Vec3; 3], q: Vec3) -> (f32, f32) {
    let (e1, e2, d) = (p[1] - p[0], p[2] - p[0], q - p[0]);
    let (a, b, c) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (d1, d2) = (d.dot(e1), d.dot(e2));
    let det = a * c - b * b;
    if !(det > 0.0) {
        return (0.0, 0.0);
    }
    ((c * d1 - b * d2) / det, (a * d2 - b * d1) / det)
}

/// Mean of `texture`'s colour over the triangle with corner uvs `uv` (module docs).
pub(crate) fn triangle_mean(texture: &Texture, uv: [Vec2; 3]) -> Vec3 {
    let n = MEAN_SPLITS;
    let area = 0.5 * (uv[1] - uv[0]).perp_dot(uv[2] - uv[0]).abs();
    let width = (area.sqrt() / n as f32).max(f32::MIN_POSITIVE);
    let footprint = Footprint {
        log2_uv_width: width.log2(),
    };
    let at = |a: f32, b: f32| {
        let (a, b) = (a / n as f32, b / n as f32);
        texture.eval(uv[0] * (1.0 - a - b) + uv[1] * a + uv[2] * b, footprint)
    };
    let mut sum = Vec4::ZERO;
    for i in 0..n {
        for j in 0..n - i {
            // The upright sub-triangle at (i, j), and the inverted one beside it.
            sum += at(i as f32 + 1.0 / 3.0, j as f32 + 1.0 / 3.0);
            if i + j + 1 < n {
                sum += at(i as f32 + 2.0 / 3.0, j as f32 + 2.0 / 3.0);
            }
        }
    }
    (sum.truncate() / (n * n) as f32).max(Vec3::ZERO)
}

/// Mean of `texture`'s colour over its whole image (its coarsest MIP level).
pub(crate) fn overall_mean(texture: &Texture) -> Vec3 {
    let coarsest = Footprint {
        log2_uv_width: f32::INFINITY,
    };
    texture
        .eval(Vec2::splat(0.5), coarsest)
        .truncate()
        .max(Vec3::ZERO)
}

/// Emitter `e` driven by emission map `slot` with uvs `uv`: its radiance set to the map's
/// mean, its map appended to `maps`.
pub(super) fn mapped(
    mut e: Emitter,
    slot: TextureSlot,
    uv: EmissionUv,
    textures: &[Texture],
    maps: &mut Vec<EmissionMap>,
) -> Emitter {
    let t = &textures[slot.texture as usize];
    e.radiance = match uv {
        EmissionUv::Corners(c) => triangle_mean(t, c),
        EmissionUv::Sphere { .. } => overall_mean(t),
    };
    e.texture = maps.len() as u32;
    maps.push(EmissionMap { slot, uv });
    e
}

#[cfg(test)]
#[path = "emission_maps_tests.rs"]
mod tests;
