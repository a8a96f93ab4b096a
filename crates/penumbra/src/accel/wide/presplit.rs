//! Triangle pre-splitting for the high-quality BVH (after Ernst & Greiner 2007, "Early split
//! clipping"; Karras & Aila 2013): a long, thin or diagonal triangle has a box far larger than
//! itself, which every ray near it must enter. Such triangles get several references, each with
//! the box of the part of the triangle in one half of the original box, so the SAH can place
//! them tightly. References share the triangle id; a leaf tests the triangle itself, so hits
//! are unchanged.

use super::build::PrimRef;
use crate::math::{Aabb, Vec3};
use rayon::prelude::*;

/// Boxes larger than this multiple of the mean box area are split.
const AREA_FACTOR: f32 = 4.0;
/// At most 2^MAX_DEPTH references per triangle.
const MAX_DEPTH: u32 = 3;
/// The total reference count stays below this multiple of the triangle count.
const MAX_GROWTH: f32 = 1.5;

/// References for triangles `0..n` (vertices from `tri`), splitting those with oversized
/// boxes. Degenerate and non-finite triangles keep one (unsplit) reference.
pub fn presplit(n: u32, tri: impl Fn(u32) -> [Vec3; 3] + Sync) -> Vec<PrimRef> {
    let boxes: Vec<Aabb> = (0..n).into_par_iter().map(|i| bounds(&tri(i))).collect();
    let valid: Vec<&Aabb> = boxes
        .iter()
        .filter(|b| super::super::valid_bounds(b))
        .collect();
    let mean = valid.iter().map(|b| b.area() as f64).sum::<f64>() / valid.len().max(1) as f64;
    let threshold = (mean as f32 * AREA_FACTOR).max(f32::MIN_POSITIVE);
    let budget = ((n as f32 * (MAX_GROWTH - 1.0)) as usize).max(1);
    // Spend the budget on the worst boxes first.
    let mut order: Vec<u32> = (0..n)
        .filter(|&i| {
            super::super::valid_bounds(&boxes[i as usize]) && boxes[i as usize].area() > threshold
        })
        .collect();
    order.sort_unstable_by(|&a, &b| {
        boxes[b as usize]
            .area()
            .total_cmp(&boxes[a as usize].area())
    });
    let mut split = vec![false; n as usize];
    let mut extra = 0usize;
    for &i in &order {
        let pieces = (boxes[i as usize].area() / threshold)
            .log2()
            .ceil()
            .clamp(1.0, MAX_DEPTH as f32) as u32;
        let cost = (1usize << pieces) - 1;
        if extra + cost > budget {
            break;
        }
        extra += cost;
        split[i as usize] = true;
    }
    let mut refs = Vec::with_capacity(n as usize + extra);
    for i in 0..n {
        let b = boxes[i as usize];
        if !super::super::valid_bounds(&b) {
            continue;
        }
        if split[i as usize] {
            let pieces = (b.area() / threshold)
                .log2()
                .ceil()
                .clamp(1.0, MAX_DEPTH as f32) as u32;
            split_rec(&tri(i), b, pieces, i, &mut refs);
        } else {
            refs.push(PrimRef::new(&b, i));
        }
    }
    refs
}

fn bounds(t: &[Vec3; 3]) -> Aabb {
    Aabb::from_points(t[0], t[1]).grow(t[2])
}

/// Halves `cell` along its longest axis and recurses with the triangle's clipped bounds.
fn split_rec(t: &[Vec3; 3], cell: Aabb, depth: u32, id: u32, out: &mut Vec<PrimRef>) {
    if depth == 0 {
        out.push(PrimRef::new(&cell, id));
        return;
    }
    let axis = cell.largest_axis();
    let mid = cell.center()[axis];
    for (lo, hi) in [(cell.min[axis], mid), (mid, cell.max[axis])] {
        let mut half = cell;
        half.min[axis] = lo;
        half.max[axis] = hi;
        let clipped = clip_bounds(t, &half);
        if super::super::valid_bounds(&clipped) {
            split_rec(t, conservative(clipped, &bounds(t)), depth - 1, id, out);
        }
    }
}

/// `clipped` grown by the rounding of the clip points (a few ulps of the triangle's largest
/// coordinate on each axis: a clip point's error scales with the vertices it comes from) and
/// kept inside the triangle's exact box `whole`. Without the margin, a
/// triangle one ulp thin on an axis (a wall whose corners are off its plane by an ulp, as in
/// converted scenes) can lie partly outside its pieces, and rays through there miss it.
fn conservative(clipped: Aabb, whole: &Aabb) -> Aabb {
    let margin = whole.min.abs().max(whole.max.abs()) * (4.0 * f32::EPSILON);
    Aabb {
        min: (clipped.min - margin).max(whole.min),
        max: (clipped.max + margin).min(whole.max),
    }
}

/// Bounds of the part of triangle `t` inside `cell` (Sutherland-Hodgman against its six
/// planes), or the empty box.
fn clip_bounds(t: &[Vec3; 3], cell: &Aabb) -> Aabb {
    let mut poly: Vec<Vec3> = t.to_vec();
    for axis in 0..3 {
        for (plane, keep_below) in [(cell.min[axis], false), (cell.max[axis], true)] {
            let inside = |p: &Vec3| {
                if keep_below {
                    p[axis] <= plane
                } else {
                    p[axis] >= plane
                }
            };
            let mut next = Vec::with_capacity(poly.len() + 1);
            for k in 0..poly.len() {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                if inside(&a) {
                    next.push(a);
                }
                if inside(&a) != inside(&b) {
                    let s = (plane - a[axis]) / (b[axis] - a[axis]);
                    let mut p = a + (b - a) * s;
                    p[axis] = plane;
                    next.push(p);
                }
            }
            poly = next;
            if poly.is_empty() {
                return Aabb::EMPTY;
            }
        }
    }
    poly.iter().fold(Aabb::EMPTY, |b, p| b.grow(*p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_diagonal_triangle_gets_tight_references() {
        // 999 small triangles and one long diagonal sliver.
        let small = |i: u32| {
            let c = Vec3::new(i as f32 % 10.0, (i / 10) as f32 % 10.0, (i / 100) as f32);
            [c, c + Vec3::X * 0.1, c + Vec3::Y * 0.1]
        };
        let sliver = [Vec3::ZERO, Vec3::splat(10.0), Vec3::new(10.0, 10.0, 10.1)];
        let tri = |i: u32| if i == 999 { sliver } else { small(i) };
        let refs = presplit(1000, tri);
        let pieces: Vec<&PrimRef> = refs.iter().filter(|r| r.id() == 999).collect();
        assert_eq!(pieces.len(), 8, "split into 2^MAX_DEPTH references");
        assert_eq!(refs.len(), 1007);
        let whole = bounds(&sliver).area();
        let parts: f32 = refs
            .iter()
            .filter(|r| r.id() == 999)
            .map(|r| r.aabb().area())
            .sum();
        assert!(
            parts < whole * 0.5,
            "the pieces' boxes are far smaller: {parts} vs {whole}"
        );
        // Every piece box lies inside the triangle's box.
        for r in pieces {
            let b = r.aabb();
            assert_eq!(bounds(&sliver).union(&b), bounds(&sliver));
        }
    }

    #[test]
    fn clipping_matches_the_triangle_inside_the_cell() {
        let t = [
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        let cell = Aabb::from_points(Vec3::new(1.0, -1.0, -1.0), Vec3::new(3.0, 3.0, 1.0));
        let b = clip_bounds(&t, &cell);
        assert!((b.min - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-6);
        assert!((b.max - Vec3::new(2.0, 1.0, 0.0)).length() < 1e-6);
    }
}
