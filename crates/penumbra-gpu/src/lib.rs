//! penumbra's GPU backend (issue 31): the path tracer, the course's ray tracer, `direct` and
//! `analyticdirect` as WGSL compute kernels of our own, run through wgpu (Vulkan on Linux and
//! Windows, Metal on macOS, DX12 on Windows).
//!
//! The scene is built on the CPU as for the CPU renderer and flattened for the device
//! ([`scene::SceneData`]: one binary BVH over every primitive in world space, primitives in
//! traversal order); [`render::render`] runs the scene's integrator's kernel
//! ([`integrators`]) and reads the result back into the library's [`penumbra::film::Image`],
//! with the AOVs asked for beside it ([`aovs`]).
//! The images equal the CPU's in expectation, not bit for bit: the random numbers differ (the
//! ray tracer and `analyticdirect`, which draw none, agree to rounding at one sample per
//! pixel). wgpu loads Vulkan at run time, so building needs no GPU or driver; without one,
//! [`adapter::Gpu::open`] returns [`GpuError::NoAdapter`].

pub mod adapter;
pub mod adaptive;
pub mod aovs;
pub mod checkpoint;
pub mod device;
pub mod error;
pub mod integrators;
pub mod layout;
pub mod lights;
pub mod render;
pub mod scene;
pub mod session;
pub mod shapes;
pub mod test_support;
pub mod texture_probe;
pub mod textures;
pub mod trace;
pub mod upload;

pub use adapter::{list_adapters, AdapterPolicy, AdapterSummary, Gpu};
pub use checkpoint::GpuCheckpoint;
pub use device::{place, Device, GpuJob, Placement};
pub use error::{GpuError, Result};
pub use render::{
    prepare, render, render_checkpointed, render_until, Checkpointing, GpuRendered, GpuStats,
    StopWhen,
};
pub use session::{GpuProgressive, GpuScene};
