//! Front-to-back traversal: an explicit stack of (node, t_near, t_far), the interval split
//! where the ray crosses each node's plane, padded by a bound on that crossing's rounding.
//!
//! Why the padding suffices: a primitive is filed on every side it reaches in exact
//! arithmetic (`plane.rs`), so a hit point behind the plane lies in the child behind; its
//! exact t is at most the exact crossing, which the computed crossing misses by at most
//! [`Crossing::At`]'s `pad`; the hit test's own rounding is covered by the scene slack of
//! `kdtree::query::slack`, as for the kd-tree. Where the bound cannot be trusted (the ray
//! nearly parallel to the plane, overflow) both children get the whole interval.

use super::super::kdtree::query::{padded_range, slack, Mailbox, PlaneWalk};
use super::{Bsp, BspNode, MAX_DEPTH};
use crate::math::{Ray, Vec3};

/// Relative rounding bound of an f32 dot product of three terms plus one addition: 4 units
/// in the last place of the magnitudes summed (2 eps), doubled.
const DOT_TOL: f32 = 4.0 * f32::EPSILON;

/// Absolute bound for the rounding of products that underflow (a few denormal steps).
const DOT_TINY: f32 = 16.0 * f32::from_bits(1);

/// How the ray's line meets a node's plane.
enum Crossing {
    /// At `t`, within `pad`; `back_first` when it comes from behind.
    At { t: f32, pad: f32, back_first: bool },
    /// Never: the whole line is behind.
    Back,
    /// Never: the whole line is in front.
    Front,
    /// Unknown (nearly parallel, or in the plane): both children, the whole interval.
    Both,
}

/// Where the line `o + t d` crosses the plane of `node`; `oa`, `da` are `|o|`, `|d|`.
#[inline]
fn crossing(node: &BspNode, o: Vec3, d: Vec3, oa: Vec3, da: Vec3) -> Crossing {
    let n = Vec3::from_array(node.n);
    let na = n.abs();
    // The plane's signed distance along the line is `den * t - num`.
    let num = node.d - n.dot(o);
    let den = n.dot(d);
    let num_err = DOT_TOL * (na.dot(oa) + node.d.abs()) + DOT_TINY;
    let den_err = DOT_TOL * na.dot(da) + DOT_TINY;
    if den.abs() > 2.0 * den_err {
        // The sign of den is certain and |den| >= |computed den| / 2, so the crossing's
        // error is below (num_err + |t| den_err) * 2 / |den| plus the division's rounding;
        // doubled again for the rounding of this bound.
        let t = num / den;
        let pad = 4.0 * (num_err + t.abs() * den_err) / den.abs() + f32::EPSILON * t.abs();
        return if pad.is_finite() {
            Crossing::At {
                t,
                pad,
                back_first: den > 0.0,
            }
        } else {
            Crossing::Both
        };
    }
    // Exactly parallel when every product is zero for want of a factor (not by underflow):
    // then the distance is the constant -num, known to within num_err.
    let parallel = (0..3).all(|a| n[a] == 0.0 || d[a] == 0.0);
    if parallel && -num > num_err {
        Crossing::Front
    } else if parallel && -num < -num_err {
        Crossing::Back
    } else {
        Crossing::Both
    }
}

impl Bsp {
    /// Front-to-back traversal shared by both queries. `leaf_prim(prim, limit)` tests one
    /// primitive and returns true to stop; `limit` is the far end of the search, which the
    /// closure shrinks as it finds hits.
    #[inline]
    pub(super) fn walk(
        &self,
        ray: &Ray,
        limit: &mut f32,
        mut leaf_prim: impl FnMut(u32, &mut f32) -> bool,
    ) -> bool {
        if self.prims.is_empty() {
            return false;
        }
        let pad = slack(ray, &self.bounds);
        let Some((tn, tf)) = padded_range(
            self.bounds.min,
            self.bounds.max,
            ray,
            ray.dir.recip(),
            pad,
            *limit,
        ) else {
            return false;
        };
        let mut mailbox = Mailbox::new();
        let (o, d) = (ray.origin, ray.dir);
        let (oa, da) = (o.abs(), d.abs());
        let mut w = PlaneWalk::<MAX_DEPTH>::new(tn, tf);
        loop {
            // Entries are padded below, so anything they hold hits at or after `tn`.
            if !(w.tn > *limit) {
                let n = self.nodes[w.node as usize];
                if n.is_leaf() {
                    let first = n.link as usize;
                    for &p in &self.prims[first..first + n.count as usize] {
                        if !mailbox.seen(p) && leaf_prim(p, limit) {
                            return true;
                        }
                    }
                } else {
                    let (back, front) = (w.node + 1, n.link);
                    match crossing(&n, o, d, oa, da) {
                        Crossing::At {
                            t,
                            pad: p,
                            back_first,
                        } => {
                            let (first, second) = if back_first {
                                (back, front)
                            } else {
                                (front, back)
                            };
                            w.cross(first, second, t, p + pad);
                        }
                        Crossing::Back => w.node = back,
                        Crossing::Front => w.node = front,
                        Crossing::Both => {
                            w.push(front, w.tn, w.tf);
                            w.node = back;
                        }
                    }
                    continue;
                }
            }
            if !w.pop() {
                return false;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    /// The crossing of the stored plane in f64, where the products are exact: the truth the
    /// padded f32 crossing must enclose.
    fn exact(node: &BspNode, o: Vec3, d: Vec3) -> (f64, f64) {
        let n = Vec3::from_array(node.n).as_dvec3();
        (node.d as f64 - n.dot(o.as_dvec3()), n.dot(d.as_dvec3()))
    }

    #[test]
    fn the_padded_crossing_encloses_the_exact_one_even_for_grazing_rays() {
        let mut rng = Pcg32::new(12, 12);
        let mut r = || rng.next_f32() * 2.0 - 1.0;
        let (mut crossed, mut padded_wide) = (0, 0);
        for i in 0..20_000 {
            let n = Vec3::new(r(), r(), r()).normalize();
            let node = BspNode::interior(n, r() * 10.0, 0);
            let o = Vec3::new(r(), r(), r()) * [1.0, 1e3, 1e6][i % 3];
            // Directions nearly in the plane: a random one less its normal component, give
            // or take a little.
            let d = Vec3::new(r(), r(), r());
            let d = d - n * (n.dot(d) * (1.0 + r() * [1e-7, 1e-4, 1e-2][i % 3]));
            let (num, den) = exact(&node, o, d);
            match crossing(&node, o, d, o.abs(), d.abs()) {
                Crossing::At { t, pad, back_first } => {
                    crossed += 1;
                    assert_eq!(back_first, den > 0.0, "side of {o:?} {d:?}");
                    let te = num / den;
                    assert!(
                        (te - t as f64).abs() <= pad as f64,
                        "exact {te}, got {t} +- {pad}"
                    );
                    if pad > 1e-3 * t.abs() {
                        padded_wide += 1;
                    }
                }
                Crossing::Front => assert!(den == 0.0 && num < 0.0),
                Crossing::Back => assert!(den == 0.0 && num > 0.0),
                Crossing::Both => {}
            }
        }
        assert!(crossed > 10_000, "{crossed} crossings");
        // The grazing ones need far more than the scene slack gives.
        assert!(padded_wide > 100, "{padded_wide} wide pads");
    }

    #[test]
    fn a_ray_exactly_parallel_to_an_axis_plane_stays_on_its_side() {
        let node = BspNode::interior(Vec3::X, 0.5, 0);
        let d = Vec3::new(0.0, 0.3, -1.0);
        let side = |x: f32| {
            let o = Vec3::new(x, 0.0, 0.0);
            match crossing(&node, o, d, o.abs(), d.abs()) {
                Crossing::Back => "back",
                Crossing::Front => "front",
                Crossing::Both => "both",
                Crossing::At { .. } => "at",
            }
        };
        assert_eq!(side(0.25), "back");
        assert_eq!(side(0.75), "front");
        assert_eq!(side(0.5), "both");
    }
}
