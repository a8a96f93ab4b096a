//! Batch nearest-hit queries on the device (`kernels/trace.wgsl`): the conformance tests
//! check the GPU tree against the CPU's `Scene::intersect`, and `penumbra bench --device gpu`
//! times them.

use crate::adapter::Gpu;
use crate::error::Result;
use crate::layout::{GpuHit, GpuRay};
use crate::upload::{self, DeviceScene};
use wgpu::util::DeviceExt;

const WORKGROUP: u32 = 64;

/// A compiled query kernel for one scene.
pub struct Tracer<'a> {
    gpu: &'a Gpu,
    scene: &'a DeviceScene,
    pipeline: wgpu::ComputePipeline,
}

impl<'a> Tracer<'a> {
    /// Compiles the query kernel.
    pub fn new(gpu: &'a Gpu, scene: &'a DeviceScene) -> Result<Self> {
        let pipeline = upload::pipeline(
            gpu,
            "trace",
            include_str!("kernels/trace.wgsl"),
            "trace",
            None,
            !scene.data.motions.is_empty(),
        )?;
        Ok(Tracer {
            gpu,
            scene,
            pipeline,
        })
    }

    /// The largest batch one dispatch takes (the workgroup count and binding limits).
    pub fn max_batch(&self) -> usize {
        let l = self.gpu.limits();
        let by_groups = l.max_compute_workgroups_per_dimension as u64 * WORKGROUP as u64;
        let by_binding = l.max_storage_buffer_binding_size / 32;
        by_groups.min(by_binding) as usize
    }

    /// The nearest hit of every ray (prim [`crate::layout::NONE`] for a miss), in batches
    /// that fit the adapter, at time 0 (moving objects where they are then).
    pub fn trace(&self, rays: &[GpuRay]) -> Result<Vec<GpuHit>> {
        self.trace_at(rays, 0.0)
    }

    /// [`Tracer::trace`] of rays cast at `time`.
    pub fn trace_at(&self, rays: &[GpuRay], time: f32) -> Result<Vec<GpuHit>> {
        let mut out = Vec::with_capacity(rays.len());
        for chunk in rays.chunks(self.max_batch().max(1)) {
            out.extend(self.trace_batch(chunk, time)?);
        }
        Ok(out)
    }

    fn trace_batch(&self, rays: &[GpuRay], time: f32) -> Result<Vec<GpuHit>> {
        let gpu = self.gpu;
        let ray_buf = upload::storage(gpu, "rays", bytemuck::cast_slice(rays))?;
        let query = gpu.scoped("uploading the rays", || {
            gpu.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("ray time"),
                    contents: bytemuck::cast_slice(&[time, 0.0, 0.0, 0.0]),
                    usage: wgpu::BufferUsages::UNIFORM,
                })
        })?;
        let hit_bytes = (rays.len() * std::mem::size_of::<GpuHit>()) as u64;
        let hits = upload::output(gpu, "hits", hit_bytes)?;
        gpu.scoped("tracing rays", || {
            let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("trace"),
                layout: &self.pipeline.get_bind_group_layout(0),
                entries: &[
                    entry(0, &self.scene.nodes),
                    entry(1, &self.scene.prims),
                    entry(2, &ray_buf),
                    entry(3, &hits),
                    entry(4, &query),
                    entry(12, &self.scene.motions),
                ],
            });
            let groups = ((rays.len() as u32).div_ceil(WORKGROUP), 1);
            upload::dispatch(gpu, &self.pipeline, &bind, groups);
        })?;
        gpu.wait("tracing rays")?;
        let bytes = upload::read_back(gpu, &hits, hit_bytes)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}

/// A bind group entry for the whole of `buffer`.
pub fn entry(binding: u32, buffer: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: buffer.as_entire_binding(),
    }
}
