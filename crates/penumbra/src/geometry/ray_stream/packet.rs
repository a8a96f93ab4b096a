//! A packet of a stream's rays against a group's triangles: the single-ray watertight test
//! ([`crate::geometry::Triangle::intersect`]) on every lane, bit for bit, over the group's
//! vertices sheared once per packet.

use super::isa::StreamIsa;
use super::MAX_GROUP_VERTICES;
use crate::geometry::small_mesh::{MeshGroup, SmallMesh};
use crate::geometry::triangle::Axis;
use std::mem::MaybeUninit;

/// A register of rays of a stream: a packet.
pub(super) struct RayPacket<I: StreamIsa> {
    /// Origins, in the class's permuted axes.
    pub o: [I::F; 3],
    /// Shear constants: x and y subtract `s[0]`, `s[1]` times z; z scales by `s[2]`.
    pub s: [I::F; 3],
    /// Near ends of the rays' ranges.
    pub t_min: I::F,
}

/// The best hits of a packet's lanes.
pub(super) struct Best<I: StreamIsa> {
    pub t: I::F,
    pub v: I::F,
    pub w: I::F,
    pub det: I::F,
    pub id: I::I,
}

impl<I: StreamIsa> RayPacket<I> {
    /// Vertex `j` of `mesh` relative to each ray's origin, sheared so the ray runs along +z.
    #[inline(always)]
    unsafe fn shear(&self, mesh: &SmallMesh, [kx, ky, kz]: [Axis; 3], j: usize) -> [I::F; 3] {
        // `j` is below the vertex count, and axes are `Axis` (below 3).
        let at = |axis: Axis| I::splat(*mesh.v.get_unchecked(axis.index()).get_unchecked(j));
        let (px, py, pz) = (at(kx), at(ky), at(kz));
        let az = I::sub(pz, self.o[2]);
        let x = I::sub(I::sub(px, self.o[0]), I::mul(self.s[0], az));
        let y = I::sub(I::sub(py, self.o[1]), I::mul(self.s[1], az));
        [x, y, I::mul(self.s[2], az)]
    }

    /// Tests the `lanes` against `g`'s triangles in order, lowering `best` to nearer hits
    /// (with `any`, ending once every lane has one); returns the lanes it changed.
    #[inline(always)]
    pub(super) unsafe fn test_group(
        &self,
        mesh: &SmallMesh,
        g: &MeshGroup,
        axes: [Axis; 3],
        lanes: I::M,
        any: bool,
        best: &mut Best<I>,
    ) -> I::M {
        let mut sheared = [MaybeUninit::<[I::F; 3]>::uninit(); MAX_GROUP_VERTICES];
        let first = g.first_vertex as usize;
        // A group has at most `MAX_GROUP_VERTICES` vertices, within the mesh's (both checked
        // by `SmallMesh`); its triangles index only those, whose slots are written here.
        for (k, slot) in sheared
            .iter_mut()
            .enumerate()
            .take(g.end_vertex as usize - first)
        {
            slot.write(self.shear(mesh, axes, first + k));
        }
        let vertex = |i: u8| sheared.get_unchecked(i as usize - first).assume_init_ref();
        let mut found = I::first(0);
        let all = I::bits(lanes);
        let tris = mesh
            .tris
            .get_unchecked(g.first_tri as usize..g.end_tri as usize);
        for &(corners, id) in tris {
            let [ax, ay, az] = *vertex(corners[0]);
            let [bx, by, bz] = *vertex(corners[1]);
            let [cx, cy, cz] = *vertex(corners[2]);
            let mut u = I::sub(I::mul(cx, by), I::mul(cy, bx));
            let mut v = I::sub(I::mul(ax, cy), I::mul(ay, cx));
            let mut w = I::sub(I::mul(bx, ay), I::mul(by, ax));
            let (mut inside, on_edge) = edge_signs::<I>(u, v, w);
            // Rare (a ray through an edge or vertex in f32): the exact redo of the
            // single-ray test.
            if I::bits(I::and(on_edge, lanes)) != 0 {
                [u, v, w] = I::redo_zero_edges([u, v, w], [ax, ay, bx, by, cx, cy]);
                inside = edge_signs::<I>(u, v, w).0;
            }
            let det = I::add(I::add(u, v), w);
            let t_scaled = I::add(I::add(I::mul(u, az), I::mul(v, bz)), I::mul(w, cz));
            let t = I::div(t_scaled, det);
            // Strictly nearer than the best so far: the first of equal hits stays.
            let hit = I::and(I::and(inside, lanes), I::gt(t, self.t_min));
            let hit = I::and(hit, I::lt(t, best.t));
            best.t = I::select(hit, t, best.t);
            best.v = I::select(hit, v, best.v);
            best.w = I::select(hit, w, best.w);
            best.det = I::select(hit, det, best.det);
            best.id = I::select_i(hit, I::splat_i(id as i32), best.id);
            found = I::or(found, hit);
            if any && I::bits(found) == all {
                break;
            }
        }
        found
    }
}

/// Lanes where u, v and w share a sign, a zero counting as either, and of those the lanes
/// where one of them is zero (on an edge or vertex, in f32): then the smallest (all >= 0) or
/// the largest (all <= 0) is that zero.
#[inline(always)]
unsafe fn edge_signs<I: StreamIsa>(u: I::F, v: I::F, w: I::F) -> (I::M, I::M) {
    let zero = I::splat(0.0);
    let min = I::min(I::min(u, v), w);
    let max = I::max(I::max(u, v), w);
    let above = I::ge(min, zero);
    let below = I::le(max, zero);
    let on_edge = I::or(
        I::and(above, I::eq(min, zero)),
        I::and(below, I::eq(max, zero)),
    );
    (I::or(above, below), on_edge)
}
