//! Images between numpy and the library: arrays to and from `Image`, and PNG and EXR files
//! written as the command line writes them.

use crate::{arrays, to_py};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use penumbra::film::{Image, OutputFile};
use penumbra::math::Vec3;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

pub(crate) fn image_to_array<'py>(py: Python<'py>, image: Image) -> Bound<'py, PyArray3<f32>> {
    let (w, h) = (image.width as usize, image.height as usize);
    let flat: Vec<f32> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
    Array3::from_shape_vec((h, w, 3), flat)
        .expect("h * w * 3 values")
        .into_pyarray(py)
}

/// Writes float (height, width, 3) linear radiance as 8-bit PNG, encoded as c^(1/gamma),
/// clamped, rounded (as the CLI does); atomically (temporary file, flush, rename).
#[pyfunction]
#[pyo3(signature = (image, path, gamma=1.0))]
pub(crate) fn save_png(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    path: PathBuf,
    gamma: f32,
) -> PyResult<()> {
    if !(gamma > 0.0 && gamma.is_finite()) {
        return Err(PyValueError::new_err("gamma must be a positive number"));
    }
    let img = array_to_image(py, image)?;
    py.detach(|| OutputFile::create(&path)?.write_png(&img, gamma))
        .map_err(to_py)
}

/// Writes float (height, width, 3) linear radiance as OpenEXR: 32-bit float B, G, R
/// scanlines, uncompressed, values as they are (as the CLI does); atomically.
#[pyfunction]
pub(crate) fn save_exr(py: Python<'_>, image: &Bound<'_, PyAny>, path: PathBuf) -> PyResult<()> {
    let img = array_to_image(py, image)?;
    py.detach(|| OutputFile::create(&path)?.write_exr(&img))
        .map_err(to_py)
}

/// A float (height, width, 3) array (float32, or float64 rounded to float32) as an image.
fn array_to_image(py: Python<'_>, image: &Bound<'_, PyAny>) -> PyResult<Image> {
    let (h, w, rgb) = array_to_rgb(py, "image", image)?;
    Ok(Image {
        width: w as u32,
        height: h as u32,
        pixels: rgb
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect(),
    })
}

/// A float (height, width, 3) array as `(height, width, values)`, three values per pixel,
/// rows from the top; `name` names it in errors.
pub(crate) fn array_to_rgb(
    py: Python<'_>,
    name: &str,
    image: &Bound<'_, PyAny>,
) -> PyResult<(usize, usize, Vec<f32>)> {
    let arr = arrays::float_array(py, name, image)?;
    let shape = arr.shape().to_vec();
    if shape.len() != 3 || shape[2] != 3 || shape[0] == 0 || shape[1] == 0 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (height, width, 3), got {shape:?}"
        )));
    }
    let (h, w) = (shape[0], shape[1]);
    let mut values = Vec::with_capacity(h * w * 3);
    let view = arr.view3();
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                values.push(view.get(y, x, c));
            }
        }
    }
    Ok((h, w, values))
}
