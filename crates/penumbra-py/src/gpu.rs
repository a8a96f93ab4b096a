//! `render(..., device="gpu"|"auto")` and `view(..., device=...)`: the GPU backend
//! (crates/penumbra-gpu) from Python, as `penumbra render --device` places a render.

use crate::scene::NativeScene;
use penumbra::aov::AovImage;
use penumbra::render::RenderOptions;
use penumbra::scene::Scene;
use penumbra_gpu::{Device, GpuError, GpuJob, Placement, StopWhen};
use pyo3::exceptions::{PyRuntimeError, PyRuntimeWarning, PyValueError};
use pyo3::prelude::*;
use std::ffi::CString;
use std::sync::atomic::AtomicBool;

/// Renders `scene` on `device` (not the CPU) with the GIL released, Ctrl-C raising
/// `KeyboardInterrupt`: the image with its AOVs, or `None` when
/// `auto` falls back to the CPU (after a `RuntimeWarning` saying why). What the GPU lacks
/// (the scene's features, the options in `cpu_only`) is a `ValueError`; a missing adapter or
/// a device failure a `RuntimeError`.
pub(crate) fn render(
    py: Python<'_>,
    scene: &NativeScene,
    device: Device,
    cpu_only: &[&str],
    options: &RenderOptions,
) -> PyResult<Option<AovImage>> {
    let scene = &scene.scene;
    let Some(job) = place(py, scene, device, cpu_only)? else {
        return Ok(None);
    };
    // Ctrl-C stops it after the sample in flight (dispatches take about 100 ms), then raises
    // KeyboardInterrupt, as a CPU render does.
    let cancel = AtomicBool::new(false);
    let stop = StopWhen {
        interrupt: Some(&cancel),
        ..StopWhen::default()
    };
    let rendered = crate::render::run_interruptible(py, &cancel, || {
        job.render(scene, options, &|_, _| {}, stop, Default::default())
    })?
    .map_err(to_py)?;
    Ok(Some(rendered.image))
}

/// The GPU job of `scene` on `device`, or `None` for the CPU (`auto` falling back after a
/// `RuntimeWarning` saying why); errors as [`render`]'s.
pub(crate) fn place(
    py: Python<'_>,
    scene: &Scene,
    device: Device,
    cpu_only: &[&str],
) -> PyResult<Option<Box<GpuJob>>> {
    let placed = py.detach(|| penumbra_gpu::place(device, scene, cpu_only));
    match placed.map_err(to_py)? {
        Placement::Gpu(job) => Ok(Some(job)),
        Placement::Cpu { fallback } => {
            if let Some(why) = fallback {
                let message = CString::new(format!("device=\"auto\": {why}; rendering on the CPU"))
                    .unwrap_or_default();
                PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), &message, 1)?;
            }
            Ok(None)
        }
    }
}

/// The device named `name` (`cpu`, `gpu` or `auto`), or a `ValueError`.
pub(crate) fn device_named(name: &str) -> PyResult<Device> {
    Device::parse(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "device must be one of {}, got {name:?}",
            Device::NAMES.join(", ")
        ))
    })
}

/// `ValueError` for what the GPU lacks, `RuntimeError` for the rest.
fn to_py(e: GpuError) -> PyErr {
    match e {
        GpuError::Unsupported(_) => PyValueError::new_err(e.to_string()),
        e => PyRuntimeError::new_err(e.to_string()),
    }
}
