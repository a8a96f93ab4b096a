//! A render's dict (`render(aovs=...)`'s: `beauty`, the AOVs by name and, after denoising,
//! `raw`) read back into the library's [`AovImage`], checked name by name and shape by shape,
//! and written with the command line's own writer ([`AovFiles`]), so that Python's files are
//! `penumbra render --aov`'s byte for byte.

use crate::{array_to_rgb, arrays, to_py};
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use penumbra::aov::files::AovFiles;
use penumbra::aov::image::{AovImage, AovPlane, PlaneData};
use penumbra::aov::{Aov, AovSet};
use penumbra::film::{Image, ImageFormat};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The dict's images: the beauty and its AOVs, the beauty before denoising where the dict
/// has one, and the AOVs' set.
pub(crate) struct DictImage {
    pub image: AovImage,
    pub raw: Option<Image>,
    pub set: AovSet,
}

/// Reads `images`, refusing (`ValueError`) names that are not `beauty`, `raw` or an AOV, a
/// dict without the beauty, and arrays of another size than the beauty's; (`TypeError`) ids
/// and sample counts that are not uint32 and floats that are not float32 or float64.
pub(crate) fn from_dict(py: Python<'_>, images: &Bound<'_, PyDict>) -> PyResult<DictImage> {
    let mut aovs = Vec::new();
    for key in images.keys() {
        let name: String = key
            .extract()
            .map_err(|_| PyTypeError::new_err("the dict's keys must be image names (str)"))?;
        match (name.as_str(), Aov::from_name(&name)) {
            ("beauty" | "raw", _) => {}
            (_, Some(aov)) => aovs.push(aov),
            (_, None) => {
                return Err(PyValueError::new_err(format!(
                    "unknown image \"{name}\" (known: beauty, raw, {})",
                    AovSet::known_names()
                )))
            }
        }
    }
    let set = AovSet::of(&aovs);
    let Some(beauty) = images.get_item("beauty")? else {
        return Err(PyValueError::new_err(
            "the dict must hold the beauty (\"beauty\"), as render(aovs=...) returns it",
        ));
    };
    let (h, w, rgb) = array_to_rgb(py, "beauty", &beauty)?;
    let beauty = Image::from_interleaved(w as u32, h as u32, &rgb);
    let raw = match images.get_item("raw")? {
        None => None,
        Some(raw) => {
            let (rh, rw, values) = array_to_rgb(py, "raw", &raw)?;
            if (rh, rw) != (h, w) {
                return Err(PyValueError::new_err(format!(
                    "raw is {rh}x{rw} pixels (height x width), the beauty {h}x{w}"
                )));
            }
            Some(Image::from_interleaved(w as u32, h as u32, &values))
        }
    };
    let planes = set
        .iter()
        .map(|aov| {
            let value = images.get_item(aov.name())?.expect("a key of the dict");
            Ok(AovPlane {
                aov,
                data: plane_data(py, aov, &value, (h, w))?,
            })
        })
        .collect::<PyResult<_>>()?;
    Ok(DictImage {
        image: AovImage { beauty, planes },
        raw,
        set,
    })
}

/// The values of the AOV `aov` from `value`, an array of an `h x w` image: uint32 (h, w) for
/// ids and sample counts; float (h, w) for one channel, (h, w, k) for k.
fn plane_data(
    py: Python<'_>,
    aov: Aov,
    value: &Bound<'_, PyAny>,
    (h, w): (usize, usize),
) -> PyResult<PlaneData> {
    let name = aov.name();
    let k = AovPlane::suffixes(aov).len();
    let want: Vec<usize> = if k == 1 { vec![h, w] } else { vec![h, w, k] };
    let wrong_shape = |got: &[usize]| {
        PyValueError::new_err(format!(
            "{name} must have shape {}, got {}",
            arrays::shape_str(&want),
            arrays::shape_str(got)
        ))
    };
    if aov.is_id() || aov == Aov::Samples {
        let ints: PyReadonlyArray2<u32> = value.extract().map_err(|_| {
            let dtype = value
                .getattr("dtype")
                .map_or_else(|_| "no dtype".to_string(), |d| d.to_string());
            PyTypeError::new_err(format!(
                "{name} must be a uint32 numpy array (height, width), got {dtype}"
            ))
        })?;
        if ints.shape() != want.as_slice() {
            return Err(wrong_shape(ints.shape()));
        }
        return Ok(PlaneData::U32(ints.as_array().iter().copied().collect()));
    }
    let floats = arrays::float_array(py, name, value)?;
    if floats.shape() != want.as_slice() {
        return Err(wrong_shape(floats.shape()));
    }
    // Logical (row-major) order whatever the strides; float64 rounded to the nearest float32.
    Ok(PlaneData::F32(match floats {
        arrays::FloatArray::F32(a) => a.as_array().iter().copied().collect(),
        arrays::FloatArray::F64(a) => a.as_array().iter().map(|&v| v as f32).collect(),
    }))
}

/// save_aovs(images, path, format, gamma): writes a render's dict as `penumbra render --aov`
/// writes its files (`format` "exr": one EXR of layers with `raw.R/G/B`; "png": the beauty's
/// PNG, encoded with `gamma`, and `OUT.NAME.png` per AOV), atomically; everything is checked
/// before any file is made.
#[pyfunction]
pub(crate) fn save_aovs(
    py: Python<'_>,
    images: &Bound<'_, PyDict>,
    path: PathBuf,
    format: &str,
    gamma: f32,
) -> PyResult<()> {
    let format = match format {
        "exr" => ImageFormat::Exr,
        "png" => ImageFormat::Png,
        other => {
            return Err(PyValueError::new_err(format!(
                "format must be \"exr\" or \"png\", got {other:?}"
            )))
        }
    };
    if !(gamma > 0.0 && gamma.is_finite()) {
        return Err(PyValueError::new_err("gamma must be a positive number"));
    }
    let DictImage { image, raw, set } = from_dict(py, images)?;
    py.detach(|| AovFiles::reserve(&path, format, set)?.write(&image, raw.as_ref(), gamma))
        .map_err(to_py)
}
