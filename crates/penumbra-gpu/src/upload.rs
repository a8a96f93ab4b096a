//! Buffers on the device: the scene's arrays checked against the adapter's limits before
//! anything is allocated, and read-back of results.

use crate::adapter::Gpu;
use crate::error::{GpuError, Result};
use crate::scene::SceneData;
use wgpu::util::DeviceExt;

/// The scene's tree and primitives on the device, with the CPU-side arrays kept for the
/// path tracer's other buffers and for mapping hits back to the CPU scene.
pub struct DeviceScene {
    /// The flattened scene.
    pub data: SceneData,
    /// BVH nodes (binding 0 of every kernel).
    pub nodes: wgpu::Buffer,
    /// Primitives (binding 1).
    pub prims: wgpu::Buffer,
    /// Motions of moving primitives (binding 12).
    pub motions: wgpu::Buffer,
}

impl DeviceScene {
    /// Uploads `data`.
    pub fn new(gpu: &Gpu, data: SceneData) -> Result<DeviceScene> {
        let nodes = storage(gpu, "BVH nodes", bytemuck::cast_slice(&data.nodes))?;
        let prims = storage(gpu, "primitives", bytemuck::cast_slice(&data.prims))?;
        let motions = storage(gpu, "motions", bytemuck::cast_slice(&data.motions))?;
        Ok(DeviceScene {
            data,
            nodes,
            prims,
            motions,
        })
    }
}

/// Fails with [`GpuError::TooLarge`] where `bytes` exceed a storage binding or a buffer of
/// the adapter.
pub fn check_size(gpu: &Gpu, what: &'static str, bytes: u64) -> Result<()> {
    let limits = gpu.limits();
    let binding = limits.max_storage_buffer_binding_size;
    if bytes > binding {
        return Err(GpuError::TooLarge {
            what,
            needed: bytes,
            limit_name: "max_storage_buffer_binding_size",
            limit: binding,
        });
    }
    if bytes > limits.max_buffer_size {
        return Err(GpuError::TooLarge {
            what,
            needed: bytes,
            limit_name: "max_buffer_size",
            limit: limits.max_buffer_size,
        });
    }
    Ok(())
}

/// The smallest storage buffer made: a binding may not be empty, nor smaller than one element
/// of the array it holds (the largest kernel record, a motion, is 224 bytes).
const MIN_STORAGE: usize = 256;

/// A read-only storage buffer holding `bytes` (zero-padded to [`MIN_STORAGE`]).
pub fn storage(gpu: &Gpu, what: &'static str, bytes: &[u8]) -> Result<wgpu::Buffer> {
    check_size(gpu, what, bytes.len() as u64)?;
    let padded;
    let contents = if bytes.len() < MIN_STORAGE {
        padded = [bytes, &[0u8; MIN_STORAGE][bytes.len()..]].concat();
        &padded[..]
    } else {
        bytes
    };
    gpu.scoped("uploading the scene", || {
        gpu.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(what),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
    })
}

/// A zeroed read-write storage buffer of `bytes` that can be copied out (and into, to
/// resume a render).
pub fn output(gpu: &Gpu, what: &'static str, bytes: u64) -> Result<wgpu::Buffer> {
    check_size(gpu, what, bytes)?;
    gpu.scoped("allocating results", || {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(what),
            size: bytes.max(16),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    })
}

/// How long a mapping's callback may take to arrive once its copy is done.
const MAP_CALLBACK_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(10);

/// The first `bytes` of `buffer`, copied to the host.
pub fn read_back(gpu: &Gpu, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>> {
    let staging = gpu.scoped("reading results back", || {
        let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read-back"),
            size: bytes.max(16),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, bytes.max(16));
        gpu.queue.submit([encoder.finish()]);
        staging
    })?;
    let (tx, rx) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.wait("reading results back")?;
    // Another thread's poll on a shared device may be running the callback, or take it up
    // after this one's wait: poll until it comes.
    let deadline = std::time::Instant::now() + MAP_CALLBACK_TIMEOUT;
    let mapped = loop {
        match rx.recv_timeout(std::time::Duration::from_millis(2)) {
            Err(std::sync::mpsc::RecvTimeoutError::Timeout)
                if std::time::Instant::now() < deadline =>
            {
                let _ = gpu.device.poll(wgpu::PollType::Poll);
            }
            other => break other,
        }
    };
    match mapped {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            return Err(GpuError::Device {
                during: "reading results back",
                message: e.to_string(),
            })
        }
        Err(_) => {
            return Err(GpuError::Device {
                during: "reading results back",
                message: "the buffer was not mapped".into(),
            })
        }
    }
    let view = staging
        .slice(..)
        .get_mapped_range()
        .map_err(|e| GpuError::Device {
            during: "reading results back",
            message: e.to_string(),
        })?;
    let out = view[..bytes as usize].to_vec();
    drop(view);
    staging.unmap();
    Ok(out)
}

/// Records one dispatch of `pipeline` over `groups` workgroups (x, y) with `bind` as group
/// 0, and submits it.
pub fn dispatch(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    bind: &wgpu::BindGroup,
    groups: (u32, u32),
) {
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups.0, groups.1, 1);
    }
    gpu.queue.submit([encoder.finish()]);
}

/// A compute pipeline of `entry` in the kernel `source` (common.wgsl, motion.wgsl and
/// shapes.wgsl prepended), with the pipeline layout `layout` (`None`: the one wgpu derives
/// from the shader), for scenes with moving objects or without (`motion`: a pipeline
/// constant, so that a static scene's kernel has none of their code).
pub fn pipeline(
    gpu: &Gpu,
    label: &'static str,
    source: &str,
    entry: &str,
    layout: Option<&wgpu::PipelineLayout>,
    motion: bool,
) -> Result<wgpu::ComputePipeline> {
    let source = format!(
        "{}\n{}\n{}\n{}",
        include_str!("kernels/common.wgsl"),
        include_str!("kernels/motion.wgsl"),
        include_str!("kernels/shapes.wgsl"),
        source
    );
    let module = gpu.scoped("compiling the kernels", || {
        gpu.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.as_str().into()),
            })
    });
    // The validation error alone says only that the source did not parse: the compiler's own
    // messages, with their lines, say where.
    if let Err(e) = module {
        return Err(compile_errors(gpu, label, &source, e));
    }
    let module = module?;
    gpu.scoped("compiling the kernels", || {
        gpu.device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout,
                module: &module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &[("MOTION", motion as u32 as f64)],
                    ..Default::default()
                },
                cache: None,
            })
    })
}

/// `error` with the compiler's messages about kernel `label` of `source` (compiled again to
/// get them: a module that failed validation is an invalid handle), each with its line (in
/// `source`, common.wgsl first) and column.
fn compile_errors(gpu: &Gpu, label: &str, source: &str, error: GpuError) -> GpuError {
    let GpuError::Device { during, message } = error else {
        return error;
    };
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = gpu
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
    let _ = pollster::block_on(scope.pop());
    let info = pollster::block_on(module.get_compilation_info());
    let details: Vec<String> = info
        .messages
        .iter()
        .map(|m| match m.location {
            Some(l) => format!(
                "line {} column {}: {}",
                l.line_number,
                l.line_position,
                m.message.trim()
            ),
            None => m.message.trim().to_string(),
        })
        .collect();
    GpuError::Device {
        during,
        message: format!("{message}; {label} kernel: {}", details.join("; ")),
    }
}
