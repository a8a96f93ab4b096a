//! A mesh's acceleration structure of any kind: the wide BVH with triangle packets, or one of
//! the generic structures over triangle bounds with the scalar watertight test.

use super::{BatchTraversal, Hit, MeshBvh, TriangleMesh, TriangleRay};
use crate::accel::{AccelKind, Accelerator};
use crate::math::{Aabb, Ray, Vec3};

/// The structure over one mesh's triangles.
#[derive(Clone, Debug)]
pub enum MeshAccel {
    /// Wide BVH with packed leaves (the fast path).
    Bvh(MeshBvh),
    /// Any other kind, over per-triangle bounds.
    Generic(Accelerator),
}

impl MeshAccel {
    /// Builds a structure of `kind` over `mesh`.
    pub fn build(mesh: &TriangleMesh, kind: AccelKind) -> MeshAccel {
        match kind {
            AccelKind::Bvh => MeshAccel::Bvh(MeshBvh::build(mesh)),
            AccelKind::BvhHigh => MeshAccel::Bvh(MeshBvh::build_high_quality(mesh)),
            other => {
                let bounds: Vec<Aabb> = (0..mesh.len() as u32)
                    .map(|i| mesh.triangle(i).bounds())
                    .collect();
                // Only the BSP uses the vertices (for its splitting planes).
                MeshAccel::Generic(if matches!(other, AccelKind::Bsp(_)) {
                    let triangles: Vec<[Vec3; 3]> =
                        (0..mesh.len() as u32).map(|i| mesh.triangle(i).p).collect();
                    Accelerator::build_triangles(other, &bounds, &triangles)
                } else {
                    Accelerator::build(other, &bounds)
                })
            }
        }
    }

    /// Heap bytes held by the structure (not the mesh).
    pub fn memory_bytes(&self) -> usize {
        match self {
            MeshAccel::Bvh(b) => b.memory_bytes(),
            MeshAccel::Generic(a) => a.memory_bytes(),
        }
    }

    /// Nearest hit, `prim` indexing the mesh's triangles.
    #[inline]
    pub fn intersect(&self, mesh: &TriangleMesh, ray: &Ray) -> Option<Hit> {
        match self {
            MeshAccel::Bvh(b) => b.intersect(ray),
            MeshAccel::Generic(a) => {
                let pre = TriangleRay::new(ray);
                a.closest(ray, |p, t_max| {
                    mesh.triangle(p)
                        .intersect(&pre, ray.t_min, t_max)
                        .map(|(t, u, v)| (t, (u, v)))
                })
                .map(|(prim, t, (u, v))| Hit { t, prim, u, v })
            }
        }
    }

    /// Nearest hits of many rays, `out(i, hit)` once per ray in no particular order; the same
    /// hits as [`MeshAccel::intersect`] ray by ray (the BVH interleaves them to hide memory
    /// latency).
    pub fn intersect_batch(
        &self,
        mesh: &TriangleMesh,
        rays: &[Ray],
        mode: BatchTraversal,
        out: &mut impl FnMut(usize, Option<Hit>),
    ) {
        match self {
            MeshAccel::Bvh(b) => b.intersect_batch(rays, mode, out),
            MeshAccel::Generic(_) => {
                for (i, r) in rays.iter().enumerate() {
                    out(i, self.intersect(mesh, r));
                }
            }
        }
    }

    /// Occlusion of many rays, `out(i, blocked)` once per ray in no particular order; the
    /// same answers as [`MeshAccel::occluded`] ray by ray.
    pub fn occluded_batch(
        &self,
        mesh: &TriangleMesh,
        rays: &[Ray],
        mode: BatchTraversal,
        out: &mut impl FnMut(usize, bool),
    ) {
        match self {
            MeshAccel::Bvh(b) => b.occluded_batch(rays, mode, out),
            MeshAccel::Generic(_) => {
                for (i, r) in rays.iter().enumerate() {
                    out(i, self.occluded(mesh, r));
                }
            }
        }
    }

    /// True when anything blocks the ray within its range.
    #[inline]
    pub fn occluded(&self, mesh: &TriangleMesh, ray: &Ray) -> bool {
        self.occluder(mesh, ray).is_some()
    }

    /// Some triangle that blocks the ray within its range (the first found).
    #[inline]
    pub fn occluder(&self, mesh: &TriangleMesh, ray: &Ray) -> Option<u32> {
        match self {
            MeshAccel::Bvh(b) => b.occluder(ray),
            MeshAccel::Generic(a) => {
                let pre = TriangleRay::new(ray);
                let mut found = None;
                a.any(ray, |p, t_max| {
                    let hit = mesh.triangle(p).intersect(&pre, ray.t_min, t_max).is_some();
                    if hit {
                        found = Some(p);
                    }
                    hit
                });
                found
            }
        }
    }
}
