//! `penumbra.denoise`: Open Image Denoise 2 on numpy arrays, and on a render's dict as
//! `penumbra render --denoise` denoises it.

use crate::aov_files::{from_dict, DictImage};
use crate::{aovs, array_to_rgb, image_to_array, to_py};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use penumbra::denoise::library::Search;
use penumbra::denoise::{DenoiseInput, DenoiseOptions, Denoiser, Quality};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Where the library is looked for: `PENUMBRA_OIDN_DIR`, then the interpreter's pyoidn
/// package `pyoidn_package`, then the other places of [`Search::from_env`].
fn search(pyoidn_package: Option<PathBuf>) -> Search {
    let mut search = Search::from_env();
    search.pyoidn_packages.extend(pyoidn_package);
    search
}

/// The denoiser's own failures (the library missing, listing where it was looked for) as
/// `RuntimeError`, the rest as the library's errors map.
fn denoise_error(e: penumbra::Error) -> PyErr {
    match e {
        penumbra::Error::Denoise(message) => PyRuntimeError::new_err(message),
        other => to_py(other),
    }
}

/// load_denoiser(pyoidn_package): loads Open Image Denoise as `denoise` does, so that a
/// render to be denoised is refused (`RuntimeError`) before it starts where it is missing.
#[pyfunction]
pub fn load_denoiser(py: Python<'_>, pyoidn_package: Option<PathBuf>) -> PyResult<()> {
    let search = search(pyoidn_package);
    py.detach(|| Denoiser::load_with(&search).map(drop))
        .map_err(denoise_error)
}

/// denoise_render(images, pyoidn_package): a render's dict (with `albedo` and `normal`) with
/// its beauty denoised as `penumbra render --denoise` does (the render's albedo and normal,
/// prefiltered, high quality) and the beauty before denoising as `raw`.
#[pyfunction]
pub fn denoise_render<'py>(
    py: Python<'py>,
    images: &Bound<'py, PyDict>,
    pyoidn_package: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let DictImage { mut image, raw, .. } = from_dict(py, images)?;
    if raw.is_some() {
        return Err(PyValueError::new_err(
            "the dict holds a raw beauty already: it was denoised",
        ));
    }
    if image.denoiser_features().is_none() {
        return Err(PyValueError::new_err(
            "denoising a render needs its albedo and normal AOVs (aovs=[\"albedo\", \"normal\", ...])",
        ));
    }
    let search = search(pyoidn_package);
    let denoised = py
        .detach(|| Denoiser::load_with(&search)?.denoise_render(&image, &DenoiseOptions::default()))
        .map_err(denoise_error)?;
    let raw = std::mem::replace(&mut image.beauty, denoised);
    let out = aovs::to_dict(py, image)?;
    out.set_item("raw", image_to_array(py, raw))?;
    Ok(out)
}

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
    let search = search(pyoidn_package);
    let options = DenoiseOptions { quality, prefilter };
    let out = py
        .detach(|| Denoiser::load_with(&search)?.denoise(&input, &options))
        .map_err(denoise_error)?;
    Ok(Array3::from_shape_vec((h, w, 3), out)
        .expect("h * w * 3 values")
        .into_pyarray(py))
}
