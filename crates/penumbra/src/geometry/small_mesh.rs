//! A mesh small enough to be tested whole against streams of rays
//! ([`super::ray_stream`]): its triangles in a few groups of up to twelve, chosen by the
//! surface area heuristic (split to four or fewer, then merged where that costs less),
//! each with its box, its distinct vertices (each transformed into
//! a packet's ray space once for all the group's triangles around it) and its triangles as
//! indices into them.

use super::triangle4::{Triangle4, TRIANGLE4_LANES};
use crate::math::{Aabb, Vec3};

pub use crate::fast_paths::SMALL_MESH_MAX_PACKETS;

/// A small mesh's triangles in groups with their boxes: a ray tests a group's triangles only
/// where it enters the group's box before its best hit so far.
#[derive(Clone, Debug, Default)]
pub struct SmallMesh {
    /// Each group's distinct vertices (equal bit for bit counts as the same), `[axis][vertex]`.
    pub(super) v: [Vec<f32>; 3],
    /// Per triangle: its three vertices' indices into `v` and its id.
    pub(super) tris: Vec<([u8; 3], u32)>,
    /// The groups, covering `v` and `tris` in order, smallest box (by area) first: the
    /// streams test them in this order, and in a room the largest are the walls, which a
    /// ray reaches last; the rays that hit the furniture first then pass the walls' boxes
    /// by, and shadow rays end sooner (on the Mitsuba box, 6 % fewer rays enter groups for
    /// nearest hits and 11 % fewer shadow rays).
    pub(super) groups: Vec<MeshGroup>,
}

/// One group of a [`SmallMesh`]: its box and its ranges of vertices and triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct MeshGroup {
    /// Lower and upper corners of the group's triangles' box.
    pub lo: [f32; 3],
    pub hi: [f32; 3],
    /// `v[first_vertex..end_vertex]` and `tris[first_tri..end_tri]`.
    pub first_vertex: u8,
    pub end_vertex: u8,
    pub first_tri: u8,
    pub end_tri: u8,
}

/// Most triangles in a group.
pub(super) const GROUP_MAX: usize = 12;

/// The surface area heuristic splits sets of more triangles than this; groups are then
/// merged up to [`GROUP_MAX`] where that costs less (see [`merge`]).
const SPLIT_ABOVE: usize = 4;

/// Costs in triangle tests of one ray: of the slab test of a group's box, which every ray
/// of a stream pays, and of entering the group (being gathered into a packet and its hit
/// scattered back), which the rays that enter it pay (measured: about half and four and a
/// half).
const SLAB_COST: f32 = 0.5;
const ENTER_COST: f32 = 4.5;

impl SmallMesh {
    /// The triangles of `packets` (padding lanes left out) in groups chosen by the surface
    /// area heuristic; `None` for more than [`SMALL_MESH_MAX_PACKETS`] packets.
    pub fn new(packets: &[Triangle4]) -> Option<SmallMesh> {
        if packets.len() > SMALL_MESH_MAX_PACKETS {
            return None;
        }
        let mut tris: Vec<([Vec3; 3], u32)> = Vec::new();
        for p in packets {
            for lane in 0..TRIANGLE4_LANES {
                if p.id[lane] != u32::MAX {
                    let corner = |k: usize| Vec3::from_array([0, 1, 2].map(|a| p.v[k][a][lane]));
                    tris.push(([corner(0), corner(1), corner(2)], p.id[lane]));
                }
            }
        }
        let mut mesh = SmallMesh::default();
        let mut groups = Vec::new();
        let whole = tris
            .iter()
            .fold(Aabb::EMPTY, |b, (p, _)| b.grow(p[0]).grow(p[1]).grow(p[2]));
        let per_area = 1.0 / whole.area().max(f32::MIN_POSITIVE);
        split(&mut tris, per_area, &mut groups);
        // The groups' triangles, merged, then ordered by their boxes' areas (see `groups`).
        let mut sets = Vec::new();
        let mut start = 0;
        for len in groups {
            sets.push(tris[start..start + len].to_vec());
            start += len;
        }
        merge(&mut sets, per_area);
        let area = |t: &[([Vec3; 3], u32)]| bounds(t).area();
        sets.sort_by(|a, b| area(a).total_cmp(&area(b)));
        for set in &sets {
            mesh.push_group(set);
        }
        Some(mesh)
    }

    /// Appends a group of triangles, each distinct vertex once.
    fn push_group(&mut self, tris: &[([Vec3; 3], u32)]) {
        // At most 3 * 4 * SMALL_MESH_MAX_PACKETS = 144 vertices and 48 triangles.
        let (first_vertex, first_tri) = (self.vertex_count(), self.tris.len());
        let mut seen: Vec<[u32; 3]> = Vec::new();
        let mut bounds = Aabb::EMPTY;
        for (verts, id) in tris {
            let corners = verts.map(|p| {
                let bits = p.to_array().map(f32::to_bits);
                let index = seen.iter().position(|&s| s == bits).unwrap_or_else(|| {
                    seen.push(bits);
                    for (a, &x) in p.to_array().iter().enumerate() {
                        self.v[a].push(x);
                    }
                    bounds = bounds.grow(p);
                    seen.len() - 1
                });
                (first_vertex + index) as u8
            });
            self.tris.push((corners, *id));
        }
        self.groups.push(MeshGroup {
            lo: bounds.min.to_array(),
            hi: bounds.max.to_array(),
            first_vertex: first_vertex as u8,
            end_vertex: self.vertex_count() as u8,
            first_tri: first_tri as u8,
            end_tri: self.tris.len() as u8,
        });
    }

    /// Number of vertices (distinct within each group).
    pub fn vertex_count(&self) -> usize {
        self.v[0].len()
    }

    /// Heap bytes.
    pub fn memory_bytes(&self) -> usize {
        self.v.iter().map(|a| a.capacity() * 4).sum::<usize>()
            + self.tris.capacity() * std::mem::size_of::<([u8; 3], u32)>()
            + self.groups.capacity() * std::mem::size_of::<MeshGroup>()
    }
}

/// The bounds of `tris`.
fn bounds(tris: &[([Vec3; 3], u32)]) -> Aabb {
    tris.iter()
        .fold(Aabb::EMPTY, |b, (p, _)| b.grow(p[0]).grow(p[1]).grow(p[2]))
}

/// What a group of `tris` costs a ray, in triangle tests (see [`split`]).
fn group_cost(tris: &[([Vec3; 3], u32)], per_area: f32) -> f32 {
    SLAB_COST + bounds(tris).area() * per_area * (ENTER_COST + tris.len() as f32)
}

/// Merges the two groups whose merging saves the most (by [`group_cost`]) while one saves
/// something and the merged group has at most [`GROUP_MAX`] triangles. A single cut of the
/// top-down split rarely shows what several would gain (the pieces of one box each keep
/// nearly its whole box), so groups are split small and merged back: on the Mitsuba box
/// the furniture's pieces merge (14 groups to 8: 43 % fewer slab tests, 29 % fewer
/// entries for nearest hits, 48 % for shadow rays), while a room's flat walls, whose merged
/// boxes would hold the room, stay apart. Up to eight measured 1.05x slower than twelve;
/// sixteen merged no more.
fn merge(sets: &mut Vec<Vec<([Vec3; 3], u32)>>, per_area: f32) {
    loop {
        let mut best: Option<(f32, usize, usize)> = None;
        for i in 0..sets.len() {
            for j in i + 1..sets.len() {
                if sets[i].len() + sets[j].len() > GROUP_MAX {
                    continue;
                }
                let both = [&sets[i][..], &sets[j][..]].concat();
                let saving = group_cost(&sets[i], per_area) + group_cost(&sets[j], per_area)
                    - group_cost(&both, per_area);
                if saving > 0.0 && best.is_none_or(|(s, _, _)| saving > s) {
                    best = Some((saving, i, j));
                }
            }
        }
        let Some((_, i, j)) = best else {
            return;
        };
        let merged = sets.swap_remove(j);
        sets[i].extend(merged);
    }
}

/// Orders `tris` into groups (their lengths appended to `groups`, in order) by the surface
/// area heuristic: a group costs every ray its slab test, and the rays that enter its box
/// (their share the box's area over the mesh's, `1 / whole_area` given) the cost of entering
/// and of its triangle tests. A set is split in two, at the best cut of its centroids along
/// any axis, while that costs less or while it has more than [`SPLIT_ABOVE`] triangles.
/// Quadratic in the triangle count, which is at most 48.
fn split(tris: &mut [([Vec3; 3], u32)], per_area: f32, groups: &mut Vec<usize>) {
    let n = tris.len();
    if n == 0 {
        return;
    }
    let cost = |t: &[([Vec3; 3], u32)]| group_cost(t, per_area);
    let centroid = |t: &([Vec3; 3], u32)| t.0[0] + t.0[1] + t.0[2];
    let mut best: Option<(f32, usize, usize)> = None;
    for axis in 0..3 {
        tris.sort_by(|a, b| centroid(a)[axis].total_cmp(&centroid(b)[axis]));
        for cut in 1..n {
            let c = cost(&tris[..cut]) + cost(&tris[cut..]);
            if best.is_none_or(|(b, _, _)| c < b) {
                best = Some((c, axis, cut));
            }
        }
    }
    match best {
        Some((c, axis, cut)) if n > SPLIT_ABOVE || c < cost(tris) => {
            tris.sort_by(|a, b| centroid(a)[axis].total_cmp(&centroid(b)[axis]));
            let (left, right) = tris.split_at_mut(cut);
            split(left, per_area, groups);
            split(right, per_area, groups);
        }
        _ => groups.push(n),
    }
}

// Vertex indices are `u8`s: at most three per triangle.
const _: () = assert!(3 * TRIANGLE4_LANES * SMALL_MESH_MAX_PACKETS <= u8::MAX as usize + 1);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use crate::sampling::Pcg32;

    /// Every triangle once, with its own vertices; each group's vertices distinct, its
    /// triangles indexing only them, its box theirs, and at most [`GROUP_MAX`] of them.
    fn check_groups(m: &SmallMesh, tris: &[([Vec3; 3], u32)]) {
        let at = |i: u8| Vec3::new(m.v[0][i as usize], m.v[1][i as usize], m.v[2][i as usize]);
        let mut ids: Vec<u32> = m.tris.iter().map(|&(_, id)| id).collect();
        ids.sort_unstable();
        let mut want: Vec<u32> = tris.iter().map(|&(_, id)| id).collect();
        want.sort_unstable();
        assert_eq!(ids, want);
        for (idx, id) in &m.tris {
            let (p, _) = tris.iter().find(|(_, i)| i == id).unwrap();
            assert_eq!(idx.map(at), *p);
        }
        let (mut next_vertex, mut next_tri) = (0, 0);
        let area = |g: &MeshGroup| {
            Aabb::EMPTY
                .grow(Vec3::from_array(g.lo))
                .grow(Vec3::from_array(g.hi))
                .area()
        };
        assert!(
            m.groups.windows(2).all(|w| area(&w[0]) <= area(&w[1])),
            "groups smallest first"
        );
        for g in &m.groups {
            assert_eq!((g.first_vertex, g.first_tri), (next_vertex, next_tri));
            (next_vertex, next_tri) = (g.end_vertex, g.end_tri);
            let n = (g.end_tri - g.first_tri) as usize;
            assert!((1..=GROUP_MAX).contains(&n));
            let verts: Vec<Vec3> = (g.first_vertex..g.end_vertex).map(at).collect();
            for (k, v) in verts.iter().enumerate() {
                assert!(!verts[..k].contains(v), "a vertex stored twice in a group");
                let inside = (0..3).all(|a| g.lo[a] <= v[a] && v[a] <= g.hi[a]);
                assert!(inside, "{v} outside its group's box");
            }
            for (idx, _) in &m.tris[g.first_tri as usize..g.end_tri as usize] {
                assert!(idx
                    .iter()
                    .all(|i| (g.first_vertex..g.end_vertex).contains(i)));
            }
        }
        assert_eq!(
            (next_vertex as usize, next_tri as usize),
            (m.vertex_count(), m.tris.len())
        );
    }

    #[test]
    fn shared_vertices_are_stored_once_per_group() {
        let (a, b, c, d) = (Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
        let tris = [([a, b, c], 7), ([a, c, d], 3), ([b, c, -d], 9)];
        let packets = [Triangle4::pack(&tris)];
        let m = SmallMesh::new(&packets).unwrap();
        check_groups(&m, &tris);
        // Three triangles this close together are cheaper as one group.
        assert_eq!(m.groups.len(), 1);
        assert_eq!(m.vertex_count(), 5);
        let many = vec![packets[0]; SMALL_MESH_MAX_PACKETS + 1];
        assert!(SmallMesh::new(&many).is_none());
    }

    #[test]
    fn groups_keep_far_apart_triangles_apart() {
        // Two clusters of small triangles far apart, 48 triangles in all: no group spans both.
        let mut rng = Pcg32::new(5, 8);
        let mut p = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 0.1;
        let tris: Vec<([Vec3; 3], u32)> = (0..48)
            .map(|i| {
                let at = Vec3::splat(if i % 2 == 0 { 0.0 } else { 10.0 });
                ([at + p(), at + p(), at + p()], i)
            })
            .collect();
        let packets: Vec<Triangle4> = tris.chunks(TRIANGLE4_LANES).map(Triangle4::pack).collect();
        let m = SmallMesh::new(&packets).unwrap();
        check_groups(&m, &tris);
        assert!(m.groups.iter().all(|g| g.hi[0] - g.lo[0] < 1.0));
        assert!(m.groups.len() >= 48 / GROUP_MAX);
    }

    /// The twelve triangles of the axis-aligned box from `lo` to `hi`, ids from `first`
    /// (the conformance tests' unit cube, moved and scaled).
    fn cube(lo: Vec3, hi: Vec3, first: u32) -> Vec<([Vec3; 3], u32)> {
        let place = |v: Vec3| lo + v * 2.0 * (hi - lo);
        crate::accel::conformance::cube_lattice(1)
            .iter()
            .zip(first..)
            .map(|(t, id)| (t.p.map(place), id))
            .collect()
    }

    #[test]
    fn a_rooms_walls_stay_apart_and_a_box_in_it_merges() {
        // A room's five walls (no front) and a small closed box in the room: the walls'
        // flat boxes stay one group each (merged, their box would hold the room), the small
        // box's pieces merge back into one (each piece's box is nearly the whole small box).
        let mut tris = cube(Vec3::splat(-1.0), Vec3::splat(1.0), 0);
        tris.retain(|(p, _)| !p.iter().all(|v| v.z == 1.0));
        let walls = tris.len();
        tris.extend(cube(Vec3::splat(-0.3), Vec3::splat(0.1), 100));
        let packets: Vec<Triangle4> = tris.chunks(TRIANGLE4_LANES).map(Triangle4::pack).collect();
        let m = SmallMesh::new(&packets).unwrap();
        check_groups(&m, &tris);
        let flat = m
            .groups
            .iter()
            .filter(|g| (0..3).any(|a| g.lo[a] == g.hi[a]));
        assert_eq!(flat.count(), walls / 2, "one group per wall");
        let inside = |g: &&MeshGroup| (0..3).all(|a| g.lo[a] >= -0.3 && g.hi[a] <= 0.1);
        let small = m.groups.iter().filter(inside).count();
        assert_eq!(small, 1, "the small box's twelve triangles in one group");
        assert_eq!(m.groups.len(), walls / 2 + 1);
    }
}
