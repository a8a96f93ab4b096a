//! Camera samples: where a sample of a pixel looks from, and the sampler it goes on with.
//! [`CameraSamples`] makes sixteen of one pixel at once, bit for bit what `camera_ray` (the
//! definition, one at a time, which the tests hold them to) makes, in lane arithmetic ([`crate::math::lanes`]) compiled for the widest instruction set
//! present: made one at a time, the path tracer's camera rays took a tenth of the Mitsuba
//! box's time (two hashes, two generators' starts, a square root and two divisions each).

use crate::math::lanes::{F32s, Mask, Vec3s, F32S_LANES};
use crate::math::Ray;
use crate::sampling::{PixelSeeds, Sampler, SamplerLanes};
use crate::scene::Scene;

/// Up to sixteen samples of one pixel, made at once: lane `k` is what `camera_ray` gives
/// for sample `first + k` (see [`CameraSamples::make`]).
pub(super) struct CameraSamples {
    /// The samplers, past the camera's numbers.
    samplers: [Sampler; F32S_LANES],
    lanes: SamplerLanes,
    origin: Vec3s,
    dir: Vec3s,
    time: F32s,
    weight: F32s,
}

/// The lane indices, for [`SamplerLanes::load`].
const LANE_INDEX: [usize; F32S_LANES] = {
    let mut index = [0; F32S_LANES];
    let mut k = 0;
    while k < F32S_LANES {
        index[k] = k;
        k += 1;
    }
    index
};

impl Default for CameraSamples {
    fn default() -> Self {
        CameraSamples {
            samplers: std::array::from_fn(|_| Sampler::default()),
            lanes: SamplerLanes::default(),
            origin: Vec3s::default(),
            dir: Vec3s::default(),
            time: F32s::default(),
            weight: F32s::default(),
        }
    }
}

impl CameraSamples {
    /// Makes samples `first..first + n` (`n` at most sixteen) of pixel (x, y), whose
    /// sampler seeds are `seeds`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn make(
        &mut self,
        scene: &Scene,
        seeds: PixelSeeds,
        (x, y): (u32, u32),
        first: u32,
        n: usize,
        spp: u32,
    ) {
        debug_assert!(n <= F32S_LANES);
        crate::simd::dispatch!(self.make_in(scene, seeds, (x, y), first, n, spp))
    }

    /// [`CameraSamples::make`]: `camera_ray`'s steps on every lane, in its order.
    #[inline(always)]
    fn make_in(
        &mut self,
        scene: &Scene,
        seeds: PixelSeeds,
        (x, y): (u32, u32),
        first: u32,
        n: usize,
        spp: u32,
    ) {
        let kind = scene.settings.sampler;
        for (k, s) in self.samplers[..n].iter_mut().enumerate() {
            *s = Sampler::in_pixel(kind, seeds, first + k as u32);
        }
        let live = Mask::from_fn(|k| k < n);
        let lanes = &mut self.lanes;
        lanes.load(&self.samplers, &LANE_INDEX[..n]);
        let u = lanes.pixel(seeds, first, spp, live);
        let (offset, weight) = if spp <= 1 {
            ([F32s::splat(0.0); 2], F32s::splat(1.0))
        } else {
            scene.filter.sample_lanes(u)
        };
        let lens = if scene.camera.has_lens() {
            lanes.next_2d(live)
        } else {
            [F32s::splat(0.5); 2]
        };
        let [open, close] = scene.settings.shutter;
        self.time = if close > open {
            open + (close - open) * lanes.next_f32(live)
        } else {
            F32s::splat(open)
        };
        lanes.store(&mut self.samplers, &LANE_INDEX[..n]);
        let raster = |p: u32, offset: F32s| F32s::splat(p as f32 + 0.5) + offset;
        (self.origin, self.dir) =
            scene
                .camera
                .rays_lanes(raster(x, offset[0]), raster(y, offset[1]), lens);
        self.weight = weight;
    }

    /// Lane `k`'s sampler, camera ray and filter weight.
    #[inline]
    pub(super) fn get(&self, k: usize) -> (Sampler, Ray, f32) {
        let ray = Ray::new(self.origin.lane(k), self.dir.lane(k)).at_time(self.time.0[k]);
        (self.samplers[k].clone(), ray, self.weight.0[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    /// The camera ray of the sample that `sampler` was started for, in pixel (x, y), and its
    /// filter weight. Dimensions are drawn in a fixed order: pixel position, lens position (thin
    /// lens only), time (open shutter only); the integrator continues the stream.
    fn camera_ray(scene: &Scene, sampler: &mut Sampler, x: u32, y: u32, spp: u32) -> (Ray, f32) {
        let u = sampler.pixel(spp);
        let (offset, weight) = if spp <= 1 {
            (Vec2::ZERO, 1.0)
        } else {
            scene.filter.sample(u)
        };
        let lens = if scene.camera.has_lens() {
            sampler.next_2d()
        } else {
            Vec2::splat(0.5)
        };
        let [open, close] = scene.settings.shutter;
        let time = if close > open {
            open + (close - open) * sampler.next_f32()
        } else {
            open
        };
        let ray = scene
            .camera
            .ray(x as f32 + 0.5 + offset.x, y as f32 + 0.5 + offset.y, lens)
            .at_time(time);
        (ray, weight)
    }
    use crate::format::test_scene::{load_str, ParseOptions};

    /// Every sample of a few pixels made sixteen at a time against one at a time, bit for
    /// bit, and the samplers left where [`camera_ray`] leaves them.
    fn assert_lanes_match(settings: &str) {
        let text = format!(
            "size 24 16\ncamera 0 0 4 0 0 0 0 1 0 40\n{settings}\n\
             vertex -1 -1 0\nvertex 1 -1 0\nvertex 0 1 0\ntri 0 1 2\n"
        );
        let scene = load_str("camera.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        let mut batch = CameraSamples::default();
        for spp in [1, 5, 16, 37] {
            for (x, y) in [(0, 0), (7, 3), (23, 15)] {
                let pixel = y as u64 * 24 + x as u64;
                let seeds = PixelSeeds::new(pixel, 9);
                let mut first = 0;
                while first < spp {
                    let n = ((spp - first) as usize).min(F32S_LANES);
                    batch.make(&scene, seeds, (x, y), first, n, spp);
                    for k in 0..n {
                        let s = first + k as u32;
                        let mut alone = Sampler::new(scene.settings.sampler, pixel, s, 9);
                        let (ray, weight) = camera_ray(&scene, &mut alone, x, y, spp);
                        let (mut sampler, got, got_weight) = batch.get(k);
                        let what = format!("{settings}: spp {spp}, pixel ({x}, {y}), sample {s}");
                        assert_eq!((got, got_weight), (ray, weight), "{what}");
                        assert_eq!(sampler.next_f32(), alone.next_f32(), "{what}");
                    }
                    first += n as u32;
                }
            }
        }
    }

    #[test]
    fn sixteen_camera_samples_at_once_are_those_of_one_at_a_time() {
        for sampler in ["stratified", "sobol"] {
            for extra in [
                "filter box",
                "filter tent 1.5",
                "filter gaussian 1.5",
                "filter mitchell 2",
                "lens 0.2 4\nfilter tent 1",
                "shutter 0.25 0.75\nfilter box 0.7",
                "lens 0.1 3\nshutter 0 1",
                // The last camera command wins: these replace the pinhole.
                "orthocamera 0 0 4 0 0 0 0 1 0 3\nfilter tent 1.5",
                "orthocamera 1 2 4 0 0.5 0 0.2 1 0 2.5\nshutter 0 1\nfilter gaussian 1.5",
            ] {
                assert_lanes_match(&format!("sampler {sampler}\n{extra}"));
            }
        }
    }
}
