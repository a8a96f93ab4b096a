//! `penumbra.denoise`: Open Image Denoise 2 on numpy arrays.

use crate::{array_to_rgb, to_py};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use penumbra::denoise::library::Search;
use penumbra::denoise::{DenoiseInput, DenoiseOptions, Denoiser, Quality};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Denoises float (height, width, 3) linear radiance with OIDN's RT filter (HDR), with
/// optional albedo and normal arrays of the same shape (prefiltered unless `prefilter` is
/// false). `pyoidn_package` is the folder of the interpreter's pyoidn package, looked in after
/// `PENUMBRA_OIDN_DIR` and before the other places; `quality` is high, balanced or fast.
#[pyfunction]
#[pyo3(signature = (color, albedo, normal, pyoidn_package, quality, prefilter))]
pub fn denoise<'py>(
    py: Python<'py>,
    color: &Bound<'py, PyAny>,
    albedo: Option<&Bound<'py, PyAny>>,
    normal: Option<&Bound<'py, PyAny>>,
    pyoidn_package: Option<PathBuf>,
    quality: &str,
    prefilter: bool,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let quality = match quality {
        "high" => Quality::High,
        "balanced" => Quality::Balanced,
        "fast" => Quality::Fast,
        other => {
            return Err(PyValueError::new_err(format!(
                "quality must be 'high', 'balanced' or 'fast', got {other:?}"
            )))
        }
    };
    let (h, w, color) = array_to_rgb(py, "color", color)?;
    let aux = |name: &str, a: Option<&Bound<'py, PyAny>>| -> PyResult<Option<Vec<f32>>> {
        let Some(a) = a else { return Ok(None) };
        let (ah, aw, values) = array_to_rgb(py, name, a)?;
        if (ah, aw) != (h, w) {
            return Err(PyValueError::new_err(format!(
                "{name} is {ah}x{aw} pixels (height x width), the color {h}x{w}"
            )));
        }
        Ok(Some(values))
    };
    let albedo = aux("albedo", albedo)?;
    let normal = aux("normal", normal)?;
    let input = DenoiseInput {
        width: w,
        height: h,
        color: &color,
        albedo: albedo.as_deref(),
        normal: normal.as_deref(),
    };
    input.validate().map_err(PyValueError::new_err)?;
    let mut search = Search::from_env();
    search.pyoidn_packages.extend(pyoidn_package);
    let options = DenoiseOptions { quality, prefilter };
    let out = py
        .detach(|| Denoiser::load_with(&search)?.denoise(&input, &options))
        .map_err(|e| match e {
            penumbra::Error::Denoise(message) => PyRuntimeError::new_err(message),
            other => to_py(other),
        })?;
    Ok(Array3::from_shape_vec((h, w, 3), out)
        .expect("h * w * 3 values")
        .into_pyarray(py))
}
