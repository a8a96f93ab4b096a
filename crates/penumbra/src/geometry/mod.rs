//! Geometric primitives and their ray intersection routines.
//!
//! Intersection is split in two steps, as in Embree: a routine returns only the parameter `t`
//! (and barycentrics for triangles); the surface point and normals are computed once, for the
//! nearest hit, by [`crate::scene::Scene::surface`].

mod batch_traversal;
mod cone;
mod cuboid;
mod cylinder;
mod disk;
mod mesh;
mod mesh_accel;
mod mesh_batch;
mod mesh_tangents;
mod partial_sphere;
mod polygon;
mod primitive;
pub mod procedural;
#[cfg(target_arch = "x86_64")]
mod ray_packet;
#[cfg(target_arch = "x86_64")]
mod ray_stream;
mod small_mesh;
mod sphere;
mod stream_counts;
mod triangle;
mod triangle4;

pub use batch_traversal::BatchTraversal;
pub use cone::Cone;
pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use disk::Disk;
pub use mesh::{MeshBvh, TriangleMesh};
pub use mesh_accel::MeshAccel;
pub use partial_sphere::PartialSphere;
pub use polygon::{Polygon, PolygonError, MAX_POLYGON_VERTICES};
pub use primitive::{Geom, LocalSurface, Primitive, PrimitiveSurface, MAX_PARTS};
pub use sphere::{Ellipsoid, Sphere};
pub use stream_counts::{reset_stream_counts, stream_counts, StreamCounts};
pub use triangle::{Triangle, TriangleRay};
pub use triangle4::Triangle4;

/// A primitive's position in the scene: which array and which element.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrimRef {
    /// Index into the scene's triangles.
    Triangle(u32),
    /// Index into the scene's spheres.
    Sphere(u32),
    /// Index into the scene's ellipsoids.
    Ellipsoid(u32),
}

/// The nearest hit found along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Index of the primitive in the scene's primitive list.
    pub prim: u32,
    /// Barycentric coordinate of vertex 1 (triangles; 0 otherwise).
    pub u: f32,
    /// Barycentric coordinate of vertex 2 (triangles; 0 otherwise).
    pub v: f32,
}
