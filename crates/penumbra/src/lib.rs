//! penumbra: a ray tracer for the `.test` scenes of the CSE167 and CSE168 courses.
//!
//! The library holds everything a renderer needs and nothing of a program: no printing, no
//! process exit. It parses scenes (`.test`, OBJ, PLY) into an immutable [`Scene`], traces rays
//! through SIMD acceleration structures, runs the courses' integrators (the recursive ray
//! tracer, analytic and Monte Carlo direct lighting, a path tracer in wavefronts) with Cook's
//! distributed effects, and renders in parallel tiles and passes to the same image bit for bit
//! for any thread count. `docs/ARCHITECTURE.md` describes the data flow and each module in
//! detail.
//!
//! Entry points:
//!
//! - Scenes: [`format::test_scene::load`] (a `.test` file) or [`scene::SceneBuilder`] (in
//!   code), each giving a [`Scene`]; [`render::render`] turns a scene and [`RenderOptions`]
//!   into an [`Image`], which [`film::OutputFile`] writes as PNG or EXR.
//! - Ray queries on one mesh: [`geometry::MeshAccel`] built over a [`geometry::TriangleMesh`],
//!   and [`query`] to answer batches of rays in parallel (as `penumbra trace` and the Python
//!   `TriangleMesh` do).
//!
//! Modules:
//!
//! - [`math`]: vectors, rays, boxes, transforms, motion, sixteen-lane arithmetic.
//! - [`geometry`]: spheres, triangles and meshes, their ray tests, the mesh BVH's batch queries
//!   and ray streams.
//! - [`accel`]: acceleration structures: the 8-wide BVH, and a kd-tree, a BSP tree with
//!   arbitrary planes, a uniform grid, an octree and brute force for study.
//! - [`simd`]: CPU detection, `PENUMBRA_SIMD` and run-time dispatch of the SIMD levels.
//! - [`fast_paths`]: which query takes which fast path, and the limits that decide it.
//! - [`query`]: batch ray queries on a mesh, in parallel chunks.
//! - [`camera`]: pinhole and thin-lens cameras.
//! - [`material`]: the course's material state, Phong and GGX BRDFs, dielectrics.
//! - [`light`]: point, directional and quad lights; area emitters and their sampling.
//! - [`integrator`]: light transport: Whitted, analytic and Monte Carlo direct lighting, the
//!   path tracer.
//! - [`scene`]: the built scene, its builder and render settings, batch intersection.
//! - [`format`]: the `.test`, OBJ and PLY parsers.
//! - [`sampling`]: random numbers, stratified and Sobol samplers, pixel filters, warps.
//! - [`render`]: tiles, passes, the accumulator, checkpoints and time limits.
//! - [`film`]: images and their PNG and EXR output, named-channel EXR files.
//! - [`denoise`]: Intel Open Image Denoise 2, loaded at run time.
//! - [`texture`]: image textures with MIP pyramids, a checkerboard, ray-cone footprints.
//! - [`error`]: the library's error type.
#![warn(missing_docs)]
// `!(x > 0.0)` is how we reject NaN along with the out-of-range values: keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accel;
pub mod aov;
pub mod camera;
pub mod denoise;
pub mod error;
pub mod fast_paths;
pub mod film;
pub mod format;
pub mod geometry;
mod huge_pages;
pub mod integrator;
pub mod light;
pub mod material;
pub mod math;
pub mod query;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod simd;
#[doc(hidden)]
pub mod test_support;
pub mod texture;

pub use error::{Error, Result};
pub use film::Image;
pub use render::{render, RenderOptions, RenderStats};
pub use scene::Scene;
