//! One tile, one pass: the work unit shared by the local renderer, checkpointed renders and
//! distributed tasks.

use super::accum::TileSums;
use super::camera_samples::CameraSamples;
use super::Tile;
use crate::aov::{sample_features, AovSet, AovSums};
use crate::integrator::{BatchScratch, Integrator, PathIntegrator, PathState, TraceContext};
use crate::math::lanes::F32S_LANES;
use crate::math::{Ray, Vec3};
use crate::sampling::{PixelSeeds, Sampler};
use crate::scene::Scene;
use std::ops::Range;

/// Renders samples `samples` (of `spp`) of every pixel of `tile`, with the sums of the AOVs
/// `aovs` ([`AovSet::NONE`] for none); with `active` (the image's pixels row-major, as
/// adaptive sampling leaves them), only of the pixels it marks, the others' sums staying 0.
///
/// A sample depends only on (scene, pixel, sample index, spp, seed): with one sample per pixel
/// it goes through the pixel centre, as the course grader expects; otherwise the sampler
/// places it and the pixel filter spreads it (see `camera_ray`). The beauty is rendered the
/// same way with or without AOVs (and is the same bit for bit); the AOVs' features are then
/// taken from the same camera samples, made again, by [`sample_features`]. Without AOVs
/// nothing of theirs is done or allocated.
#[allow(clippy::too_many_arguments)]
pub fn render_tile(
    scene: &Scene,
    integrator: &Integrator,
    tile: Tile,
    samples: Range<u32>,
    spp: u32,
    seed: u64,
    aovs: AovSet,
    active: Option<&[bool]>,
) -> TileSums {
    let pixels = SamplePixels {
        tile,
        samples,
        spp,
        seed,
        active,
    };
    let mut ctx = TraceContext::new(scene);
    let mut aov =
        (!aovs.is_empty()).then(|| AovSums::new(aovs, tile.pixels(), pixels.samples.start == 0));
    let mut squares = aov.as_mut().filter(|a| a.wants_squares());
    let sums = match integrator {
        Integrator::Path(p) => path_wavefronts(scene, p, &pixels, &mut ctx, squares),
        _ => {
            let mut sums = vec![[0.0f64; 3]; tile.pixels()];
            for_each_sample(scene, &pixels, |pixel, sampler, ray, weight| {
                ctx.sampler = sampler;
                let l = integrator.radiance(scene, &ray, &mut ctx) * weight;
                add(&mut sums[pixel], l);
                if let Some(a) = squares.as_deref_mut() {
                    a.add_square(pixel, l);
                }
            });
            sums
        }
    };
    if let Some(a) = aov.as_mut().filter(|a| a.wants_features()) {
        tile_features(scene, &pixels, a);
    }
    TileSums {
        tile,
        sums,
        rays: ctx.rays,
        aov,
    }
}

/// Adds the features of the samples of `pixels` to `aov`, from the same
/// camera samples as the beauty's (each walk drawing from a copy of its sample's sampler).
fn tile_features(scene: &Scene, pixels: &SamplePixels, aov: &mut AovSums) {
    let from_first = pixels.samples.start == 0;
    let mut last = usize::MAX;
    for_each_sample(scene, pixels, |pixel, mut sampler, ray, weight| {
        let first = from_first && pixel != last;
        last = pixel;
        let f = sample_features(scene, &ray, &mut sampler);
        aov.add_sample(pixel, &f, weight, first);
    });
}

/// Paths traced together by the path tracer (a wavefront): enough to fill 16-ray packets
/// after most paths have ended, few enough that their state stays in cache (on the Mitsuba
/// box, with the streamed small-mesh tests: 2048 measured 1.03x faster than 1024 once camera
/// samples were made in lanes, by minimum, median and paired; earlier 512 was 4 % and 4096
/// 11 % slower than 1024; the Stanford dragon's tree did not mind).
const WAVEFRONT: usize = 2048;

/// The path tracer's pixel sums of `tile`: paths started in pixel and sample order, traced
/// [`WAVEFRONT`] at a time, their radiance added in the order they were started (so the
/// sums are exactly those of tracing one path after another); with `squares`, the squares of
/// the weighted radiances are added there too (the variance AOV).
#[allow(clippy::too_many_arguments)]
fn path_wavefronts(
    scene: &Scene,
    integrator: &PathIntegrator,
    pixels: &SamplePixels,
    ctx: &mut TraceContext,
    squares: Option<&mut AovSums>,
) -> Vec<[f64; 3]> {
    let mut sums = vec![[0.0f64; 3]; pixels.tile.pixels()];
    // One wavefront and its buffers per thread, reused by every tile it renders: allocated
    // per wavefront, their fresh pages (page faults) cost a tenth of the Mitsuba box's time.
    thread_local! {
        static WAVE: std::cell::RefCell<Wavefront> = std::cell::RefCell::default();
    }
    WAVE.with_borrow_mut(|wave| {
        wave.clear();
        path_wavefront_samples(scene, integrator, pixels, ctx, wave, &mut sums, squares);
    });
    sums
}

/// [`path_wavefronts`] with the wavefront `wave` (empty) and the sums `sums`. Its own
/// function: written inside the borrow's closure, the tile loop measured 1.7 % slower.
fn path_wavefront_samples(
    scene: &Scene,
    integrator: &PathIntegrator,
    pixels: &SamplePixels,
    ctx: &mut TraceContext,
    wave: &mut Wavefront,
    sums: &mut [[f64; 3]],
    mut squares: Option<&mut AovSums>,
) {
    for_each_sample(scene, pixels, |pixel, sampler, ray, weight| {
        wave.paths.push(PathState::new(ray, scene.camera_cone()));
        wave.samplers.push(sampler);
        wave.owners.push((weight, pixel));
        if wave.paths.len() == WAVEFRONT {
            wave.trace(scene, integrator, ctx, sums, squares.as_deref_mut());
        }
    });
    wave.trace(scene, integrator, ctx, sums, squares);
}

/// The paths of one wavefront, side by side.
#[derive(Default)]
struct Wavefront {
    paths: Vec<PathState>,
    samplers: Vec<Sampler>,
    /// Per path: its filter weight and the index of its pixel's sum.
    owners: Vec<(f32, usize)>,
    scratch: BatchScratch,
}

impl Wavefront {
    /// Traces the paths to their ends, adds each one's weighted radiance to its pixel's sum
    /// (and its square to `squares`, if given) in the order they were started, and empties
    /// the wavefront.
    fn trace(
        &mut self,
        scene: &Scene,
        integrator: &PathIntegrator,
        ctx: &mut TraceContext,
        sums: &mut [[f64; 3]],
        squares: Option<&mut AovSums>,
    ) {
        integrator.radiance_batch(
            scene,
            &mut self.paths,
            &mut self.samplers,
            &mut ctx.rays,
            &mut self.scratch,
        );
        for (path, &(weight, pixel)) in self.paths.iter().zip(&self.owners) {
            add(&mut sums[pixel], path.l * weight);
        }
        if let Some(squares) = squares {
            for (path, &(weight, pixel)) in self.paths.iter().zip(&self.owners) {
                squares.add_square(pixel, path.l * weight);
            }
        }
        self.clear();
    }

    /// Empties the wavefront (its buffers kept).
    fn clear(&mut self) {
        self.paths.clear();
        self.samplers.clear();
        self.owners.clear();
    }
}

/// The samples a tile renders in one pass: which pixels, which sample indices.
struct SamplePixels<'a> {
    tile: Tile,
    /// The sample indices, of `spp`.
    samples: Range<u32>,
    spp: u32,
    seed: u64,
    /// The image's pixels that take samples (row-major; `None`: all).
    active: Option<&'a [bool]>,
}

/// Calls `f(pixel, sampler, camera ray, filter weight)` for the samples of every pixel of
/// `pixels` (active ones only, with a mask), in sample order within a pixel and pixels in row
/// order (`pixel` counts the tile's pixels, active or not); the camera samples are made
/// sixteen at a time ([`CameraSamples`]).
#[inline]
fn for_each_sample(
    scene: &Scene,
    pixels: &SamplePixels,
    mut f: impl FnMut(usize, Sampler, Ray, f32),
) {
    let SamplePixels {
        tile,
        ref samples,
        spp,
        seed,
        active,
    } = *pixels;
    let w = scene.settings.width as u64;
    let mut batch = CameraSamples::default();
    let mut in_tile = 0;
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            let index = y as u64 * w + x as u64;
            if active.is_some_and(|a| !a[index as usize]) {
                in_tile += 1;
                continue;
            }
            let seeds = PixelSeeds::new(index, seed);
            let mut first = samples.start;
            while first < samples.end {
                let n = ((samples.end - first) as usize).min(F32S_LANES);
                batch.make(scene, seeds, (x, y), first, n, spp);
                for k in 0..n {
                    let (sampler, ray, weight) = batch.get(k);
                    f(in_tile, sampler, ray, weight);
                }
                first += n as u32;
            }
            in_tile += 1;
        }
    }
}

/// Adds a sample's radiance to a pixel's sum.
#[inline]
fn add(sum: &mut [f64; 3], l: Vec3) {
    sum[0] += l.x as f64;
    sum[1] += l.y as f64;
    sum[2] += l.z as f64;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::scene::test_scenes::room;

    /// The tile's sums traced one path at a time with [`Integrator::radiance`].
    fn one_path_at_a_time(
        scene: &Scene,
        integrator: &Integrator,
        spp: u32,
    ) -> (Vec<[f64; 3]>, u64) {
        let tile = Tile {
            x0: 0,
            y0: 0,
            x1: scene.settings.width,
            y1: scene.settings.height,
        };
        let mut ctx = TraceContext::new(scene);
        let mut sums = vec![[0.0f64; 3]; tile.pixels()];
        let pixels = SamplePixels {
            tile,
            samples: 0..spp,
            spp,
            seed: 7,
            active: None,
        };
        for_each_sample(scene, &pixels, |pixel, sampler, ray, weight| {
            ctx.sampler = sampler;
            add(
                &mut sums[pixel],
                integrator.radiance(scene, &ray, &mut ctx) * weight,
            );
        });
        (sums, ctx.rays)
    }

    fn assert_wavefront_matches(text: &str) {
        let scene = load_str("room.test", text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        assert_scene_wavefront_matches(&scene, text);
    }

    fn assert_scene_wavefront_matches(scene: &Scene, text: &str) {
        let integrator = Integrator::for_scene(scene).unwrap();
        assert!(matches!(integrator, Integrator::Path(_)));
        let spp = 24;
        let tile = Tile {
            x0: 0,
            y0: 0,
            x1: scene.settings.width,
            y1: scene.settings.height,
        };
        let got = render_tile(scene, &integrator, tile, 0..spp, spp, 7, AovSet::NONE, None);
        let (want, rays) = one_path_at_a_time(scene, &integrator, spp);
        assert!(want.iter().any(|s| s[0] > 0.0), "the scene is lit");
        assert_eq!(got.sums, want, "{text}");
        assert_eq!(got.rays, rays);
    }

    #[test]
    fn path_wavefronts_equal_one_path_at_a_time_bit_for_bit() {
        // 18 triangles (small-mesh packets where AVX-512 is present), then 144 (the tree).
        for cells in [1, 8] {
            for extra in [
                "nexteventestimation mis\nimportancesampling brdf\nrussianroulette on\nmaxdepth -1",
                "nexteventestimation on\nimportancesampling cosine\nmaxdepth 4",
                "nexteventestimation off\nimportancesampling hemisphere\nmaxdepth 3",
                "nexteventestimation mis\nimportancesampling brdf\nsampler sobol\nmaxdepth 6",
                // The light BVH: scalar vertices under MIS, the lanes without NEE.
                "nexteventestimation mis\nimportancesampling brdf\nlightselection bvh\nmaxdepth 4",
                "nexteventestimation off\nimportancesampling cosine\nlightselection bvh\nmaxdepth 3",
            ] {
                assert_wavefront_matches(&room(&format!("integrator pathtracer\n{extra}"), cells));
            }
        }
    }

    #[test]
    fn path_wavefronts_with_sphere_lights_and_vertex_normals_equal_one_path_at_a_time() {
        // Light sampling may pick the sphere (the lanes hand such vertices back to the scalar
        // vertex), and triangles with vertex normals take the scalar vertex.
        for (sampler, sel) in [
            ("stratified", "power"),
            ("sobol", "power"),
            ("sobol", "bvh"),
        ] {
            let mut text = room(
                &format!(
                    "integrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\n\
                     russianroulette on\nmaxdepth 6\nsampler {sampler}\nlightselection {sel}"
                ),
                2,
            );
            text.push_str(
                "diffuse 0 0 0\nemission 3 3 3\nsphere 0.5 0.5 0 0.15\nemission 0 0 0\n\
                 diffuse 0.5 0.5 0.5\nvertexnormal -0.9 -0.9 0.8 0 1 0.3\n\
                 vertexnormal 0.9 -0.9 0.8 0.3 1 0\nvertexnormal 0 -0.2 0.8 0 1 -0.3\n\
                 trinormal 0 1 2\n",
            );
            assert_wavefront_matches(&text);
        }
    }

    #[test]
    fn path_wavefronts_with_a_textured_emitter_equal_one_path_at_a_time() {
        // Beside the room's constant light, a panel lit by an emission map: light sampling
        // may pick either (the lanes hand the textured one to the scalar vertex), and its
        // hits are scalar vertices.
        for (extra, sel) in [
            ("nexteventestimation mis\nimportancesampling brdf", "power"),
            ("nexteventestimation on\nimportancesampling cosine", "power"),
            ("nexteventestimation off\nimportancesampling brdf", "power"),
            ("nexteventestimation mis\nimportancesampling brdf", "bvh"),
        ] {
            let mut text = room(
                &format!("integrator pathtracer\nmaxdepth 4\n{extra}\nlightselection {sel}"),
                2,
            );
            text.push_str(
                "checkerboard glow 5 1 1 1 1 5 3 2\nemissionmap glow\ndiffuse 0 0 0\n\
                 vertextex -0.9 -0.5 -0.95 0 0\nvertextex 0.9 -0.5 -0.95 1 0\n\
                 vertextex 0.9 0.5 -0.95 1 1\nvertextex -0.9 0.5 -0.95 0 1\n\
                 tritex 0 1 2\ntritex 0 2 3\n",
            );
            assert_wavefront_matches(&text);
        }
    }

    /// A small map with one bright texel, rotated so that it shines into the room's front.
    fn bright_spot_environment() -> crate::light::EnvironmentLight {
        let (w, h) = (16usize, 9usize);
        let mut rgb: Vec<f32> = (0..w * h * 3).map(|i| 0.2 + (i % 7) as f32 * 0.1).collect();
        rgb[(3 * w + 5) * 3..(3 * w + 5) * 3 + 3].fill(40.0);
        crate::light::EnvironmentLight::from_texels(w, h, rgb, 1.0, 30.0).unwrap()
    }

    #[test]
    fn path_wavefronts_with_environment_draws_ahead_equal_one_path_at_a_time() {
        // Metal, glossy and rough glass spheres take the scalar vertex, whose environment
        // draws the batch makes ahead of them (`path/ahead.rs`); with and without emitters
        // beside the map, so that some numbers choose another light. A smooth glass sphere's
        // vertex draws no light sample: the numbers drawn ahead for it are not its own.
        for extra in [
            "nexteventestimation mis\nimportancesampling brdf\nrussianroulette on",
            "nexteventestimation on\nimportancesampling cosine\nsampler sobol\nmaxdepth 4",
            "nexteventestimation off\nimportancesampling brdf\nmaxdepth 3",
        ] {
            for emitters in [true, false] {
                let mut text = room(&format!("integrator pathtracer\nmaxdepth 5\n{extra}"), 8);
                if !emitters {
                    text = text.replace("emission 6 5 4", "emission 0 0 0");
                }
                text.push_str(
                    "brdf pbr\nmetallic 1\nroughness 0.3\ndiffuse 0.9 0.7 0.4\n\
                     sphere -0.5 -0.6 0 0.3\n\
                     brdf phong\ndiffuse 0.2 0.3 0.4\nspecular 0.5 0.5 0.5\nshininess 30\n\
                     sphere 0.1 -0.6 0.2 0.25\n\
                     brdf ggx\nroughness 0.3\ntransmission 0.9 0.9 0.9\nior 1.5\n\
                     sphere 0.5 -0.6 -0.1 0.3\nroughness 0\nsphere 0 0.4 -0.3 0.2\n",
                );
                let mut parsed = crate::format::test_scene::parse(
                    "room.test",
                    &text,
                    ParseOptions { strict: true },
                )
                .unwrap();
                parsed.builder.environment(Some(bright_spot_environment()));
                let scene = parsed.builder.build().unwrap();
                assert_scene_wavefront_matches(&scene, &text);
            }
        }
    }

    #[test]
    fn path_wavefronts_under_an_environment_with_textures_and_bumps_equal_one_path_at_a_time() {
        // The room's open front lets a map with a bright spot in; a textured floor and a
        // bump-mapped, smooth-shaded panel take the lanes with their shading normals.
        let env = bright_spot_environment();
        for (extra, emitters) in [
            (
                "nexteventestimation mis\nimportancesampling brdf\nrussianroulette on",
                true,
            ),
            (
                "nexteventestimation on\nimportancesampling cosine\nmaxdepth 4",
                true,
            ),
            (
                "nexteventestimation mis\nimportancesampling cosine\nsampler sobol",
                false,
            ),
            (
                "nexteventestimation off\nimportancesampling brdf\nmaxdepth 3",
                true,
            ),
        ] {
            let mut text = room(&format!("integrator pathtracer\nmaxdepth 5\n{extra}"), 2);
            if !emitters {
                // The environment alone: every light sample goes to it.
                text = text.replace("emission 6 5 4", "emission 0 0 0");
            }
            text.push_str(
                "checkerboard checks 0.9 0.8 0.7 0.2 0.3 0.4 6 4\n\
                 diffusemap checks\ndiffuse 1 1 1\n\
                 vertextex -1 -0.99 1 0 0\nvertextex 1 -0.99 1 1 0\n\
                 vertextex 1 -0.99 -1 1 1\nvertextex -1 -0.99 -1 0 1\n\
                 tritex 0 1 2\ntritex 0 2 3\ndiffusemap none\n\
                 checkerboard heights 1 1 1 0 0 0 3 3\nbumpmap heights 0.05\n\
                 diffuse 0.6 0.6 0.6\n\
                 vertextex 0.2 -0.5 -0.9 0 0\nvertextex 0.9 -0.5 -0.9 1 0\n\
                 vertextex 0.9 0.4 -0.9 1 1\ntritex 4 5 6\nbumpmap none\n\
                 vertexnormal -0.9 -0.9 0.8 0 1 0.3\nvertexnormal 0.9 -0.9 0.8 0.3 1 0\n\
                 vertexnormal 0 -0.2 0.8 0 1 -0.3\ntrinormal 0 1 2\n",
            );
            let mut parsed =
                crate::format::test_scene::parse("room.test", &text, ParseOptions { strict: true })
                    .unwrap();
            parsed.builder.environment(Some(env.clone()));
            let scene = parsed.builder.build().unwrap();
            assert!(scene.has_textures() && scene.environment.is_some());
            assert_scene_wavefront_matches(&scene, &text);
        }
    }

    #[test]
    fn path_wavefronts_with_punctual_lights_equal_one_path_at_a_time() {
        // Point, spot and directional lights beside the ceiling's emitter: under light
        // sampling every vertex is scalar (`fast_paths::lane_vertices`), without it the
        // lanes take them and the punctual lights light nothing.
        for extra in [
            "nexteventestimation mis\nimportancesampling brdf\nmaxdepth 4",
            "nexteventestimation on\nimportancesampling cosine\nsampler sobol\nmaxdepth 3",
            "nexteventestimation off\nimportancesampling cosine\nmaxdepth 3",
        ] {
            let mut text = room(&format!("integrator pathtracer\n{extra}"), 8);
            text.push_str(
                "attenuation 0 0 1\npoint 0.3 0.5 0.2 0.6 0.5 0.4\n\
                 spot -0.5 0.8 0 0.3 -1 0 2 2 2 20 40\ndirectional 0 0.2 1 0.3 0.3 0.3\n",
            );
            assert_wavefront_matches(&text);
        }
    }

    #[test]
    fn path_wavefronts_with_motion_blur_equal_one_path_at_a_time() {
        // Rays carry their times through the lanes: a sphere moving in front of the room
        // shadows it differently at each time.
        let mut text = room(
            "integrator pathtracer\nnexteventestimation mis\nimportancesampling cosine\n\
             maxdepth 4\nshutter 0 1",
            1,
        );
        text.push_str(
            "diffuse 0.5 0.5 0.5\npushTransform\nmotionTranslate 0.6 0 0\n\
             sphere -0.3 0.3 0 0.25\npopTransform\n",
        );
        assert_wavefront_matches(&text);
    }

    #[test]
    fn path_wavefronts_of_scenes_of_many_objects_equal_one_path_at_a_time() {
        // A mesh, a quad light and a sphere: the mesh takes the batch, the others follow.
        let mut text = room(
            "integrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\nmaxdepth 5",
            1,
        );
        text.push_str(
            "quadLight -0.2 0.9 -0.2 0 0 0.4 0.4 0 0 3 3 3\n\
             transmission 0.9 0.9 0.9\nior 1.4\nbrdf ggx\nroughness 0.2\nsphere 0.3 -0.6 0 0.3\n",
        );
        assert_wavefront_matches(&text);
    }
}
