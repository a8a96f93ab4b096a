//! Where a render runs, for the command line's `--device` and Python's `device=`: the adapter
//! each choice asks for, and `auto`'s fallback to the CPU with its reason.

use crate::adapter::{AdapterPolicy, Gpu, ADAPTER_ENV};
use crate::error::{GpuError, Result};
use crate::render::{Checkpointing, GpuRendered, StopWhen};
use crate::scene::SceneData;
use penumbra::{RenderOptions, Scene};
use std::sync::{Arc, Mutex};

/// The devices this process has opened, by the policy and `PENUMBRA_ADAPTER` they were opened
/// under: later renders reuse one while it is healthy, and with it the kernels it compiled
/// (seconds each on a CPU Vulkan driver), as a Python session rendering again and again does.
static OPENED: Mutex<Vec<Opened>> = Mutex::new(Vec::new());

/// A device [`OPENED`] keeps: the policy and the `PENUMBRA_ADAPTER` it was opened under.
type Opened = (AdapterPolicy, Option<String>, Arc<Gpu>);

/// A device for `policy`: one this process opened before, if it is still healthy, else a
/// new one.
fn shared_device(policy: AdapterPolicy) -> Result<Arc<Gpu>> {
    let wanted = std::env::var(ADAPTER_ENV).ok();
    let mut opened = OPENED.lock().unwrap_or_else(|e| e.into_inner());
    opened.retain(|(_, _, gpu)| gpu.is_healthy());
    if let Some((_, _, gpu)) = opened.iter().find(|(p, w, _)| *p == policy && *w == wanted) {
        return Ok(gpu.clone());
    }
    let gpu = Arc::new(Gpu::open(policy)?);
    opened.push((policy, wanted, gpu.clone()));
    Ok(gpu)
}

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
    gpu: Arc<Gpu>,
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
        let gpu = shared_device(policy)?;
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

    /// The device it renders on (shared with the process's other renders on it).
    pub fn device(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Renders the job ([`crate::render::render_checkpointed`]): `progress(done, total)`
    /// after each whole sample, in samples per pixel, stopped early where `stop` says, saving
    /// and resuming as `checkpoints` says.
    pub fn render(
        self,
        scene: &Scene,
        options: &RenderOptions,
        progress: &dyn Fn(u32, u32),
        stop: StopWhen,
        checkpoints: Checkpointing,
    ) -> Result<GpuRendered> {
        crate::render::render_checkpointed(
            &self.gpu,
            scene,
            self.data,
            options,
            progress,
            stop,
            checkpoints,
        )
    }
}
