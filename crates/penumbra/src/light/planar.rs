//! The emitters as the path tracer's lanes sample them (`integrator/path/lanes.rs`): per
//! emitter its corners, normal, area, radiance and the probability of choosing it, one array
//! per quantity, so that sixteen lanes gather their chosen emitters' data at once instead of
//! each following its emitter's record and matching on its shape.

use super::{Emitter, EmitterShape};
use crate::fast_paths::COUNTED_EMITTERS_MAX;
use crate::math::lanes::{F32s, F32S_LANES};
use crate::math::Vec3;

/// The planar emitters' sampling data, structure of arrays indexed like
/// [`crate::scene::Scene::emitters`]; spheres' entries are zero, and [`PlanarEmitters::planar`]
/// says which entries hold one.
#[derive(Clone, Debug, Default)]
pub struct PlanarEmitters {
    /// The point for `u` is `a w0 + b w1 + c w2` (see [`corners`]), per axis.
    pub a: [Vec<f32>; 3],
    /// Second corner (or edge) per axis.
    pub b: [Vec<f32>; 3],
    /// Third corner (or edge) per axis.
    pub c: [Vec<f32>; 3],
    /// The emitting side's unit normal per axis.
    pub normal: [Vec<f32>; 3],
    /// Area.
    pub area: Vec<f32>,
    /// Emitted radiance per channel.
    pub radiance: [Vec<f32>; 3],
    /// Probability of being chosen ([`crate::scene::Scene::emitter_probability_by_power`]).
    pub choice: Vec<f32>,
    /// A triangle (square-root weights) rather than a parallelogram.
    pub triangle: Vec<bool>,
    /// Planar at all (false for spheres and ellipsoids).
    pub planar: Vec<bool>,
    /// The cumulative distribution of the choice ([`crate::scene::Scene::pick_emitter_by_power`]'s).
    cdf: Vec<f32>,
}

/// The corners and kind of a planar emitter, as the lanes sample it: the point for `u` is
/// `a w0 + b w1 + c w2`, with weights `(1, u.x, u.y)` for a parallelogram (corner and two
/// edges: `Emitter::sample_area`'s `corner + ab u.x + ac u.y`, since `corner * 1` is
/// `corner`) and the square-root parametrisation's for a triangle. `None` for spheres, for
/// emitters whose radiance an emission map gives and for two-sided ones (the scalar vertex
/// samples those).
#[inline]
pub fn corners(e: &Emitter) -> Option<([Vec3; 3], bool)> {
    if e.is_textured() || e.two_sided {
        return None;
    }
    match e.shape {
        EmitterShape::Parallelogram { corner, ab, ac } => Some(([corner, ab, ac], false)),
        EmitterShape::Triangle { p } => Some((p, true)),
        EmitterShape::Sphere(_) | EmitterShape::Ellipsoid(_) | EmitterShape::Primitive(_) => None,
    }
}

impl PlanarEmitters {
    /// The table of `emitters`, chosen by `cdf` (cumulative, ending at 1) with probabilities
    /// `choice`.
    pub fn new(emitters: &[Emitter], cdf: &[f32], choice: impl Fn(usize) -> f32) -> Self {
        let mut t = PlanarEmitters {
            cdf: cdf.to_vec(),
            ..Default::default()
        };
        let push = |a: &mut [Vec<f32>; 3], v: Vec3| {
            for (k, x) in v.to_array().into_iter().enumerate() {
                a[k].push(x);
            }
        };
        for (i, e) in emitters.iter().enumerate() {
            let (p, triangle) = corners(e).unwrap_or(([Vec3::ZERO; 3], false));
            push(&mut t.a, p[0]);
            push(&mut t.b, p[1]);
            push(&mut t.c, p[2]);
            push(&mut t.normal, e.normal);
            push(&mut t.radiance, e.radiance);
            t.area.push(e.area);
            t.choice.push(choice(i));
            t.triangle.push(triangle);
            t.planar.push(corners(e).is_some());
        }
        t
    }

    /// Number of emitters.
    pub fn len(&self) -> usize {
        self.area.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.area.is_empty()
    }

    /// The emitter that each lane's `u` chooses, [`crate::scene::Scene::pick_emitter_by_power`]'s
    /// index for it (the number of cumulative values at or below `u`, at most the last).
    /// There must be an emitter.
    #[inline(always)]
    pub fn pick(&self, u: F32s) -> [u32; F32S_LANES] {
        let last = self.len() - 1;
        let mut index = [0u32; F32S_LANES];
        if self.len() <= COUNTED_EMITTERS_MAX {
            // The distribution is non-decreasing, so the values at or below `u` are the
            // leading ones: counting them is the binary search's answer, without its jumps.
            // Counted in integer lanes: a float count's conversion back is a scalar one
            // per lane without AVX-512.
            for &c in &self.cdf {
                for (n, &u) in index.iter_mut().zip(&u.0) {
                    *n += (u >= c) as u32;
                }
            }
            for n in &mut index {
                *n = (*n).min(last as u32);
            }
        } else {
            for (i, u) in index.iter_mut().zip(u.0) {
                *i = self.cdf.partition_point(|&c| c <= u).min(last) as u32;
            }
        }
        index
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::test_scene::{load_str, ParseOptions};

    /// A scene of `n` quad lights of different powers and an emissive sphere.
    fn scene(n: usize) -> crate::scene::Scene {
        let mut text = String::from("size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\n");
        for i in 0..n {
            let r = 0.5 + (i * 7 % 5) as f32;
            text += &format!("quadLight {i} 0 0 0 0 1 1 0 0 {r} {r} {r}\n");
        }
        text += "emission 2 2 2\nsphere 5 0 0 0.25\n";
        load_str("p.test", &text, ParseOptions::default())
            .unwrap()
            .scene
    }

    #[test]
    fn lanes_choose_the_emitter_that_the_scene_chooses() {
        for n in [0, 1, 3, 15, 40] {
            let scene = scene(n);
            let table = scene.planar_emitters();
            assert_eq!(table.len(), n + 1);
            // Numbers across [0, 1), and each cumulative value itself and its neighbours.
            let mut us: Vec<f32> = (0..997).map(|k| k as f32 / 997.0).collect();
            for &c in &table.cdf {
                us.extend([c, c.next_down(), c.next_up()].map(|u| u.min(1.0f32.next_down())));
            }
            for chunk in us.chunks(F32S_LANES) {
                let u = F32s::from_fn(|k| chunk.get(k).copied().unwrap_or(0.0));
                let picked = table.pick(u);
                for (k, &u) in chunk.iter().enumerate() {
                    let (i, p) = scene.pick_emitter_by_power(u).unwrap();
                    assert_eq!(picked[k] as usize, i, "{n} emitters, u {u}");
                    assert_eq!(table.choice[i].to_bits(), p.to_bits());
                    let e = &scene.emitters[i];
                    assert_eq!(table.planar[i], corners(e).is_some());
                    assert_eq!(table.area[i], e.area);
                }
            }
        }
    }
}
