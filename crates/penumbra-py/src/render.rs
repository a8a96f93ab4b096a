//! Rendering a whole image from Python: the GIL released, Ctrl-C honoured, a progress bar, and
//! the memory limit's refusals named as the scene's `size` command.

use crate::aovs::{self, parse_aovs};
use crate::gpu;
use crate::scene::NativeScene;
use crate::{image_to_array, to_py};
use penumbra::render::{self as prender, RenderOptions};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// Runs `work` on another thread with the GIL released, checking for signals (Ctrl-C) every
/// 50 ms; on one, sets `cancel`, waits for `work` to stop and returns the signal's exception.
pub(crate) fn run_interruptible<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        let rx = std::sync::Mutex::new(rx);
        s.spawn(move || {
            let _ = tx.send(work());
        });
        loop {
            match py.detach(|| {
                rx.lock()
                    .expect("not poisoned")
                    .recv_timeout(Duration::from_millis(50))
            }) {
                Ok(r) => return Ok(r),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        cancel.store(true, Ordering::SeqCst);
                        let _ = py.detach(|| rx.lock().expect("not poisoned").recv());
                        return Err(e);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err("the render thread panicked"));
                }
            }
        }
    })
}

/// The refusal of an image over `max_memory`, named as the scene's `size` command where the
/// scene came from a file, with how to allow it from Python.
fn image_too_large(scene: &NativeScene, over: prender::limits::OverLimit) -> PyErr {
    let place = scene
        .size_at
        .as_ref()
        .map(|(file, line)| format!("{file}:{line}: size: "))
        .unwrap_or_default();
    PyValueError::new_err(format!(
        "{place}{over}: pass max_memory={} << 30 to allow it (if the machine has that much \
         memory), or render a smaller size",
        over.whole_gib()
    ))
}

/// Refuses (`ValueError`, as `render` does) a scene whose render buffers would take more than
/// `max_memory` bytes (`None`: no limit), with the sums of the AOVs `aovs` (names) and
/// adaptive sampling's buffers when `adaptive`: for renders that Python assembles itself,
/// such as `penumbra.distributed`'s, whose client holds the same buffers.
#[pyfunction]
#[pyo3(signature = (scene, max_memory=Some(prender::limits::DEFAULT_MAX_MEMORY), aovs=None, adaptive=false))]
pub(crate) fn check_image_memory(
    scene: &NativeScene,
    max_memory: Option<u64>,
    aovs: Option<Vec<String>>,
    adaptive: bool,
) -> PyResult<()> {
    let set = parse_aovs(aovs.as_deref())?.unwrap_or_default();
    let settings = &scene.scene.settings;
    prender::limits::check_buffers(
        settings.width,
        settings.height,
        false,
        set,
        adaptive,
        max_memory.unwrap_or(u64::MAX),
    )
    .map_err(|over| image_too_large(scene, over))
}

/// Resolves `render`'s sampling settings: the samples per pixel to render (`spp`, `max_spp`
/// or `None` for the scene's) and adaptive sampling's settings, refusing with `ValueError`
/// (named as the keywords) zero counts, `spp` beside `max_spp`, `min_spp`/`max_spp` without
/// `noise_target`, a target out of (0, 1) and a sampler that cannot stop early.
fn sampling(
    scene: &NativeScene,
    spp: Option<u32>,
    noise_target: Option<f64>,
    min_spp: Option<u32>,
    max_spp: Option<u32>,
) -> PyResult<(Option<u32>, Option<prender::Adaptive>)> {
    if spp == Some(0) || max_spp == Some(0) {
        return Err(PyValueError::new_err("spp must be at least 1"));
    }
    if spp.is_some() && max_spp.is_some() {
        return Err(PyValueError::new_err(
            "spp and max_spp are one setting: pass max_spp alone with noise_target",
        ));
    }
    let spp = max_spp.or(spp);
    let Some(e) = noise_target else {
        if min_spp.is_some() || max_spp.is_some() {
            return Err(PyValueError::new_err(
                "min_spp and max_spp need noise_target (adaptive sampling)",
            ));
        }
        return Ok((spp, None));
    };
    let max = spp.unwrap_or(scene.scene.settings.spp).max(1);
    let a = prender::Adaptive::new(e, min_spp, max)
        .map_err(|e| PyValueError::new_err(e.replace("the noise target", "noise_target")))?;
    prender::adaptive::check_sampler(&scene.scene, max).map_err(to_py)?;
    Ok((spp, Some(a)))
}

/// adaptive_settings(scene, spp, noise_target, min_spp, max_spp): the settings of a render
/// as `render` takes them, checked as it checks them, resolved: `(spp, noise_target,
/// min_spp)`, the last two `None` without adaptive sampling. For renders that Python
/// assembles itself (`penumbra.distributed`), so that they refuse what `render` refuses.
#[pyfunction]
#[pyo3(signature = (scene, spp, noise_target, min_spp, max_spp))]
pub(crate) fn adaptive_settings(
    scene: &NativeScene,
    spp: Option<u32>,
    noise_target: Option<f64>,
    min_spp: Option<u32>,
    max_spp: Option<u32>,
) -> PyResult<(u32, Option<f64>, Option<u32>)> {
    let (spp, adaptive) = sampling(scene, spp, noise_target, min_spp, max_spp)?;
    let spp = spp.unwrap_or(scene.scene.settings.spp).max(1);
    Ok((
        spp,
        adaptive.map(|a| a.noise_target),
        adaptive.map(|a| a.min_spp),
    ))
}

/// A size as the command lines' `--max-memory` takes it (`512M`, `16G`, bytes): its bytes,
/// or `None` for `none`; `ValueError` for anything else.
#[pyfunction]
pub(crate) fn parse_size(text: &str) -> PyResult<Option<u64>> {
    match prender::limits::parse_size(text) {
        Ok(u64::MAX) => Ok(None),
        Ok(bytes) => Ok(Some(bytes)),
        Err(e) => Err(PyValueError::new_err(e)),
    }
}

/// Renders a native scene; returns float32 (height, width, 3) linear radiance, or with `aovs`
/// (names) a dict of the beauty and the AOVs (`aovs::to_dict`). An image whose buffers would
/// take more than `max_memory` bytes (`None`: no limit) is refused before anything is
/// allocated; unknown AOV names are refused before that.
#[pyfunction]
#[pyo3(signature = (
    scene, spp=None, seed=0, threads=None, progress=true,
    max_memory=Some(prender::limits::DEFAULT_MAX_MEMORY), aovs=None,
    noise_target=None, min_spp=None, max_spp=None, device="cpu"
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn render<'py>(
    py: Python<'py>,
    scene: &NativeScene,
    spp: Option<u32>,
    seed: u64,
    threads: Option<usize>,
    progress: bool,
    max_memory: Option<u64>,
    aovs: Option<Vec<String>>,
    noise_target: Option<f64>,
    min_spp: Option<u32>,
    max_spp: Option<u32>,
    device: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let aov_set = parse_aovs(aovs.as_deref())?;
    let (spp, adaptive) = sampling(scene, spp, noise_target, min_spp, max_spp)?;
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let device = gpu::device_named(device)?;
    if device != penumbra_gpu::Device::Cpu {
        let options = RenderOptions {
            spp,
            seed,
            aovs: aov_set.unwrap_or_default(),
            adaptive,
            ..Default::default()
        };
        if let Some(image) = gpu::render(py, scene, device, &[], &options)? {
            return match aov_set {
                Some(_) => Ok(aovs::to_dict(py, image)?.into_any()),
                None => Ok(image_to_array(py, image.beauty).into_any()),
            };
        }
    }
    let options = RenderOptions {
        threads,
        spp,
        seed,
        max_memory: max_memory.unwrap_or(u64::MAX),
        aovs: aov_set.unwrap_or_default(),
        adaptive,
        ..Default::default()
    };
    let native = scene;
    let scene = native.scene.clone();
    let cancel = AtomicBool::new(false);
    let bar = if progress {
        indicatif::ProgressBar::with_draw_target(Some(0), indicatif::ProgressDrawTarget::stderr())
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta}{msg}",
        )
        .expect("a valid template"),
    );
    // Set by the render under adaptive sampling: the pixels that have stopped.
    let converged = std::sync::OnceLock::<std::sync::Arc<std::sync::atomic::AtomicUsize>>::new();
    let pixels = scene.settings.width as f64 * scene.settings.height as f64;
    let result = run_interruptible(py, &cancel, || {
        let tick = |done: usize, total: usize| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            if let Some(c) = converged.get() {
                let fraction = c.load(std::sync::atomic::Ordering::Relaxed) as f64 / pixels;
                bar.set_message(prender::adaptive::progress_note(fraction));
            }
        };
        prender::render_aovs_reporting(&scene, &options, &tick, Some(&cancel), &converged)
    });
    bar.finish_and_clear();
    let (image, _stats) = result?.map_err(|e| match e {
        penumbra::Error::ImageTooLarge(over) => image_too_large(native, over),
        e => to_py(e),
    })?;
    match aov_set {
        Some(_) => Ok(aovs::to_dict(py, image)?.into_any()),
        None => Ok(image_to_array(py, image.beauty).into_any()),
    }
}
