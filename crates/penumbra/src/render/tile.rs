//! One tile, one pass: the work unit shared by the local renderer, checkpointed renders and
//! distributed tasks.

use super::accum::TileSums;
use super::Tile;
use crate::integrator::{Integrator, TraceContext};
use crate::sampling::{integrator_rng, pixel_sample};
use crate::scene::Scene;
use std::ops::Range;

/// Renders samples `samples` (of `spp`) of every pixel of `tile`.
///
/// A sample depends only on (scene, pixel, sample index, spp, seed): with one sample per pixel
/// it goes through the pixel centre, as the course grader expects; otherwise it is placed by
/// [`pixel_sample`].
pub fn render_tile(
    scene: &Scene,
    integrator: &Integrator,
    tile: Tile,
    samples: Range<u32>,
    spp: u32,
    seed: u64,
) -> TileSums {
    let w = scene.settings.width as u64;
    let mut ctx = TraceContext::new(scene);
    let mut sums = Vec::with_capacity(((tile.x1 - tile.x0) * (tile.y1 - tile.y0)) as usize);
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            let pixel = y as u64 * w + x as u64;
            let mut sum = [0.0f64; 3];
            for s in samples.clone() {
                let offset = pixel_sample(pixel, s, spp, seed);
                ctx.rng = integrator_rng(pixel, s, seed);
                let ray = scene.camera.ray(x as f32 + offset.x, y as f32 + offset.y);
                let l = integrator.radiance(scene, &ray, &mut ctx);
                sum[0] += l.x as f64;
                sum[1] += l.y as f64;
                sum[2] += l.z as f64;
            }
            sums.push(sum);
        }
    }
    TileSums {
        tile,
        sums,
        rays: ctx.rays,
    }
}
