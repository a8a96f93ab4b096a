//! penumbra: a ray tracer.
//!
//! The CSE167 recursive ray tracer (camera rays, spheres and triangles under transforms, the
//! OpenGL-style lighting model, shadows, mirror reflection), its `.test` scene format, and a
//! BVH. See `docs/ARCHITECTURE.md` for the shape of the code.
#![warn(missing_docs)]
// `!(x > 0.0)` is how we reject NaN along with the out-of-range values: keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accel;
pub mod camera;
pub mod error;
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
#[doc(hidden)]
pub mod test_support;

pub use error::{Error, Result};
pub use film::Image;
pub use render::{render, RenderOptions, RenderStats};
pub use scene::Scene;
