//! Where a render runs, for the command line's `--device` and Python's `device=`: the adapter
//! each choice asks for, and `auto`'s fallback to the CPU with its reason.

use crate::adapter::{AdapterPolicy, Gpu};
use crate::error::{GpuError, Result};
use crate::render::GpuStats;
use crate::scene::SceneData;
use penumbra::film::Image;
use penumbra::{RenderOptions, Scene};

/// Where a render runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Device {
    /// The CPU renderer (every feature).
    #[default]
    Cpu,
    /// The GPU backend: a hardware adapter if there is one, else a CPU Vulkan adapter
    /// (lavapipe); what the GPU lacks is an error.
    Gpu,
    /// A hardware GPU where the scene allows it, else the CPU.
    Auto,
}

impl Device {
    /// The names `--device` and `device=` take.
    pub const NAMES: [&'static str; 3] = ["cpu", "gpu", "auto"];

    /// The device named `name` (one of [`Device::NAMES`]).
    pub fn parse(name: &str) -> Option<Device> {
        match name {
            "cpu" => Some(Device::Cpu),
            "gpu" => Some(Device::Gpu),
            "auto" => Some(Device::Auto),
            _ => None,
        }
    }
}

/// A GPU render made ready: the device opened and the scene flattened.
pub struct GpuJob {
    gpu: Gpu,
    data: SceneData,
}

/// Where [`place`] put a render.
pub enum Placement {
    /// On the CPU; under `auto`, with the reason the GPU could not take it.
    Cpu {
        /// Why `auto` fell back, if it did.
        fallback: Option<String>,
    },
    /// On the GPU (boxed: a job holds the whole flattened scene's arrays and the device).
    Gpu(Box<GpuJob>),
}

/// Places a render of `scene` on `device`: with `gpu`, whatever the GPU cannot do is an error
/// (`cpu_only` names the options given that only the CPU renderer has, as the caller spells
/// them); with `auto`, the CPU and the reason. The scene is checked before a device is opened.
pub fn place(device: Device, scene: &Scene, cpu_only: &[&str]) -> Result<Placement> {
    let policy = match device {
        Device::Cpu => return Ok(Placement::Cpu { fallback: None }),
        Device::Gpu => AdapterPolicy::AnyPreferHardware,
        Device::Auto => AdapterPolicy::HardwareOnly,
    };
    let job = || -> Result<GpuJob> {
        if let Some(option) = cpu_only.first() {
            return Err(GpuError::Unsupported(format!("{option} (a CPU option)")));
        }
        let data = crate::render::prepare(scene)?;
        let gpu = Gpu::open(policy)?;
        Ok(GpuJob { gpu, data })
    };
    match (job(), device) {
        (Ok(job), _) => Ok(Placement::Gpu(Box::new(job))),
        (Err(e), Device::Auto) => Ok(Placement::Cpu {
            fallback: Some(e.to_string()),
        }),
        (Err(e), _) => Err(e),
    }
}

impl GpuJob {
    /// The adapter's name.
    pub fn adapter(&self) -> &str {
        &self.gpu.adapter.name
    }

    /// Renders the job ([`crate::render::render`]): `progress(done, total)` after each
    /// dispatch, in samples per pixel.
    pub fn render(
        self,
        scene: &Scene,
        options: &RenderOptions,
        progress: &dyn Fn(u32, u32),
    ) -> Result<(Image, GpuStats)> {
        crate::render::render(&self.gpu, scene, self.data, options, progress)
    }
}
