//! Texture lookups on the device one at a time (`kernels/texture_probe.wgsl`), for the tests
//! that compare the kernels' lookups with the CPU's `Texture::eval` directly.

use crate::adapter::Gpu;
use crate::error::Result;
use crate::textures::Texturing;
use crate::trace::entry;
use crate::upload;
use bytemuck::{Pod, Zeroable};

/// One lookup: texture `texture` at `uv` over a footprint `log2_width` wide (log2 of its
/// width in uv, as `Footprint::log2_uv_width`; [`POINT`] for level 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureProbe {
    /// Texture coordinates.
    pub uv: [f32; 2],
    /// The footprint's log2 width in uv units.
    pub log2_width: f32,
    /// Index of the texture in the scene.
    pub texture: u32,
}

/// The kernels' point footprint (`FOOTPRINT_POINT`): every texture reads level 0.
pub const POINT: f32 = -1e30;

const WORKGROUP: u32 = 64;

/// The linear RGBA of each lookup of `probes` in `texturing`'s textures (at most
/// `max_compute_workgroups_per_dimension` x 64 lookups).
pub fn probe(gpu: &Gpu, texturing: &Texturing, probes: &[TextureProbe]) -> Result<Vec<[f32; 4]>> {
    let source = format!(
        "{}\n{}",
        include_str!("kernels/textures.wgsl"),
        include_str!("kernels/texture_probe.wgsl")
    );
    let pipeline = upload::pipeline(gpu, "texture probe", &source, "probe", None, false)?;
    let words = upload::storage(gpu, "textures", bytemuck::cast_slice(&texturing.words))?;
    let texels = upload::storage(
        gpu,
        "texture texels",
        bytemuck::cast_slice(&texturing.texels),
    )?;
    let input = upload::storage(gpu, "probes", bytemuck::cast_slice(probes))?;
    let out_bytes = (probes.len() * 16) as u64;
    let output = upload::output(gpu, "probed texels", out_bytes)?;
    gpu.scoped("probing textures", || {
        let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("texture probe"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                entry(2, &input),
                entry(3, &output),
                entry(10, &words),
                entry(11, &texels),
            ],
        });
        let groups = ((probes.len() as u32).div_ceil(WORKGROUP), 1);
        upload::dispatch(gpu, &pipeline, &bind, groups);
    })?;
    gpu.wait("probing textures")?;
    let bytes = upload::read_back(gpu, &output, out_bytes)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}
