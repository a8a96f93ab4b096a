//! AOVs on the GPU: the features kernel (`kernels/features.wgsl`) run on the beauty's camera
//! samples, the render kernel's squares of its samples (for the variance), both read back and
//! resolved by the CPU's own `AovImage::resolve`, the first hits' primitives mapped to the CPU
//! scene's ids. A render without AOVs binds two 16-byte stand-ins and runs nothing more.

use crate::adapter::Gpu;
use crate::error::Result;
use crate::layout::{prim_kind, NONE};
use crate::scene::SceneData;
use crate::upload;
use penumbra::aov::sums::NO_ID;
use penumbra::aov::{AovImage, AovSet, AovSums, PixelSums};
use penumbra::film::Image;

/// The f32 values of a pixel's feature sums (four vec4s; `features.wgsl`).
pub(crate) const FEATURE_FLOATS: usize = 16;

/// The buffers the AOVs are summed in (bindings 13 and 14 of every render kernel).
pub struct AovBuffers {
    /// The AOVs asked for.
    pub set: AovSet,
    /// The squares of each pixel's weighted samples (a vec4 a pixel).
    pub squares: wgpu::Buffer,
    /// The feature sums (`FEATURE_FLOATS` a pixel).
    pub features: wgpu::Buffer,
}

impl AovBuffers {
    /// Zeroed buffers for `set` over `pixels` pixels (stand-ins for an empty set).
    pub fn new(gpu: &Gpu, set: AovSet, pixels: u64) -> Result<AovBuffers> {
        let n = if set.is_empty() { 0 } else { pixels };
        Ok(AovBuffers {
            set,
            squares: upload::output(gpu, "the AOVs' squares", n * 16)?,
            features: upload::output(gpu, "the AOVs' features", n * FEATURE_FLOATS as u64 * 4)?,
        })
    }

    /// Whether any AOV is asked for (the features kernel then runs).
    pub fn wanted(&self) -> bool {
        !self.set.is_empty()
    }

    /// The beauty `beauty` (the mean of the weighted sums `sums`) with the AOVs read back
    /// after `counts` samples of each pixel.
    pub fn resolve(
        &self,
        gpu: &Gpu,
        data: &SceneData,
        beauty: Image,
        sums: &[[f64; 3]],
        counts: &[u32],
    ) -> Result<AovImage> {
        if !self.wanted() {
            return Ok(AovImage {
                beauty,
                planes: Vec::new(),
            });
        }
        let pixels = sums.len();
        let read = |buffer: &wgpu::Buffer, floats: usize| -> Result<Vec<f32>> {
            let bytes = upload::read_back(gpu, buffer, (pixels * floats * 4) as u64)?;
            Ok(bytemuck::pod_collect_to_vec(&bytes))
        };
        let squares = read(&self.squares, 4)?;
        let features = read(&self.features, FEATURE_FLOATS)?;
        if features.chunks_exact(FEATURE_FLOATS).any(|f| f[14] != 0.0) {
            return Err(crate::adapter::loops_cut(&gpu.adapter.name));
        }
        let mut aov = AovSums::new(self.set, pixels, true);
        for p in 0..pixels {
            let f = &features[p * FEATURE_FLOATS..(p + 1) * FEATURE_FLOATS];
            let d = |i: usize| f[i] as f64;
            aov.add_pixel_sums(
                p,
                &PixelSums {
                    albedo: [d(0), d(1), d(2)],
                    hit_weight: d(3),
                    normal: [d(4), d(5), d(6)],
                    position: [d(8), d(9), d(10)],
                    depth: d(11),
                    squares: [0, 1, 2].map(|c| squares[4 * p + c] as f64),
                    ids: cpu_ids(data, f[12].to_bits(), f[13].to_bits()),
                },
            );
        }
        let counts: Vec<u32> = counts.iter().map(|&n| n.max(1)).collect();
        Ok(AovImage::resolve(beauty, sums, &aov, &counts))
    }
}

/// The CPU scene's (object, material, primitive) of a first hit on record `prim` (leaf order)
/// with part `part` ([`NO_ID`] for a miss): a shape's primitive is its part, a parallelogram
/// light has no material (as the CPU's `Scene::surface` says).
fn cpu_ids(data: &SceneData, prim: u32, part: u32) -> [u32; 3] {
    let Some(record) = data.prims.get(prim as usize).filter(|_| prim != NONE) else {
        return NO_ID;
    };
    let (object, index) = data.origin[prim as usize];
    let kind = record.shape_kind();
    let primitive = match kind >= prim_kind::CYLINDER {
        true => part,
        false => index,
    };
    let material = match kind == prim_kind::PARALLELOGRAM {
        true => u32::MAX,
        false => record.material,
    };
    [object, material, primitive]
}
