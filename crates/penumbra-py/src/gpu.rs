//! `render(..., device="gpu"|"auto")`: the GPU path tracer (crates/penumbra-gpu) from Python,
//! as `penumbra render --device` places a render.

use crate::scene::NativeScene;
use penumbra::aov::AovImage;
use penumbra::render::RenderOptions;
use penumbra_gpu::{Device, GpuError, Placement};
use pyo3::exceptions::{PyRuntimeError, PyRuntimeWarning, PyValueError};
use pyo3::prelude::*;
use std::ffi::CString;

/// Renders `scene` on `device` (not the CPU) with the GIL released: the image with its AOVs, or `None` when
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
    let placed = py.detach(|| penumbra_gpu::place(device, scene, cpu_only));
    let job = match placed.map_err(to_py)? {
        Placement::Gpu(job) => job,
        Placement::Cpu { fallback } => {
            if let Some(why) = fallback {
                let message = CString::new(format!("device=\"auto\": {why}; rendering on the CPU"))
                    .unwrap_or_default();
                PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), &message, 1)?;
            }
            return Ok(None);
        }
    };
    let (image, _stats) = py
        .detach(|| job.render(scene, options, &|_, _| {}))
        .map_err(to_py)?;
    Ok(Some(image))
}

/// `ValueError` for what the GPU lacks, `RuntimeError` for the rest.
fn to_py(e: GpuError) -> PyErr {
    match e {
        GpuError::Unsupported(_) => PyValueError::new_err(e.to_string()),
        e => PyRuntimeError::new_err(e.to_string()),
    }
}
