//! Where the viewer renders: on the CPU (one-shot previews, then the library's
//! `Progressive`) or on the GPU (penumbra-gpu's `GpuProgressive` for both), the scene
//! uploaded once and kept across camera moves and restarts until the scene is reloaded or
//! the page picks an integrator whose kernel needs it flattened otherwise.

use penumbra::aov::AovImage;
use penumbra::error::Error;
use penumbra::render::{render_aovs, Progressive, RenderOptions};
use penumbra::scene::Scene;
use penumbra_gpu::{Gpu, GpuError, GpuProgressive, GpuScene};
use std::fmt;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// What a GPU dispatch is sized to take: a page's command waits for the one in flight (the
/// split changes no bit of the image).
const DISPATCH_TIME: Duration = Duration::from_millis(30);

/// The device a viewer renders on.
#[derive(Clone, Default)]
pub enum ViewDevice {
    /// The CPU renderer (every feature).
    #[default]
    Cpu,
    /// The GPU backend on this device (what it cannot render is shown on the pages as an
    /// error, and the viewer waits for another choice or an edit of the scene).
    Gpu(Arc<Gpu>),
}

impl fmt::Debug for ViewDevice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl ViewDevice {
    /// What the pages show: `CPU`, or `GPU` and the adapter's name.
    pub fn name(&self) -> String {
        match self {
            ViewDevice::Cpu => "CPU".into(),
            ViewDevice::Gpu(gpu) => format!("GPU ({})", gpu.adapter.name),
        }
    }
}

/// What a render did: rays traced (the CPU counts them) and camera samples taken.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Work {
    pub rays: u64,
    pub samples: u64,
}

impl Work {
    /// Adds `other`.
    pub fn add(&mut self, other: Work) {
        self.rays += other.rays;
        self.samples += other.samples;
    }

    /// What was done after `before`.
    pub fn since(self, before: Work) -> Work {
        Work {
            rays: self.rays - before.rays,
            samples: self.samples - before.samples,
        }
    }
}

/// A failed render step: cancelled by a page, or an error to show.
pub(crate) enum Failed {
    Cancelled,
    Error(String),
}

impl From<Error> for Failed {
    fn from(e: Error) -> Failed {
        match e {
            Error::Cancelled => Failed::Cancelled,
            e => Failed::Error(e.to_string()),
        }
    }
}

impl From<GpuError> for Failed {
    fn from(e: GpuError) -> Failed {
        Failed::Error(e.to_string())
    }
}

/// The render thread's device, with the GPU's upload of the scene it renders.
pub(crate) struct Backend {
    device: ViewDevice,
    uploaded: Option<GpuScene>,
}

impl Backend {
    pub fn new(device: ViewDevice) -> Backend {
        Backend {
            device,
            uploaded: None,
        }
    }

    /// The device's name for the pages.
    pub fn name(&self) -> String {
        self.device.name()
    }

    /// Forgets the upload: the scene was reloaded.
    pub fn scene_changed(&mut self) {
        self.uploaded = None;
    }

    /// The upload of `scene` for its integrator's kernel, made now if there is none yet or
    /// the one there was made for another kernel.
    fn uploaded(&mut self, gpu: &Arc<Gpu>, scene: &Scene) -> Result<&GpuScene, Failed> {
        let integrator = penumbra_gpu::integrators::GpuIntegrator::of(scene);
        if self.uploaded.as_ref().map(GpuScene::integrator) != Some(integrator) {
            self.uploaded = None;
            let data = penumbra_gpu::prepare(scene)?;
            self.uploaded = Some(GpuScene::upload(gpu.clone(), scene, data)?);
        }
        Ok(self.uploaded.as_ref().expect("uploaded above"))
    }

    /// A whole render of `scene` as `options` ask (a preview: small, one sample).
    pub fn preview(
        &mut self,
        scene: &Scene,
        options: &RenderOptions,
        cancel: &AtomicBool,
    ) -> Result<(AovImage, Work), Failed> {
        match self.device.clone() {
            ViewDevice::Cpu => {
                let (image, stats) = render_aovs(scene, options, &|_, _| {}, Some(cancel))?;
                let work = Work {
                    rays: stats.rays,
                    samples: stats.samples,
                };
                Ok((image, work))
            }
            ViewDevice::Gpu(gpu) => {
                let mut run = GpuProgressive::new(self.uploaded(&gpu, scene)?, scene, options)?
                    .with_dispatch_time(DISPATCH_TIME);
                while !run.is_complete() {
                    if !run.run_next_pass(Some(cancel))? {
                        return Err(Failed::Cancelled);
                    }
                }
                let image = run.aov_image()?;
                Ok((image, gpu_work(&run)))
            }
        }
    }

    /// The accumulation of `scene` as `options` ask, pass by pass.
    pub fn accumulation<'a>(
        &'a mut self,
        scene: &'a Scene,
        options: &RenderOptions,
    ) -> Result<Accumulation<'a>, Failed> {
        match self.device.clone() {
            ViewDevice::Cpu => Ok(Accumulation::Cpu(Box::new(Progressive::new(
                scene, options,
            )?))),
            ViewDevice::Gpu(gpu) => Ok(Accumulation::Gpu(Box::new(
                GpuProgressive::new(self.uploaded(&gpu, scene)?, scene, options)?
                    .with_dispatch_time(DISPATCH_TIME),
            ))),
        }
    }
}

/// A render accumulating pass after pass on either device.
pub(crate) enum Accumulation<'a> {
    Cpu(Box<Progressive<'a>>),
    Gpu(Box<GpuProgressive<'a>>),
}

impl Accumulation<'_> {
    pub fn is_complete(&self) -> bool {
        match self {
            Accumulation::Cpu(p) => p.is_complete(),
            Accumulation::Gpu(p) => p.is_complete(),
        }
    }

    /// Samples per pixel in whole passes (on the GPU, whole dispatches).
    pub fn samples_done(&self) -> u32 {
        match self {
            Accumulation::Cpu(p) => p.samples_done(),
            Accumulation::Gpu(p) => p.samples_done(),
        }
    }

    /// Runs the next pass: `false` where `cancel` stopped it (the CPU drops the pass in
    /// flight; the GPU keeps the dispatches it finished, each a whole one).
    pub fn run_next_pass(&mut self, cancel: &AtomicBool) -> Result<bool, Failed> {
        match self {
            Accumulation::Cpu(p) => Ok(p.run_next_pass(Some(cancel))?),
            Accumulation::Gpu(p) => Ok(p.run_next_pass(Some(cancel))?),
        }
    }

    /// The accumulation so far, with its AOVs.
    pub fn aov_image(&self) -> Result<AovImage, Failed> {
        match self {
            Accumulation::Cpu(p) => Ok(p.aov_image()),
            Accumulation::Gpu(p) => Ok(p.aov_image()?),
        }
    }

    /// What it did so far.
    pub fn work(&self) -> Work {
        match self {
            Accumulation::Cpu(p) => {
                let s = p.stats();
                Work {
                    rays: s.rays,
                    samples: s.samples,
                }
            }
            Accumulation::Gpu(p) => gpu_work(p),
        }
    }
}

/// What a GPU render did (it counts no rays).
fn gpu_work(run: &GpuProgressive) -> Work {
    Work {
        rays: 0,
        samples: run.stats().samples,
    }
}
