//! `--checkpoint`, `--checkpoint-every` and `--resume` of `render`, on the CPU and the GPU
//! alike: the flags checked before any work, the device a checkpoint resumes on, where an
//! unfinished render saves itself, and how a render that ended says so.

use crate::device::Device;
use crate::Failure;
use clap::Args;
use penumbra::film::OutputFile;
use penumbra::render::checkpoint::{GPU_MAGIC, MAGIC as CPU_MAGIC};
use penumbra::render::Stop;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The checkpoint flags of `penumbra render`.
#[derive(Args)]
pub struct CheckpointArgs {
    /// Save the render's progress to this file (atomically), between passes (on the GPU:
    /// whole samples), every --checkpoint-every seconds; removed once the image is written.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints (0: after every pass).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 60.0,
        requires = "checkpoint"
    )]
    pub checkpoint_every: f64,
    /// Continue the render saved in this checkpoint (same scene, size, spp and seed), on the
    /// device that wrote it (--device auto takes it).
    #[arg(long, value_name = "FILE")]
    pub resume: Option<PathBuf>,
}

impl CheckpointArgs {
    /// Checks the flags before the render: the interval's range, checkpoints that would
    /// overwrite the scene or the image, and an unwritable checkpoint path (which fails now,
    /// not after the first interval of work).
    pub fn check(&self, scene: &Path, out_path: &Path) -> Result<Duration, Failure> {
        if !(self.checkpoint_every >= 0.0 && self.checkpoint_every.is_finite()) {
            return Err(Failure::input(
                "--checkpoint-every must be a number of seconds, at least 0",
            ));
        }
        for c in [&self.checkpoint, &self.resume].into_iter().flatten() {
            if crate::output::same_file(c, scene)
                || crate::output::same_file(c, out_path)
                || c == out_path
            {
                return Err(Failure::input(format!(
                    "{}: the checkpoint must not be the scene or the output image",
                    c.display()
                )));
            }
        }
        if let Some(c) = &self.checkpoint {
            drop(OutputFile::create(c)?);
        }
        Ok(Duration::from_secs_f64(self.checkpoint_every))
    }

    /// The device a render runs on: `--resume` of a GPU render's checkpoint needs the GPU
    /// and of a CPU render's the CPU (`auto` takes the checkpoint's; `gpu` refuses a CPU
    /// one; the CPU's reader names a GPU one).
    pub fn device(&self, device: Device) -> Result<Device, Failure> {
        let Some(path) = &self.resume else {
            return Ok(device);
        };
        let gpu_checkpoint = starts_with(path, GPU_MAGIC);
        match (device, gpu_checkpoint) {
            (Device::Auto, true) => Ok(Device::Gpu),
            (Device::Auto, false) => Ok(Device::Cpu),
            (Device::Gpu, false) if starts_with(path, CPU_MAGIC) => Err(Failure::input(format!(
                "{}: a CPU render's checkpoint: resume it with --device cpu",
                path.display()
            ))),
            (d, _) => Ok(d),
        }
    }

    /// Where an unfinished render saves itself: `--checkpoint`, else on Ctrl-C the file it
    /// resumed from, else beside the image (a time-limited render without `--checkpoint`
    /// just ends).
    pub fn save_path(&self, how: Stop, out_path: &Path) -> Option<PathBuf> {
        match how {
            Stop::Complete | Stop::TimeLimit => self.checkpoint.clone(),
            Stop::Cancelled => self.checkpoint.clone().or_else(|| {
                self.resume.clone().or_else(|| {
                    let mut name = out_path.as_os_str().to_owned();
                    name.push(".ckpt");
                    Some(PathBuf::from(name))
                })
            }),
        }
    }
}

/// Whether the file at `path` begins with `magic` (an unreadable one does not).
fn starts_with(path: &Path, magic: &[u8; 8]) -> bool {
    let mut head = [0u8; 8];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok_and(|()| &head == magic)
}

/// How a render ended, where its checkpoint is, if it left one, and the samples per pixel
/// done (with those of a checkpoint it resumed).
pub struct Ended {
    pub how: Stop,
    pub checkpoint: Option<PathBuf>,
    pub spp_done: u32,
    /// With adaptive sampling, the fraction of pixels that stopped.
    pub converged: Option<f64>,
}

impl Ended {
    /// After the image is written: removes the checkpoint of a complete render (it has
    /// served), says where a time limit stopped, and turns Ctrl-C into its failure (exit
    /// 130) naming the image, the checkpoint and how to go on.
    pub fn finish(&self, spp: u32, out_path: &Path, quiet: bool) -> Result<(), Failure> {
        let done = self.spp_done;
        match (self.how, &self.checkpoint) {
            (Stop::Complete, Some(path)) => {
                let _ = std::fs::remove_file(path);
            }
            (Stop::Complete, None) => {}
            (Stop::TimeLimit, saved) if !quiet => {
                let saved = saved
                    .as_ref()
                    .map(|c| format!("; checkpoint in {}", c.display()));
                eprintln!(
                    "time limit reached after {done} of {spp} spp{}",
                    saved.unwrap_or_default()
                );
            }
            (Stop::TimeLimit, _) => {}
            (Stop::Cancelled, saved) => {
                let c = saved
                    .as_ref()
                    .expect("an interrupted render saves a checkpoint")
                    .display();
                return Err(Failure::interrupted(format!(
                    "interrupted after {done} of {spp} spp: image so far in {}, checkpoint in \
                     {c} (continue with --resume {c})",
                    out_path.display(),
                )));
            }
        }
        Ok(())
    }
}
