//! Adapters and devices: which GPUs wgpu sees, choosing one (`PENUMBRA_ADAPTER`), and a device
//! with the adapter's real limits whose errors come back as values, never as panics.

use crate::error::{GpuError, Result};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The environment variable that picks an adapter by a substring of its name (any case).
pub const ADAPTER_ENV: &str = "PENUMBRA_ADAPTER";

/// How long one submission may run before the render gives up (a hung kernel must not hang
/// the program).
pub const SUBMISSION_TIMEOUT: Duration = Duration::from_secs(300);

/// What `penumbra info --adapters` shows of an adapter.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AdapterSummary {
    /// The adapter's name (e.g. "NVIDIA H100", "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub name: String,
    /// Vulkan, Metal, DX12.
    pub backend: String,
    /// Discrete, integrated, virtual, CPU or other.
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
    /// A CPU implementation (lavapipe, WARP): `auto` never takes one unless named.
    pub is_cpu: bool,
    /// The largest storage buffer binding it allows, in bytes.
    pub max_storage_binding: u64,
}

impl AdapterSummary {
    fn of(adapter: &wgpu::Adapter) -> Self {
        let info = adapter.get_info();
        let driver = [info.driver.as_str(), info.driver_info.as_str()]
            .iter()
            .filter(|s| !s.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" ");
        AdapterSummary {
            name: info.name,
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver,
            is_cpu: info.device_type == wgpu::DeviceType::Cpu,
            max_storage_binding: adapter.limits().max_storage_buffer_binding_size,
        }
    }
}

impl std::fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}, {}{}; driver {}; storage binding up to {} MiB)",
            self.name,
            self.backend,
            self.device_type,
            if self.is_cpu { ", CPU adapter" } else { "" },
            if self.driver.is_empty() {
                "unknown"
            } else {
                &self.driver
            },
            self.max_storage_binding >> 20
        )
    }
}

/// Which adapters a device request accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterPolicy {
    /// `--device gpu`: a hardware adapter if there is one, else a CPU adapter (lavapipe).
    AnyPreferHardware,
    /// `--device auto`: hardware adapters only, unless `PENUMBRA_ADAPTER` names a CPU one.
    HardwareOnly,
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

fn adapters(instance: &wgpu::Instance) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
}

/// Every adapter wgpu finds (none without a Vulkan loader, Metal or DX12: not an error).
pub fn list_adapters() -> Vec<AdapterSummary> {
    adapters(&instance())
        .iter()
        .map(AdapterSummary::of)
        .collect()
}

/// The index in `found` of the adapter that `policy` and the name filter `wanted`
/// (`PENUMBRA_ADAPTER`'s value) choose: the first match by name if a name is given, else the
/// first hardware adapter, else (`AnyPreferHardware`) the first CPU adapter.
pub fn choose_adapter(
    found: &[AdapterSummary],
    policy: AdapterPolicy,
    wanted: Option<&str>,
) -> Result<usize> {
    let names = || {
        if found.is_empty() {
            "none found (is a Vulkan driver installed? scripts/install-vulkan.sh)".to_string()
        } else {
            let n: Vec<&str> = found.iter().map(|a| a.name.as_str()).collect();
            format!("found {}", n.join(", "))
        }
    };
    if let Some(w) = wanted.filter(|w| !w.is_empty()) {
        let w = w.to_lowercase();
        return found
            .iter()
            .position(|a| a.name.to_lowercase().contains(&w))
            .ok_or_else(|| {
                GpuError::NoAdapter(format!("{ADAPTER_ENV}={w} matches no adapter; {}", names()))
            });
    }
    if let Some(i) = found.iter().position(|a| !a.is_cpu) {
        return Ok(i);
    }
    match policy {
        AdapterPolicy::AnyPreferHardware => found
            .iter()
            .position(|a| a.is_cpu)
            .ok_or_else(|| GpuError::NoAdapter(names())),
        AdapterPolicy::HardwareOnly => Err(GpuError::NoAdapter(format!(
            "no hardware adapter ({}); `auto` takes a CPU adapter only when {ADAPTER_ENV} names it",
            names()
        ))),
    }
}

/// An open device with its queue, the adapter it came from and its limits.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter.
    pub adapter: AdapterSummary,
    /// Why the device was lost or what error escaped every scope, if either happened.
    fault: Arc<Mutex<Option<String>>>,
    /// The render kernels compiled so far, by label: a device compiles each once, however
    /// many renders it runs (a CPU Vulkan driver takes seconds per kernel), and renders
    /// asking for one while it compiles wait for it rather than compile it again.
    kernels: Mutex<HashMap<(&'static str, bool), KernelSlot>>,
}

/// A compiled render kernel and the layout of its bind group.
pub type Kernel = (wgpu::ComputePipeline, wgpu::BindGroupLayout);

/// A kernel of [`Gpu::kernel`]'s cache: locked while it compiles.
type KernelSlot = Arc<Mutex<Option<Kernel>>>;

/// The error for an image some of whose paths the adapter's compiler cut short.
pub fn loops_cut(adapter: &str) -> GpuError {
    GpuError::Device {
        during: "rendering",
        message: format!(
            "{adapter} ended some kernel threads' loops after 65535 iterations in all (Mesa \
             llvmpipe's limit), so some paths were cut short and the image would be wrong: \
             render this scene on a hardware GPU or on the CPU (--device cpu)"
        ),
    }
}

impl Gpu {
    /// Opens a device on the adapter that `policy` and `PENUMBRA_ADAPTER` choose, with every
    /// limit the adapter has (wgpu's defaults would cap storage buffers at 128 MiB).
    pub fn open(policy: AdapterPolicy) -> Result<Gpu> {
        let instance = instance();
        let found = adapters(&instance);
        let summaries: Vec<AdapterSummary> = found.iter().map(AdapterSummary::of).collect();
        let wanted = std::env::var(ADAPTER_ENV).ok();
        let i = choose_adapter(&summaries, policy, wanted.as_deref())?;
        let adapter = &found[i];
        let summary = summaries[i].clone();
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("penumbra"),
            required_limits: adapter.limits(),
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&descriptor)).map_err(|e| {
                GpuError::NoDevice {
                    adapter: summary.name.clone(),
                    reason: e.to_string(),
                }
            })?;
        let fault = Arc::new(Mutex::new(None));
        let lost = fault.clone();
        device.set_device_lost_callback(move |reason, message| {
            if reason != wgpu::DeviceLostReason::Destroyed {
                *lost.lock().unwrap_or_else(|e| e.into_inner()) =
                    Some(format!("{reason:?}: {message}"));
            }
        });
        let uncaptured = fault.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            uncaptured
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .get_or_insert_with(|| e.to_string());
        }));
        Ok(Gpu {
            device,
            queue,
            adapter: summary,
            fault,
            kernels: Mutex::new(HashMap::new()),
        })
    }

    /// The kernel `label` for scenes with moving objects or without (`motion`, the
    /// `MOTION` constant of `kernels/motion.wgsl`), compiled by `compile` the first time this
    /// device asks for it.
    pub fn kernel(
        &self,
        label: &'static str,
        motion: bool,
        compile: impl FnOnce() -> Result<Kernel>,
    ) -> Result<Kernel> {
        let slot = self
            .kernels
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .entry((label, motion))
            .or_default()
            .clone();
        let mut slot = slot.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(k) = &*slot {
            return Ok(k.clone());
        }
        // A failed compile leaves the slot empty: the next render tries again.
        let k = compile()?;
        *slot = Some(k.clone());
        Ok(k)
    }

    /// The device's limits (the adapter's own).
    pub fn limits(&self) -> wgpu::Limits {
        self.device.limits()
    }

    /// Samples a kernel's thread may take in one dispatch: one on a CPU adapter, whose
    /// compiler (Mesa's llvmpipe, under lavapipe) ends every loop of a thread once its loops
    /// have run 65535 iterations in all, silently cutting the paths after that; as many as
    /// the dispatch's budget allows elsewhere.
    pub fn samples_per_thread(&self) -> u32 {
        match self.adapter.is_cpu {
            true => 1,
            false => u32::MAX,
        }
    }

    /// The kernels' `GpuParams::loop_probe` on this adapter: on a CPU adapter they tell
    /// where the compiler's loop limit cut a thread's paths all the same (a single path too
    /// long for it), which [`loops_cut`] turns into an error.
    pub fn loop_probe(&self) -> u32 {
        match self.adapter.is_cpu {
            true => 2,
            false => 0,
        }
    }

    /// Runs `f` under validation and out-of-memory error scopes: an error wgpu reports there
    /// comes back as [`GpuError::Device`] naming `during`, as does a lost device.
    pub fn scoped<T>(&self, during: &'static str, f: impl FnOnce() -> T) -> Result<T> {
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        let errors = [
            pollster::block_on(validation.pop()),
            pollster::block_on(memory.pop()),
        ];
        if let Some(e) = errors.into_iter().flatten().next() {
            return Err(GpuError::Device {
                during,
                message: e.to_string(),
            });
        }
        self.check_fault()?;
        Ok(value)
    }

    /// Waits for the queue's work, at most [`SUBMISSION_TIMEOUT`].
    pub fn wait(&self, during: &'static str) -> Result<()> {
        let done = self.device.poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: Some(SUBMISSION_TIMEOUT),
        });
        self.check_fault()?;
        match done {
            Ok(_) => Ok(()),
            Err(wgpu::PollError::Timeout) => Err(GpuError::Timeout {
                during,
                seconds: SUBMISSION_TIMEOUT.as_secs(),
            }),
            Err(e) => Err(GpuError::Device {
                during,
                message: e.to_string(),
            }),
        }
    }

    /// Whether the device is still usable: not lost, and no error escaped every scope.
    pub fn is_healthy(&self) -> bool {
        self.check_fault().is_ok()
    }

    fn check_fault(&self) -> Result<()> {
        match self.fault.lock().unwrap_or_else(|e| e.into_inner()).clone() {
            Some(m) => Err(GpuError::Lost(m)),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn adapter(name: &str, is_cpu: bool) -> AdapterSummary {
        AdapterSummary {
            name: name.into(),
            backend: "Vulkan".into(),
            device_type: if is_cpu { "Cpu" } else { "DiscreteGpu" }.into(),
            driver: String::new(),
            is_cpu,
            max_storage_binding: 1 << 27,
        }
    }

    #[test]
    fn auto_never_takes_a_cpu_adapter_unless_named() {
        let lavapipe = [adapter("llvmpipe (LLVM 15)", true)];
        assert!(choose_adapter(&lavapipe, AdapterPolicy::HardwareOnly, None).is_err());
        assert_eq!(
            choose_adapter(&lavapipe, AdapterPolicy::HardwareOnly, Some("LLVMpipe")).unwrap(),
            0
        );
        assert_eq!(
            choose_adapter(&lavapipe, AdapterPolicy::AnyPreferHardware, None).unwrap(),
            0
        );
        let both = [adapter("llvmpipe", true), adapter("NVIDIA H100", false)];
        assert_eq!(
            choose_adapter(&both, AdapterPolicy::HardwareOnly, None).unwrap(),
            1
        );
        assert_eq!(
            choose_adapter(&both, AdapterPolicy::AnyPreferHardware, None).unwrap(),
            1
        );
    }

    #[test]
    fn a_name_that_matches_nothing_is_an_error_listing_the_adapters() {
        let found = [adapter("llvmpipe", true)];
        let e = choose_adapter(&found, AdapterPolicy::AnyPreferHardware, Some("radeon"));
        let message = e.unwrap_err().to_string();
        assert!(
            message.contains("radeon") && message.contains("llvmpipe"),
            "{message}"
        );
        let none = choose_adapter(&[], AdapterPolicy::AnyPreferHardware, None).unwrap_err();
        assert!(none.to_string().contains("install-vulkan"), "{none}");
    }
}
