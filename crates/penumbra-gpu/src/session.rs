//! A GPU render that goes on dispatch by dispatch, for the viewer as for `render`: the scene
//! uploaded once ([`GpuScene`]) and rendered for one view after another ([`GpuProgressive`],
//! which holds only what depends on the view: the accumulators and the parameters).
//!
//! A dispatch takes some samples of every pixel, or one sample of a band of rows where a
//! sample of every pixel is more than its budget; the kernels add each sample to a pixel's
//! sums in sample order, starting from what the sums hold, so that the split does not change
//! a bit of the result: an accumulation stopped after any whole sample is what
//! [`crate::render::render`] gives at that many samples per pixel, whatever the dispatches'
//! sizes. The viewer sizes them to a time ([`GpuProgressive::with_dispatch_time`]).

use crate::adapter::{loops_cut, Gpu, Kernel};
use crate::adaptive::GpuAdaptive;
use crate::aovs::{AovBuffers, FEATURE_FLOATS};
use crate::checkpoint::{AdaptiveCheckpoint, GpuCheckpoint};
use crate::error::{GpuError, Result};
use crate::integrators::{course_materials, GpuIntegrator};
use crate::layout::GpuParams;
use crate::render::{params, GpuStats};
use crate::scene::SceneData;
use crate::trace::entry;
use crate::upload::{self, DeviceScene};
use penumbra::aov::AovImage;
use penumbra::film::Image;
use penumbra::render::{RenderId, RenderOptions};
use penumbra::scene::Scene;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Path samples one dispatch takes at most (pixels x samples) unless told otherwise: short
/// enough that no dispatch runs long on a slow adapter (a watchdog, or lavapipe on two cores).
pub const SAMPLES_PER_DISPATCH: u64 = 1 << 20;

/// Rows of a band are a multiple of the workgroup's height.
const BAND_ROWS: u32 = 8;

/// Samples per pixel after which [`GpuProgressive::run_next_pass`] ends its pass: the CPU
/// viewer's pass, so that both publish frames about as often per sample.
const PASS_SPP: u32 = 16;

/// A scene on the device for one integrator: every buffer but those of a view.
pub struct GpuScene {
    gpu: Arc<Gpu>,
    integrator: GpuIntegrator,
    scene: DeviceScene,
    materials: wgpu::Buffer,
    emitters: wgpu::Buffer,
    environment: wgpu::Buffer,
    normals: wgpu::Buffer,
    punctual: wgpu::Buffer,
    course: wgpu::Buffer,
    texturing: wgpu::Buffer,
    texels: wgpu::Buffer,
}

impl GpuScene {
    /// Uploads `data`, flattened from `scene` by [`crate::render::prepare`] for the scene's
    /// integrator.
    pub fn upload(gpu: Arc<Gpu>, scene: &Scene, data: SceneData) -> Result<GpuScene> {
        let g = &gpu;
        let t = &data.texturing;
        Ok(GpuScene {
            integrator: GpuIntegrator::of(scene),
            materials: upload::storage(g, "materials", bytemuck::cast_slice(&data.materials))?,
            emitters: upload::storage(g, "emitters", bytemuck::cast_slice(&data.emitters))?,
            environment: upload::storage(
                g,
                "the environment map",
                bytemuck::cast_slice(&data.environment),
            )?,
            normals: upload::storage(g, "vertex normals", bytemuck::cast_slice(&data.normals))?,
            punctual: upload::storage(g, "punctual lights", bytemuck::cast_slice(&data.punctual))?,
            texturing: upload::storage(g, "textures", bytemuck::cast_slice(&t.words))?,
            texels: upload::storage(g, "texture texels", bytemuck::cast_slice(&t.texels))?,
            course: upload::storage(
                g,
                "the course's material terms",
                bytemuck::cast_slice(&course_materials(scene)),
            )?,
            scene: DeviceScene::new(g, data)?,
            gpu,
        })
    }

    /// The device it lives on.
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// The integrator it was flattened for (the ray tracer's scene has no emitters, and
    /// only the path tracer and `direct` take textures).
    pub fn integrator(&self) -> GpuIntegrator {
        self.integrator
    }

    /// The flattened scene.
    pub fn data(&self) -> &SceneData {
        &self.scene.data
    }
}

/// How a kernel reads one of its buffers.
#[derive(Clone, Copy, Debug)]
enum Binding {
    /// A read-only storage buffer.
    Read,
    /// A read-write accumulator.
    ReadWrite,
    /// The parameters.
    Uniform,
}

/// A render of one view of a [`GpuScene`], accumulated dispatch by dispatch.
pub struct GpuProgressive<'s> {
    scene: &'s GpuScene,
    render: wgpu::ComputePipeline,
    features: Option<wgpu::ComputePipeline>,
    bind: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    accum: wgpu::Buffer,
    aovs: AovBuffers,
    adaptive: GpuAdaptive,
    base: GpuParams,
    size: (u32, u32),
    spp: u32,
    /// Path samples the next dispatch may take.
    budget: u64,
    /// Samples a thread may take in one dispatch.
    per_thread: u32,
    /// The time a dispatch is sized to, if any (else `budget` stays).
    dispatch_time: Option<Duration>,
    /// Whole samples per pixel in the sums.
    done: u32,
    /// Of the camera samples in the sums, those a checkpoint brought.
    resumed: u64,
    /// Rows of sample `done` in the sums already (a band's dispatches).
    rows_done: u32,
    seconds: f64,
}

impl<'s> GpuProgressive<'s> {
    /// The same render in dispatches of at most `samples` path samples (at least a band of
    /// [`BAND_ROWS`] rows of one sample): the same image, bit for bit.
    pub fn with_dispatch_samples(mut self, samples: u64) -> Self {
        self.budget = samples;
        self
    }

    /// The same render with up to `n` samples a thread in a dispatch, even on a CPU adapter,
    /// whose compiler then cuts the paths after a thread's loops have run 65535 iterations
    /// (for the tests of [`crate::adapter::loops_cut`]; [`Gpu::samples_per_thread`]).
    pub fn with_samples_per_thread(mut self, n: u32) -> Self {
        self.per_thread = n.max(1);
        self
    }

    /// The same render in dispatches sized, from the times of those before, to take about
    /// `time` each (starting from a band or sample of at most 2^16 path samples): a page's
    /// command waits for one dispatch, on a slow adapter as on a fast one; the same image,
    /// bit for bit.
    pub fn with_dispatch_time(mut self, time: Duration) -> Self {
        self.budget = self.budget.min(1 << 16);
        self.dispatch_time = Some(time);
        self
    }

    /// A render of `view` (the scene uploaded, with its camera, size and settings now) at
    /// `options.spp` (or the scene's) with `options.seed` and the AOVs of `options.aovs`;
    /// nothing is dispatched yet.
    pub fn new(uploaded: &'s GpuScene, view: &Scene, options: &RenderOptions) -> Result<Self> {
        let integrator = GpuIntegrator::of(view);
        if integrator != uploaded.integrator {
            return Err(GpuError::Device {
                during: "rendering",
                message: format!(
                    "the scene was uploaded for the {} kernel, not the {} kernel",
                    uploaded.integrator.label(),
                    integrator.label()
                ),
            });
        }
        let gpu = &*uploaded.gpu;
        let spp = options.spp(view);
        let (width, height) = (view.settings.width, view.settings.height);
        let pixels = width as u64 * height as u64;
        let limits = gpu.limits();
        let groups = (width.div_ceil(8), height.div_ceil(8));
        let max_groups = limits.max_compute_workgroups_per_dimension;
        if groups.0 > max_groups || groups.1 > max_groups {
            return Err(GpuError::TooLarge {
                what: "the image",
                needed: groups.0.max(groups.1) as u64 * 8,
                limit_name: "max_compute_workgroups_per_dimension (x 8 pixels)",
                limit: max_groups as u64 * 8,
            });
        }
        let accum_bytes = pixels * 16;
        let accum = upload::output(gpu, "the image's accumulator", accum_bytes)?;
        let aovs = AovBuffers::new(gpu, options.aovs, pixels)?;
        let adaptive = GpuAdaptive::new(gpu, options.adaptive, pixels as usize)?;
        let uniform = gpu.scoped("allocating parameters", || {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("parameters"),
                size: std::mem::size_of::<GpuParams>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        let s = uploaded;
        // Every kernel's bindings, in binding order: one list for the layout and the group,
        // so that a kernel may leave some unused (the ray tracer reads no emitters).
        let bindings = [
            (&s.scene.nodes, Binding::Read),
            (&s.scene.prims, Binding::Read),
            (&uniform, Binding::Uniform),
            (&s.materials, Binding::Read),
            (&s.emitters, Binding::Read),
            (&s.environment, Binding::Read),
            (&accum, Binding::ReadWrite),
            (&s.normals, Binding::Read),
            (&s.punctual, Binding::Read),
            (&s.course, Binding::Read),
            (&s.texturing, Binding::Read),
            (&s.texels, Binding::Read),
            (&s.scene.motions, Binding::Read),
            (&aovs.squares, Binding::ReadWrite),
            (&aovs.features, Binding::ReadWrite),
            (&adaptive.buffer, Binding::ReadWrite),
        ];
        let kinds: Vec<Binding> = bindings.iter().map(|b| b.1).collect();
        let motion = !s.scene.data.motions.is_empty();
        let (render, layout) = gpu.kernel(integrator.label(), motion, || {
            kernel_pipeline(gpu, integrator, "render", &kinds, motion)
        })?;
        // Any integrator's source holds the features kernel; the path tracer's serves them
        // all.
        let features = match aovs.wanted() {
            true => Some(
                gpu.kernel("features", motion, || {
                    kernel_pipeline(gpu, GpuIntegrator::Path, "features", &kinds, motion)
                })?
                .0,
            ),
            false => None,
        };
        let bind = gpu.scoped("binding the scene", || {
            let entries: Vec<_> = (0u32..)
                .zip(&bindings)
                .map(|(i, (buffer, _))| entry(i, buffer))
                .collect();
            gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(integrator.label()),
                layout: &layout,
                entries: &entries,
            })
        })?;
        Ok(GpuProgressive {
            scene: uploaded,
            render,
            features,
            bind,
            uniform,
            accum,
            base: GpuParams {
                aovs: aovs.wanted() as u32,
                adaptive: options.adaptive.is_some() as u32,
                loop_probe: gpu.loop_probe(),
                ..params(view, &s.scene.data, spp, options.seed)
            },
            aovs,
            adaptive,
            size: (width, height),
            spp,
            budget: SAMPLES_PER_DISPATCH,
            per_thread: gpu.samples_per_thread(),
            dispatch_time: None,
            done: 0,
            resumed: 0,
            rows_done: 0,
            seconds: 0.0,
        })
    }

    /// The samples per pixel the render is to take.
    pub fn spp(&self) -> u32 {
        self.spp
    }

    /// The samples per pixel accumulated.
    pub fn samples_done(&self) -> u32 {
        self.done
    }

    /// Whether every sample is in (or, under adaptive sampling, every pixel has stopped).
    pub fn is_complete(&self) -> bool {
        self.done >= self.spp || self.adaptive.all_converged()
    }

    /// Under adaptive sampling, the fraction of pixels that have stopped.
    pub fn converged_fraction(&self) -> Option<f64> {
        self.adaptive.converged_fraction()
    }

    /// Each pixel's samples so far.
    fn counts(&self) -> Vec<u32> {
        let pixels = self.size.0 as usize * self.size.1 as usize;
        self.adaptive.counts(pixels, self.done)
    }

    /// The next dispatch within the budget: (samples, first row, rows).
    fn next_dispatch(&self) -> (u32, u32, u32) {
        let (width, height) = (self.size.0 as u64, self.size.1);
        let pixels = width * height as u64;
        if self.rows_done > 0 || pixels > self.budget {
            let rows = (self.budget / width.max(1)) as u32 / BAND_ROWS * BAND_ROWS;
            let rows = rows.max(BAND_ROWS).min(height - self.rows_done);
            return (1, self.rows_done, rows);
        }
        let most = (self.spp - self.done)
            .min(self.per_thread)
            .min(self.adaptive.samples_to_decision(self.done));
        let count = (self.budget / pixels.max(1)).clamp(1, most as u64);
        (count as u32, 0, height)
    }

    /// Runs the next dispatch (some samples of every pixel, or one of a band of rows; nothing
    /// once complete) and waits for it.
    pub fn run_dispatch(&mut self) -> Result<()> {
        if self.is_complete() {
            return Ok(());
        }
        let gpu = &*self.scene.gpu;
        let (count, row_start, rows) = self.next_dispatch();
        let p = GpuParams {
            sample_start: self.done,
            sample_count: count,
            row_start,
            ..self.base
        };
        let groups = (self.size.0.div_ceil(8), rows.div_ceil(BAND_ROWS));
        let start = Instant::now();
        gpu.scoped("rendering", || {
            gpu.queue
                .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&p));
            upload::dispatch(gpu, &self.render, &self.bind, groups);
            if let Some(features) = &self.features {
                upload::dispatch(gpu, features, &self.bind, groups);
            }
        })?;
        gpu.wait("rendering")?;
        let took = start.elapsed();
        self.seconds += took.as_secs_f64();
        if row_start + rows < self.size.1 {
            self.rows_done = row_start + rows;
        } else {
            self.rows_done = 0;
            self.done += count;
            if self.adaptive.decision_due(self.done) {
                let sums = self.sums()?;
                let (width, done) = (self.size.0, self.done);
                self.adaptive.decide(gpu, &sums, width, done)?;
            }
        }
        if let Some(target) = self.dispatch_time {
            let samples = count as u64 * rows as u64 * self.size.0 as u64;
            let scale = (target.as_secs_f64() / took.as_secs_f64().max(1e-6)).clamp(0.25, 4.0);
            self.budget = ((samples as f64 * scale) as u64).clamp(1, SAMPLES_PER_DISPATCH << 4);
        }
        Ok(())
    }

    /// Runs dispatches to the end of a whole sample: one dispatch of some samples of every
    /// pixel, or the bands of rows left of one sample.
    pub fn run_whole_samples(&mut self) -> Result<()> {
        self.run_dispatch()?;
        while self.rows_done > 0 {
            self.run_dispatch()?;
        }
        Ok(())
    }

    /// Runs dispatches until the pass's [`PASS_SPP`] samples per pixel are in (or the
    /// render is complete), checking `cancel` before each: `false` where it was set before
    /// the pass's last dispatch (the dispatches done stay in the sums, and the next pass
    /// goes on from them).
    pub fn run_next_pass(&mut self, cancel: Option<&AtomicBool>) -> Result<bool> {
        let end = self.done.saturating_add(PASS_SPP);
        while !self.is_complete() && (self.done < end || self.rows_done > 0) {
            if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return Ok(false);
            }
            self.run_dispatch()?;
        }
        Ok(true)
    }

    /// The mean of the whole samples accumulated (a black image before the first), with the
    /// AOVs asked for; an error between the bands of a sample (after a cancelled pass: run
    /// the next one first).
    pub fn aov_image(&self) -> Result<AovImage> {
        let gpu = &*self.scene.gpu;
        self.whole_samples("reading results back")?;
        let (width, height) = self.size;
        let sums = self.sums()?;
        let counts = self.counts();
        let values: Vec<f32> = (sums.iter().zip(&counts))
            .flat_map(|(s, &n)| s.map(|c| (c / n.max(1) as f64) as f32))
            .collect();
        let beauty = Image::from_interleaved(width, height, &values);
        let data = &self.scene.scene.data;
        self.aovs.resolve(gpu, data, beauty, &sums, &counts)
    }

    /// The pixels' sums, read back.
    fn sums(&self) -> Result<Vec<[f64; 3]>> {
        let pixels = self.size.0 as u64 * self.size.1 as u64;
        let bytes = upload::read_back(&self.scene.gpu, &self.accum, pixels * 16)?;
        let sums: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
        if sums.iter().any(|s| s[3] != 0.0) {
            return Err(loops_cut(&self.scene.gpu.adapter.name));
        }
        Ok(sums
            .iter()
            .map(|s| [0, 1, 2].map(|c| s[c] as f64))
            .collect())
    }

    /// The render's state after its whole samples as a checkpoint of render `id` (an error
    /// between the bands of a sample, as [`Self::aov_image`]).
    pub fn checkpoint(&self, id: RenderId) -> Result<GpuCheckpoint> {
        let gpu = &*self.scene.gpu;
        self.whole_samples("checkpointing")?;
        let pixels = self.size.0 as u64 * self.size.1 as u64;
        let words = |buffer: &wgpu::Buffer, per_pixel: u64| -> Result<Vec<u32>> {
            let bytes = upload::read_back(gpu, buffer, pixels * per_pixel * 4)?;
            Ok(bytemuck::pod_collect_to_vec(&bytes))
        };
        let mut aov_words = Vec::new();
        if self.aovs.wanted() {
            aov_words = words(&self.aovs.squares, 4)?;
            aov_words.extend(words(&self.aovs.features, FEATURE_FLOATS as u64)?);
        }
        let adaptive = match &self.adaptive.state {
            Some(s) => Some(AdaptiveCheckpoint {
                settings: s.settings,
                words: self.adaptive.words(gpu)?,
                counts: self.counts(),
            }),
            None => None,
        };
        let sums = words(&self.accum, 4)?;
        if sums.chunks_exact(4).any(|s| s[3] != 0) {
            return Err(loops_cut(&gpu.adapter.name));
        }
        Ok(GpuCheckpoint {
            id,
            aovs: self.aovs.set,
            samples: self.done,
            adapter: gpu.adapter.name.clone(),
            driver: gpu.adapter.driver.clone(),
            sums,
            aov_words,
            adaptive,
        })
    }

    /// Goes on from `c`, a checkpoint of this render ([`GpuCheckpoint::check`]), before the
    /// first dispatch: its sums into the accumulators, its samples done.
    pub fn resume(&mut self, c: &GpuCheckpoint) -> Result<()> {
        let pixels = self.size.0 as usize * self.size.1 as usize;
        let aov_words = match self.aovs.wanted() {
            true => pixels * (4 + FEATURE_FLOATS),
            false => 0,
        };
        let settings = self.adaptive.state.as_ref().map(|s| s.settings);
        let fits = c.sums.len() == 4 * pixels
            && c.aov_words.len() == aov_words
            && c.aovs == self.aovs.set
            && c.samples <= self.spp
            && c.adaptive.as_ref().map(|a| a.settings) == settings
            && c.adaptive.as_ref().is_none_or(|a| a.fits(pixels));
        if !fits || self.done > 0 || self.rows_done > 0 {
            return Err(GpuError::Device {
                during: "resuming",
                message: "the checkpoint is not of this render, or the render has begun".into(),
            });
        }
        let gpu = &*self.scene.gpu;
        gpu.scoped("resuming", || {
            let q = &gpu.queue;
            q.write_buffer(&self.accum, 0, bytemuck::cast_slice(&c.sums));
            if aov_words > 0 {
                let (squares, features) = c.aov_words.split_at(4 * pixels);
                q.write_buffer(&self.aovs.squares, 0, bytemuck::cast_slice(squares));
                q.write_buffer(&self.aovs.features, 0, bytemuck::cast_slice(features));
            }
        })?;
        if let Some(a) = &c.adaptive {
            self.adaptive.resume(gpu, &a.words, &a.counts)?;
        }
        gpu.wait("resuming")?;
        self.done = c.samples;
        self.resumed = self.samples_in();
        Ok(())
    }

    /// An error `during` a step that needs whole samples, between the bands of one.
    fn whole_samples(&self, during: &'static str) -> Result<()> {
        if self.rows_done == 0 {
            return Ok(());
        }
        Err(GpuError::Device {
            during,
            message: format!(
                "sample {} is in {} of {} rows only",
                self.done, self.rows_done, self.size.1
            ),
        })
    }

    /// The camera samples in the sums.
    fn samples_in(&self) -> u64 {
        self.counts().iter().map(|&n| n as u64).sum()
    }

    /// What the render did so far (samples and seconds: in its own dispatches, not those
    /// of a checkpoint it resumed).
    pub fn stats(&self) -> GpuStats {
        GpuStats {
            spp: self.done,
            samples: self.samples_in() - self.resumed,
            seconds: self.seconds,
            adapter: self.scene.gpu.adapter.name.clone(),
            converged: self.converged_fraction(),
            samples_in: self.samples_in(),
        }
    }
}

/// The compute pipeline of entry point `entry` of `integrator`'s kernel with an explicit
/// layout of `bindings` (binding i the i-th), for scenes with moving objects or without:
/// wgpu's layout from the shader would hold only what the kernel reads, and each integrator
/// reads a different part of the scene.
fn kernel_pipeline(
    gpu: &Gpu,
    integrator: GpuIntegrator,
    entry: &str,
    bindings: &[Binding],
    motion: bool,
) -> Result<Kernel> {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = (0u32..)
        .zip(bindings)
        .map(|(binding, kind)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match kind {
                    Binding::Read => wgpu::BufferBindingType::Storage { read_only: true },
                    Binding::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                    Binding::Uniform => wgpu::BufferBindingType::Uniform,
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    let (group, layout) = gpu.scoped("compiling the kernels", || {
        let group = gpu
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(integrator.label()),
                entries: &entries,
            });
        let layout = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(integrator.label()),
                bind_group_layouts: &[Some(&group)],
                immediate_size: 0,
            });
        (group, layout)
    })?;
    let pipeline = upload::pipeline(
        gpu,
        integrator.label(),
        &integrator.kernel(),
        entry,
        Some(&layout),
        motion,
    )?;
    Ok((pipeline, group))
}
