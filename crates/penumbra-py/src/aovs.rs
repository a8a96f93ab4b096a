//! A render's AOVs as Python sees them: a dict of numpy arrays named as `--aov` names them,
//! `beauty` included.

use numpy::ndarray::{Array2, Array3};
use numpy::IntoPyArray;
use penumbra::aov::{AovImage, PlaneData};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `{"beauty": float32 (h, w, 3), "albedo": float32 (h, w, 3), "depth": float32 (h, w),
/// "object": uint32 (h, w), ...}`: three-channel AOVs as (h, w, 3), one-channel ones as
/// (h, w); ids and sample counts uint32, the rest float32.
pub fn to_dict<'py>(py: Python<'py>, image: AovImage) -> PyResult<Bound<'py, PyDict>> {
    let (w, h) = (image.beauty.width as usize, image.beauty.height as usize);
    let out = PyDict::new(py);
    for plane in image.planes {
        let k = plane.channels();
        let name = plane.aov.name();
        let array = match (plane.data, k) {
            (PlaneData::F32(d), 1) => Array2::from_shape_vec((h, w), d)
                .expect("h * w values")
                .into_pyarray(py)
                .into_any(),
            (PlaneData::F32(d), _) => Array3::from_shape_vec((h, w, k), d)
                .expect("h * w * k values")
                .into_pyarray(py)
                .into_any(),
            (PlaneData::U32(d), _) => Array2::from_shape_vec((h, w), d)
                .expect("h * w values")
                .into_pyarray(py)
                .into_any(),
        };
        out.set_item(name, array)?;
    }
    out.set_item("beauty", crate::image_to_array(py, image.beauty))?;
    Ok(out)
}
