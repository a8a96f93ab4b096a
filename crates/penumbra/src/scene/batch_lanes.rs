//! The batch's other objects sixteen rays at once: after the batch mesh has answered, the
//! course scenes' few other objects (a quad light's parallelogram, a sphere) were tested ray
//! by ray through the top level, and that took as long as the mesh (`hw3/cornellSimple`:
//! a third of the render). Where every other object is a static sphere or parallelogram, they
//! are tested here over [`F32S_LANES`] rays at a time instead ([`crate::math::lanes`]), each lane
//! doing the scalar test's IEEE operations in the same order ([`Sphere::intersect`],
//! [`Emitter::intersect`]): the same t for every ray, and the same object except where two are
//! hit at exactly the same t (as through the top level, either may be reported).

use super::{Object, SceneHit, Shape};
use crate::fast_paths::LANE_OBJECTS_MAX;
use crate::geometry::Sphere;
use crate::light::{Emitter, EmitterShape};
use crate::math::lanes::{F32s, Mask, Vec3s, F32S_LANES};
use crate::math::{Ray, Vec3};

/// An object that the lanes test.
#[derive(Clone, Copy, Debug)]
enum LaneShape {
    Sphere(Sphere),
    /// A parallelogram from `corner` along `ab` and `ac`, with the values that
    /// [`Emitter::intersect`] derives from them (computed once, the same way).
    Parallelogram {
        corner: Vec3,
        ab: Vec3,
        ac: Vec3,
        n: Vec3,
        aa: f32,
        bb: f32,
        cc: f32,
        det: f32,
    },
}

/// The objects besides the batch object, in index order, when the lanes can test them all.
#[derive(Clone, Debug, Default)]
pub(super) struct LaneObjects {
    objects: Vec<(u32, LaneShape)>,
}

impl LaneObjects {
    /// The objects of the scene other than `batch`, if there are at most [`LANE_OBJECTS_MAX`] and each
    /// is a static sphere or a parallelogram emitter.
    pub(super) fn new(objects: &[Object], emitters: &[Emitter], batch: u32) -> Option<Self> {
        let mut lane = Vec::new();
        for (o, obj) in objects.iter().enumerate() {
            if o as u32 == batch {
                continue;
            }
            if obj.motion != Object::STATIC {
                return None;
            }
            let shape = match obj.shape {
                Shape::Sphere(s) => LaneShape::Sphere(s),
                Shape::Emitter(i) => match emitters[i as usize].shape {
                    EmitterShape::Parallelogram { corner, ab, ac } => {
                        let (aa, bb, cc) = (ab.dot(ab), ab.dot(ac), ac.dot(ac));
                        LaneShape::Parallelogram {
                            corner,
                            ab,
                            ac,
                            n: ab.cross(ac),
                            aa,
                            bb,
                            cc,
                            det: aa * cc - bb * bb,
                        }
                    }
                    _ => return None,
                },
                _ => return None,
            };
            lane.push((o as u32, shape));
        }
        (lane.len() <= LANE_OBJECTS_MAX).then_some(LaneObjects { objects: lane })
    }

    /// Lowers each ray's hit in `hits` to the nearest on these objects (`rays[k]` up to its
    /// hit so far, or its `t_max`).
    pub(super) fn nearest(&self, rays: &[Ray], hits: &mut [Option<SceneHit>]) {
        crate::simd::dispatch!(self.nearest_in(rays, hits))
    }

    /// Sets `blocked` for each ray that one of these objects blocks within its range.
    pub(super) fn blocking(&self, rays: &[Ray], blocked: &mut [bool]) {
        crate::simd::dispatch!(self.blocking_in(rays, blocked))
    }

    /// [`LaneObjects::nearest`]: the objects in index order, a hit kept where it is nearer
    /// than the best so far (the top level's rule).
    #[inline(always)]
    fn nearest_in(&self, rays: &[Ray], hits: &mut [Option<SceneHit>]) {
        for (rays, hits) in rays.chunks(F32S_LANES).zip(hits.chunks_mut(F32S_LANES)) {
            let r = RayLanes::new(rays);
            let mut best = F32s::from_fn(|k| match hits.get(k) {
                Some(Some(h)) => h.t,
                _ => r.t_max.0[k],
            });
            let mut winner = [u32::MAX; F32S_LANES];
            for &(o, shape) in &self.objects {
                let (hit, t) = shape.hit(&r, best);
                let nearer = hit & t.lt(best);
                best = nearer.select(t, best);
                for (w, &n) in winner.iter_mut().zip(&nearer.0) {
                    *w = if n { o } else { *w };
                }
            }
            for (k, hit) in hits.iter_mut().enumerate() {
                if winner[k] != u32::MAX {
                    *hit = Some(SceneHit {
                        t: best.0[k],
                        object: winner[k],
                        prim: 0,
                        u: 0.0,
                        v: 0.0,
                    });
                }
            }
        }
    }

    /// [`LaneObjects::blocking`]: each object against each ray's whole range.
    #[inline(always)]
    fn blocking_in(&self, rays: &[Ray], blocked: &mut [bool]) {
        for (rays, blocked) in rays.chunks(F32S_LANES).zip(blocked.chunks_mut(F32S_LANES)) {
            let r = RayLanes::new(rays);
            let mut any = Mask::splat(false);
            for (_, shape) in &self.objects {
                any = any | shape.hit(&r, r.t_max).0;
            }
            for (b, &a) in blocked.iter_mut().zip(&any.0) {
                *b = *b || a;
            }
        }
    }
}

/// Up to [`F32S_LANES`] rays, one array per quantity; lanes past the rays have an empty range.
struct RayLanes {
    origin: Vec3s,
    dir: Vec3s,
    t_min: F32s,
    t_max: F32s,
}

impl RayLanes {
    #[inline(always)]
    fn new(rays: &[Ray]) -> Self {
        let ray = |k: usize| rays.get(k).copied();
        RayLanes {
            origin: Vec3s::from_fn(|k| ray(k).map_or(Vec3::ZERO, |r| r.origin)),
            dir: Vec3s::from_fn(|k| ray(k).map_or(Vec3::Z, |r| r.dir)),
            t_min: F32s::from_fn(|k| ray(k).map_or(0.0, |r| r.t_min)),
            t_max: F32s::from_fn(|k| ray(k).map_or(f32::NEG_INFINITY, |r| r.t_max)),
        }
    }
}

impl LaneShape {
    /// Which lanes hit the shape inside `(t_min, t_max)` of their ray, and where.
    #[inline(always)]
    fn hit(&self, r: &RayLanes, t_max: F32s) -> (Mask, F32s) {
        match *self {
            LaneShape::Sphere(s) => sphere_hit(r, t_max, s),
            LaneShape::Parallelogram {
                corner,
                ab,
                ac,
                n,
                aa,
                bb,
                cc,
                det,
            } => {
                // `Emitter::intersect`, step by step.
                let zero = F32s::splat(0.0);
                let one = F32s::splat(1.0);
                let n = Vec3s::splat(n);
                let denom = n.dot(r.dir);
                let t = n.dot(Vec3s::splat(corner) - r.origin) / denom;
                let in_range = t.gt(r.t_min) & t.lt(t_max);
                let d = (r.origin + r.dir * t) - Vec3s::splat(corner);
                let (d1, d2) = (d.dot(Vec3s::splat(ab)), d.dot(Vec3s::splat(ac)));
                let u = (F32s::splat(cc) * d1 - F32s::splat(bb) * d2) / F32s::splat(det);
                let v = (F32s::splat(aa) * d2 - F32s::splat(bb) * d1) / F32s::splat(det);
                let inside = u.ge(zero) & u.le(one) & v.ge(zero) & v.le(one);
                (!denom.eq(zero) & in_range & inside, t)
            }
        }
    }
}

/// `Sphere::intersect` per lane: its roots without cancellation, the smaller one in range.
#[inline(always)]
fn sphere_hit(r: &RayLanes, t_max: F32s, s: Sphere) -> (Mask, F32s) {
    let zero = F32s::splat(0.0);
    let radius = F32s::splat(s.radius);
    let f = r.origin - Vec3s::splat(s.center);
    let a = r.dir.dot(r.dir);
    let b = -f.dot(r.dir);
    let l = f + r.dir * (b / a);
    let disc = a * (radius * radius - l.dot(l));
    let c = f.dot(f) - radius * radius;
    let q = b + disc.sqrt().zip(b, f32::copysign);
    // q = 0 (the origin at the centre): both roots 0.
    let degenerate = q.eq(zero);
    let (t0, t1) = (c / q, q / a);
    let t0 = degenerate.select(zero, t0);
    let t1 = degenerate.select(zero, t1);
    let ordered = t0.le(t1);
    let (near, far) = (ordered.select(t0, t1), ordered.select(t1, t0));
    let near_in = near.gt(r.t_min) & near.lt(t_max);
    let far_in = far.gt(r.t_min) & far.lt(t_max);
    (
        !disc.lt(zero) & (near_in | far_in),
        near_in.select(near, far),
    )
}
